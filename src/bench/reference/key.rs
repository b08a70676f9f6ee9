//! The cache key of a reference: a hash of everything that changes its image. The scene is
//! taken apart field by field with exhaustive patterns, so a field added to the scene model does
//! not compile here until it is hashed; the frame is hashed from the very settings the
//! sub-frames render with (their serde form), so a new setting cannot be left out either; and the
//! SPIR-V of the trace and edge-id shaders. Not hashed: the CPU code that builds the
//! acceleration structures (covered by the version), and the shading features, which the
//! renderer derives from the scene.

use crate::render::RenderSettings;
use crate::scene::{Instance, Mesh, Scene, Texture};
use crate::shaders::Backend;

/// Bumped whenever the reference's pattern or its averaging changes what it renders.
/// 2: each sample's texture footprint is 1/F pixel (`super::footprint`), not a pixel.
const REFERENCE_FORMAT: &str = "sheared-quarters-2";

/// FNV-1a, 64-bit: stable across runs and platforms (std's hasher is not).
struct Fnv(u64);

impl Fnv {
    fn new() -> Fnv {
        Fnv(0xcbf2_9ce4_8422_2325)
    }

    fn write(&mut self, bytes: &[u8]) {
        for b in bytes {
            self.0 ^= u64::from(*b);
            self.0 = self.0.wrapping_mul(0x0100_0000_01b3);
        }
    }

    /// A length-prefixed field, so that moving bytes between neighbouring fields changes the hash.
    fn field(&mut self, bytes: &[u8]) {
        self.write(&(bytes.len() as u64).to_le_bytes());
        self.write(bytes);
    }

    /// Debug text of plain values: Rust prints f32 so that it reads back to the same bits.
    fn debug(&mut self, v: &impl std::fmt::Debug) {
        self.field(format!("{v:?}").as_bytes());
    }
}

/// The key of the reference of `frame` (the sub-frames' own settings, `super::frame_settings`)
/// of `scene` on `backend` at factor F.
pub fn key(scene: &Scene, backend: Backend, frame: &RenderSettings, factor: u32) -> String {
    let mut h = Fnv::new();
    hash_scene(&mut h, scene);
    h.field(serde_json::to_string(frame).expect("RenderSettings serialises").as_bytes());
    h.debug(&(factor, backend.name(), env!("CARGO_PKG_VERSION"), REFERENCE_FORMAT));
    // The code that traces the sub-frames and the edge mask: a shader change without a version
    // bump must not serve an old reference.
    h.field(crate::shaders::level_trace(backend));
    h.field(crate::shaders::edge_ids(backend));
    format!("{:016x}", h.0)
}

fn hash_scene(h: &mut Fnv, scene: &Scene) {
    // The name only labels the scene; everything else decides the image.
    let Scene { name: _, meshes, instances, materials, camera, background, punctual_lights, textures, sky } = scene;
    h.field(&(meshes.len() as u64).to_le_bytes());
    meshes.iter().for_each(|m| hash_mesh(h, m));
    for Instance { mesh, transform } in instances {
        h.field(&mesh.to_le_bytes());
        h.field(bytemuck::cast_slice(&transform.to_cols_array()));
    }
    h.debug(materials);
    h.debug(camera);
    h.debug(background);
    h.debug(punctual_lights);
    h.debug(sky);
    for Texture { name: _, width, height, rgba8 } in textures {
        h.debug(&(width, height));
        h.field(rgba8);
    }
}

fn hash_mesh(h: &mut Fnv, m: &Mesh) {
    let Mesh { name: _, positions, normals, indices, material, uvs, uvs1, colors, tangents } = m;
    h.field(bytemuck::cast_slice(positions));
    h.field(bytemuck::cast_slice(normals));
    h.field(bytemuck::cast_slice(indices));
    h.field(&material.to_le_bytes());
    h.field(bytemuck::cast_slice(uvs));
    h.field(bytemuck::cast_slice(uvs1));
    h.field(bytemuck::cast_slice(colors));
    h.field(bytemuck::cast_slice(tangents));
}
