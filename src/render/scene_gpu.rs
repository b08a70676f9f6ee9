//! The scene on the GPU: world triangles, shading data (normals, material index, per-triangle
//! flags), materials with their texture references, area lights, punctual lights, per-triangle
//! uvs (two sets), tangents and vertex colours, the sky, and the textures as 2D-array images
//! (one per size × colour space × sampler, `scene/textures.rs`) in binding 14's fixed array of
//! SAMPLED_ARRAY_LEN (a 1×1 white array in unused slots). [`SceneBuffers::bindings`] lists every
//! scene binding of the trace pass by its name in shade.glsl (the layout is reflected from the
//! SPIR-V, `pipelines.rs`).

use crate::gpu::{
    self, Binding, Buffer, BufferDesc, BufferUsage, Gpu, Image, MemoryLocation, Sampler, SamplerInfo, SAMPLED_ARRAY_LEN,
};
use crate::layout::{
    GpuLight, GpuMaterial, GpuTexRef, GpuTriShading, GpuTriUv, GpuTriVec4, GpuTriangle, PunctualLightGpu, SkyGpu,
    ALPHA_MASK, ALPHA_OPAQUE, MATERIAL_EMITS_BOTH_SIDES, PUNCTUAL_DIRECTIONAL, PUNCTUAL_POINT,
};
use crate::scene::{
    plan_textures, AlphaMode, Filter, Material, PunctualKind, PunctualLight, SamplerDesc, Scene, Sky, TexturePlan,
    TextureRef, TextureUse, WorldGeometry, Wrap, MAX_TEXTURE_GROUPS,
};
use anyhow::{Context, Result};
use glam::{Vec2, Vec3, Vec4};

// The scene's texture groups are the trace pass's sampled-image array.
const _: () = assert!(MAX_TEXTURE_GROUPS == SAMPLED_ARRAY_LEN as usize);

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
    pub tri_uvs1: Buffer,
    pub tri_tangents: Buffer,
    pub tri_colors: Buffer,
    pub sky: Buffer,
    /// One array image and sampler per texture group.
    pub textures: Vec<(Image, Sampler)>,
    /// Bound in the texture array's unused slots.
    pub white: Image,
    pub sampler: Sampler,
    pub geo: WorldGeometry,
}

impl SceneBuffers {
    /// The texture array's SAMPLED_ARRAY_LEN (image, sampler) pairs.
    pub fn texture_slots(&self) -> Vec<(&Image, &Sampler)> {
        (0..SAMPLED_ARRAY_LEN as usize)
            .map(|i| self.textures.get(i).map_or((&self.white, &self.sampler), |(img, s)| (img, s)))
            .collect()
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
            ("TriUvs1", Binding::Storage(&self.tri_uvs1)),
            ("TriTangents", Binding::Storage(&self.tri_tangents)),
            ("TriColors", Binding::Storage(&self.tri_colors)),
            ("SkyBlock", Binding::Storage(&self.sky)),
        ]
    }
}

fn storage(name: &str) -> BufferDesc<'_> {
    BufferDesc::new(name, 0, BufferUsage::STORAGE, MemoryLocation::GpuOnly)
}

fn v4(v: Vec3, w: f32) -> [f32; 4] {
    [v.x, v.y, v.z, w]
}

/// A texture reference as the shader reads it (slot and layer from the plan).
fn tex_ref(plan: &TexturePlan, r: &Option<TextureRef>, srgb: bool) -> GpuTexRef {
    let Some(r) = r else { return GpuTexRef::NONE };
    let Some((slot, layer)) = plan.slot(&TextureUse { texture: r.texture, srgb, sampler: r.sampler }) else {
        return GpuTexRef::NONE;
    };
    let [a, b] = r.transform;
    let det = (a[0] * b[1] - a[1] * b[0]).abs();
    GpuTexRef {
        row0: [a[0], a[1], a[2], 0.0],
        row1: [b[0], b[1], b[2], 0.0],
        slot: slot as i32,
        layer: layer as i32,
        tex_coord: r.tex_coord,
        lod_bias: if det > 0.0 { 0.5 * det.log2() } else { 0.0 },
    }
}

fn sampler_info(s: &SamplerDesc) -> SamplerInfo {
    let wrap = |w: Wrap| match w {
        Wrap::Repeat => gpu::Wrap::Repeat,
        Wrap::MirroredRepeat => gpu::Wrap::MirroredRepeat,
        Wrap::ClampToEdge => gpu::Wrap::ClampToEdge,
    };
    let filter = |f: Filter| match f {
        Filter::Nearest => gpu::Filter::Nearest,
        Filter::Linear => gpu::Filter::Linear,
    };
    SamplerInfo {
        wrap_u: wrap(s.wrap_s),
        wrap_v: wrap(s.wrap_t),
        mag: filter(s.mag),
        min: filter(s.min),
        mipmap: s.mipmap.map(filter),
    }
}

/// A per-triangle buffer of `items`, or one default element when there are none (the shader
/// reads it only for triangles whose flags say they have the data).
fn per_triangle<T: bytemuck::Pod + Default>(gpu: &Gpu, name: &str, mut items: Vec<T>) -> Result<Buffer> {
    if items.is_empty() {
        items.push(T::default());
    }
    gpu.create_buffer_with_data(&storage(name), &items)
}

fn tri_vec4(t: &[Vec4; 3]) -> GpuTriVec4 {
    GpuTriVec4 { v0: t[0].to_array(), v1: t[1].to_array(), v2: t[2].to_array() }
}

fn tri_uv(uv: &[Vec2; 3]) -> GpuTriUv {
    let [a, b, c] = uv;
    GpuTriUv { uv01: [a.x, a.y, b.x, b.y], uv2_pad: [c.x, c.y, 0.0, 0.0] }
}

pub(crate) fn upload_scene(gpu: &Gpu, scene: &Scene, geo: WorldGeometry) -> Result<SceneBuffers> {
    let triangles = gpu_triangles(&geo);
    let shading = gpu_shading(&geo);
    let plan = plan_textures(scene)?;
    let materials: Vec<GpuMaterial> = scene.materials.iter().map(|m| gpu_material(&plan, m)).collect();
    let (lights, light_count) = gpu_lights(&geo);
    let (punctual, punctual_count) = gpu_punctual_lights(scene, &geo);
    let sky = gpu_sky(scene.sky.as_ref());
    let textures = upload_textures(gpu, scene, &plan)?;
    Ok(SceneBuffers {
        tri_uvs: per_triangle(gpu, "scene.tri_uvs", geo.uvs.iter().map(tri_uv).collect())?,
        tri_uvs1: per_triangle(gpu, "scene.tri_uvs1", geo.uvs1.iter().map(tri_uv).collect())?,
        tri_tangents: per_triangle(gpu, "scene.tri_tangents", geo.tangents.iter().map(tri_vec4).collect())?,
        tri_colors: per_triangle(gpu, "scene.tri_colors", geo.colors.iter().map(tri_vec4).collect())?,
        sky: gpu.create_buffer_with_data(&storage("scene.sky"), &[sky])?,
        textures,
        white: gpu.create_texture_array("scene.texture_white", 1, 1, &[&[255; 4]], false)?,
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

/// The world triangles' positions, padded to vec4.
fn gpu_triangles(geo: &WorldGeometry) -> Vec<GpuTriangle> {
    geo.triangles.iter().map(|t| GpuTriangle { p0: v4(t[0], 0.0), p1: v4(t[1], 0.0), p2: v4(t[2], 0.0) }).collect()
}

/// Per-triangle shading data: the vertex normals, with the material index and the triangle's
/// flags carried bit-for-bit in the spare w lanes.
fn gpu_shading(geo: &WorldGeometry) -> Vec<GpuTriShading> {
    geo.normals
        .iter()
        .zip(&geo.material)
        .zip(&geo.flags)
        .map(|((n, &m), &flags)| GpuTriShading {
            n0: v4(n[0], f32::from_bits(m)),
            n1: v4(n[1], f32::from_bits(flags)),
            n2: v4(n[2], 0.0),
        })
        .collect()
}

/// A material as the shader reads it, its textures resolved to slots and layers of `plan`.
fn gpu_material(plan: &TexturePlan, m: &Material) -> GpuMaterial {
    let (alpha_mode, alpha_cutoff) = match m.alpha_mode {
        AlphaMode::Opaque => (ALPHA_OPAQUE, 0.0),
        AlphaMode::Mask { cutoff } => (ALPHA_MASK, cutoff),
    };
    GpuMaterial {
        base_color: v4(m.base_color, m.alpha),
        emittance: v4(m.emittance, f32::from_bits(if m.double_sided { MATERIAL_EMITS_BOTH_SIDES } else { 0 })),
        roughness: m.roughness,
        reflectance: m.reflectance,
        transparency: m.transparency,
        ior: m.ior,
        alpha_mode,
        alpha_cutoff,
        normal_scale: m.normal_scale,
        occlusion_strength: m.occlusion_strength,
        base_color_tex: tex_ref(plan, &m.base_color_texture, true),
        metal_rough_tex: tex_ref(plan, &m.metallic_roughness_texture, false),
        normal_tex: tex_ref(plan, &m.normal_texture, false),
        occlusion_tex: tex_ref(plan, &m.occlusion_texture, false),
        emissive_tex: tex_ref(plan, &m.emissive_texture, true),
    }
}

/// The area lights and their count (the buffer holds at least one element).
fn gpu_lights(geo: &WorldGeometry) -> (Vec<GpuLight>, u32) {
    let mut lights: Vec<GpuLight> = geo
        .lights
        .iter()
        .map(|l| GpuLight { triangle: l.triangle, area: l.area, cdf_start: l.cdf_start, cdf_end: l.cdf_end })
        .collect();
    let light_count = lights.len() as u32;
    if lights.is_empty() {
        lights.push(GpuLight::default()); // a buffer cannot be empty; light_count = 0 keeps it unread
    }
    (lights, light_count)
}

/// The punctual lights and their count (the buffer holds at least one element).
fn gpu_punctual_lights(scene: &Scene, geo: &WorldGeometry) -> (Vec<PunctualLightGpu>, u32) {
    let mut punctual: Vec<PunctualLightGpu> = scene.punctual_lights.iter().map(|l| punctual_gpu(l, geo)).collect();
    let punctual_count = punctual.len() as u32;
    if punctual.is_empty() {
        punctual.push(PunctualLightGpu::default()); // never read: punctual_count = 0
    }
    (punctual, punctual_count)
}

/// The sky block; without a sky, zero colours under a +y up.
fn gpu_sky(sky: Option<&Sky>) -> SkyGpu {
    match sky {
        Some(s) => SkyGpu {
            zenith: v4(s.zenith, 0.0),
            horizon: v4(s.horizon, 0.0),
            ground: v4(s.ground, 0.0),
            up: v4(s.up.normalize(), if s.visible { 2.0 } else { 1.0 }),
        },
        None => SkyGpu { up: [0.0, 1.0, 0.0, 0.0], ..Default::default() },
    }
}

/// One 2D-array image and sampler per texture group of `plan`, in group order (the slot the
/// shader indexes).
fn upload_textures(gpu: &Gpu, scene: &Scene, plan: &TexturePlan) -> Result<Vec<(Image, Sampler)>> {
    let mut textures = Vec::with_capacity(plan.groups.len());
    for (g, group) in plan.groups.iter().enumerate() {
        let layers: Vec<&[u8]> = group.layers.iter().map(|&t| scene.textures[t as usize].rgba8.as_slice()).collect();
        let names: Vec<&str> = group.layers.iter().map(|&t| scene.textures[t as usize].name.as_str()).collect();
        let name =
            format!("scene.textures{g}.{}x{}{}", group.width, group.height, if group.srgb { ".srgb" } else { "" });
        let image = gpu
            .create_texture_array(&name, group.width, group.height, &layers, group.srgb)
            .with_context(|| format!("textures {}", names.join(", ")))?;
        let sampler = gpu.create_sampler_with(&format!("{name}.sampler"), &sampler_info(&group.sampler))?;
        textures.push((image, sampler));
    }
    Ok(textures)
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
