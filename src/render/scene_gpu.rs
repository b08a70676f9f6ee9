//! The scene's world triangles, shading data, materials, area lights and punctual lights in GPU
//! buffers; its base-colour textures as mip-mapped sampled images (binding 14, a fixed array of
//! SAMPLED_ARRAY_LEN with a 1×1 white image in the unused slots) and per-triangle uvs (binding 15).

use crate::gpu::{Binding, Buffer, BufferDesc, BufferUsage, Gpu, Image, MemoryLocation, Sampler, SAMPLED_ARRAY_LEN};
use crate::layout::{
    GpuLight, GpuMaterial, GpuTriShading, GpuTriUv, GpuTriangle, PunctualLightGpu, PUNCTUAL_DIRECTIONAL, PUNCTUAL_POINT,
};
use crate::scene::{PunctualKind, PunctualLight, Scene, WorldGeometry};
use anyhow::Result;
use glam::Vec3;

pub(crate) struct SceneBuffers {
    pub triangles: Buffer,
    pub shading: Buffer,
    pub materials: Buffer,
    pub lights: Buffer,
    pub light_count: u32,
    pub punctual: Buffer,
    pub punctual_count: u32,
    pub triangle_count: u32,
    pub tri_uvs: Buffer,
    pub textures: Vec<Image>,
    /// Bound in the texture array's unused slots.
    pub white: Image,
    pub sampler: Sampler,
    pub geo: WorldGeometry,
}

impl SceneBuffers {
    /// The texture array's SAMPLED_ARRAY_LEN (image, sampler) pairs.
    pub fn texture_slots(&self) -> Vec<(&Image, &Sampler)> {
        (0..SAMPLED_ARRAY_LEN as usize).map(|i| (self.textures.get(i).unwrap_or(&self.white), &self.sampler)).collect()
    }

    /// The scene's bindings of a trace pass, by their names in shade.glsl (`textures` from
    /// `texture_slots`).
    pub fn bindings<'a>(&'a self, textures: &'a [(&'a Image, &'a Sampler)]) -> Vec<(&'static str, Binding<'a>)> {
        vec![
            ("Triangles", Binding::Storage(&self.triangles)),
            ("Shading", Binding::Storage(&self.shading)),
            ("Materials", Binding::Storage(&self.materials)),
            ("Lights", Binding::Storage(&self.lights)),
            ("Punctual", Binding::Storage(&self.punctual)),
            ("textures", Binding::SampledArray(textures)),
            ("TriUvs", Binding::Storage(&self.tri_uvs)),
        ]
    }
}

fn storage(name: &str) -> BufferDesc<'_> {
    BufferDesc::new(name, 0, BufferUsage::STORAGE, MemoryLocation::GpuOnly)
}

fn v4(v: Vec3, w: f32) -> [f32; 4] {
    [v.x, v.y, v.z, w]
}

pub(crate) fn upload_scene(gpu: &Gpu, scene: &Scene, geo: WorldGeometry) -> Result<SceneBuffers> {
    let triangles: Vec<GpuTriangle> =
        geo.triangles.iter().map(|t| GpuTriangle { p0: v4(t[0], 0.0), p1: v4(t[1], 0.0), p2: v4(t[2], 0.0) }).collect();
    let shading: Vec<GpuTriShading> = geo
        .normals
        .iter()
        .zip(&geo.material)
        .map(|(n, &m)| GpuTriShading { n0: v4(n[0], f32::from_bits(m)), n1: v4(n[1], 0.0), n2: v4(n[2], 0.0) })
        .collect();
    let materials: Vec<GpuMaterial> = scene
        .materials
        .iter()
        .map(|m| GpuMaterial {
            base_color: v4(m.base_color, 1.0),
            emittance: v4(m.emittance, 0.0),
            roughness: m.roughness,
            reflectance: m.reflectance,
            transparency: m.transparency,
            ior: m.ior,
            base_color_texture: m.base_color_texture.map_or(-1, |t| t as i32),
            ..Default::default()
        })
        .collect();
    let mut lights: Vec<GpuLight> = geo
        .lights
        .iter()
        .map(|l| GpuLight { triangle: l.triangle, area: l.area, cdf_start: l.cdf_start, cdf_end: l.cdf_end })
        .collect();
    let light_count = lights.len() as u32;
    if lights.is_empty() {
        lights.push(GpuLight::default()); // a buffer cannot be empty; light_count = 0 keeps it unread
    }
    let mut punctual: Vec<PunctualLightGpu> = scene.punctual_lights.iter().map(|l| punctual_gpu(l, &geo)).collect();
    let punctual_count = punctual.len() as u32;
    if punctual.is_empty() {
        punctual.push(PunctualLightGpu::default()); // never read: punctual_count = 0
    }
    let tri_uvs: Vec<GpuTriUv> = geo
        .uvs
        .iter()
        .map(|[a, b, c]| GpuTriUv { uv01: [a.x, a.y, b.x, b.y], uv2_pad: [c.x, c.y, 0.0, 0.0] })
        .collect();
    let textures = scene
        .textures
        .iter()
        .enumerate()
        .map(|(i, t)| gpu.create_texture(&format!("scene.texture{i}.{}", t.name), t.width, t.height, &t.rgba8))
        .collect::<Result<Vec<_>>>()?;
    Ok(SceneBuffers {
        tri_uvs: gpu.create_buffer_with_data(&storage("scene.tri_uvs"), &tri_uvs)?,
        textures,
        white: gpu.create_texture("scene.texture_white", 1, 1, &[255; 4])?,
        sampler: gpu.create_sampler("scene.sampler")?,
        triangles: gpu.create_buffer_with_data(&storage("scene.triangles"), &triangles)?,
        shading: gpu.create_buffer_with_data(&storage("scene.shading"), &shading)?,
        materials: gpu.create_buffer_with_data(&storage("scene.materials"), &materials)?,
        lights: gpu.create_buffer_with_data(&storage("scene.lights"), &lights)?,
        light_count,
        punctual: gpu.create_buffer_with_data(&storage("scene.punctual"), &punctual)?,
        punctual_count,
        triangle_count: triangles.len() as u32,
        geo,
    })
}

/// A punctual light in the camera-relative coordinates of `geo` (positions through the same f64
/// flattening as the triangles).
fn punctual_gpu(light: &PunctualLight, geo: &WorldGeometry) -> PunctualLightGpu {
    let (kind, vector) = match light.kind {
        PunctualKind::Point { position } => (PUNCTUAL_POINT, geo.to_local(position)),
        PunctualKind::Directional { direction } => (PUNCTUAL_DIRECTIONAL, direction.normalize()),
    };
    let range = match light.kind {
        PunctualKind::Point { .. } => light.range.unwrap_or(0.0),
        PunctualKind::Directional { .. } => 0.0,
    };
    PunctualLightGpu { vector: vector.to_array(), kind, intensity: light.power().to_array(), range }
}
