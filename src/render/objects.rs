//! Object keys: one u32 per world triangle naming its (instance, material) pair, dense from 0 in
//! order of first appearance. Two primary hits see the same object exactly when their keys are
//! equal: the geometry-aware decision (shaders/geometry.glsl) and the reference's edge mask
//! (shaders/edge_ids.comp) both compare them.

use crate::gpu::{Buffer, BufferDesc, BufferUsage, Gpu, MemoryLocation};
use crate::scene::WorldGeometry;
use anyhow::Result;
use std::collections::HashMap;

/// The key of every world triangle.
pub fn object_keys(geo: &WorldGeometry) -> Vec<u32> {
    let mut ids: HashMap<(u32, u32), u32> = HashMap::new();
    let mut keys = Vec::with_capacity(geo.material.len());
    for (i, &first) in geo.instance_first.iter().enumerate() {
        let end = geo.instance_first.get(i + 1).copied().unwrap_or(geo.material.len() as u32);
        for t in first..end {
            let next = ids.len() as u32;
            keys.push(*ids.entry((i as u32, geo.material[t as usize])).or_insert(next));
        }
    }
    keys
}

/// The keys on the GPU (a 16-byte placeholder for a scene without triangles).
pub fn upload_object_keys(gpu: &Gpu, geo: &WorldGeometry) -> Result<Buffer> {
    let desc = BufferDesc::new("scene.object_keys", 0, BufferUsage::STORAGE, MemoryLocation::GpuOnly);
    let mut keys = object_keys(geo);
    if keys.is_empty() {
        keys = vec![0; 4];
    }
    gpu.create_buffer_with_data(&desc, &keys)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn keys_follow_instance_and_material() {
        let geo =
            WorldGeometry { material: vec![0, 0, 1, 0, 0, 1], instance_first: vec![0, 3, 5], ..Default::default() };
        assert_eq!(object_keys(&geo), [0, 0, 1, 2, 2, 3]);
    }
}
