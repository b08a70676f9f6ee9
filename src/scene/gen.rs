//! Scene generators and a glTF writer: [`write_gltf`] writes any [`Scene`] so that
//! [`crate::scene::load_scene`] gives it back exactly (geometry, normals, uvs, colours, tangents,
//! materials with their textures — as PNG — samplers and uv transforms, alpha modes, instance
//! transforms, lights, camera and background; a uv transform with shear is written as its
//! nearest offset/rotation/scale); [`checker_scene`] is the paper's figure 2 scene,
//! [`heavy_scene`] a scene of any size for scaling benchmarks and [`crate::scene::interior_scene`]
//! the textured benchmark interior.
//!
//! `scenes/cornell.gltf` is `write_gltf(&cornell_box(), ..)` and `scenes/checker.gltf` is
//! `write_gltf(&checker_scene(), ..)`; `TRISAMPLE_WRITE_SCENES=1 cargo test --test gltf
//! committed_scenes` rewrites them.

use super::gltf::base64;
use super::{AlphaMode, Camera, Filter, Instance, Material, Mesh, PunctualKind, SamplerDesc, Scene, TextureRef, Wrap};
use anyhow::{anyhow, Context, Result};
use glam::{Mat4, Quat, Vec2, Vec3, Vec4};
use serde_json::{json, Value};
use std::path::Path;

/// Where [`write_gltf_with`] puts the binary buffer of a `.gltf` file (a `.glb` always uses its
/// BIN chunk).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum BufferMode {
    /// Embedded up to [`EMBED_LIMIT`] bytes, else external.
    #[default]
    Auto,
    /// A base64 `data:` URI inside the JSON.
    Embedded,
    /// A `<stem>.bin` file beside the `.gltf`.
    External,
}

/// Largest buffer that [`BufferMode::Auto`] embeds.
pub const EMBED_LIMIT: usize = 8 << 20;

/// Writes `scene` as glTF 2.0: `.glb` by the path's extension, else `.gltf` (see [`BufferMode`]).
pub fn write_gltf(scene: &Scene, path: &Path) -> Result<()> {
    write_gltf_with(scene, path, BufferMode::Auto)
}

pub fn write_gltf_with(scene: &Scene, path: &Path, mode: BufferMode) -> Result<()> {
    scene.validate().context("scene to write")?;
    let (mut doc, bin) = document(scene)?;
    let glb = path.extension().is_some_and(|e| e.eq_ignore_ascii_case("glb"));
    let write = |p: &Path, bytes: &[u8]| std::fs::write(p, bytes).with_context(|| format!("writing {}", p.display()));
    if glb {
        doc["buffers"] = json!([{ "byteLength": bin.len() }]);
        return write(path, &glb_container(&serde_json::to_vec(&doc)?, &bin));
    }
    let embed = match mode {
        BufferMode::Auto => bin.len() <= EMBED_LIMIT,
        BufferMode::Embedded => true,
        BufferMode::External => false,
    };
    if embed {
        let uri = format!("data:application/octet-stream;base64,{}", base64::encode(&bin));
        doc["buffers"] = json!([{ "byteLength": bin.len(), "uri": uri }]);
    } else {
        let stem = path.file_stem().ok_or_else(|| anyhow!("{}: no file name", path.display()))?;
        let bin_name = format!("{}.bin", stem.to_string_lossy());
        write(&path.with_file_name(&bin_name), &bin)?;
        doc["buffers"] = json!([{ "byteLength": bin.len(), "uri": percent_encode(&bin_name) }]);
    }
    let mut text = serde_json::to_string_pretty(&doc)?;
    text.push('\n');
    write(path, text.as_bytes())
}

/// A number that reads back as exactly `x` in f32, written in its shortest form.
fn num(x: f32) -> Value {
    let shortest: f64 = format!("{x}").parse().unwrap_or(f64::from(x));
    serde_json::Number::from_f64(shortest).map_or(Value::Null, Value::Number)
}

fn nums(v: &[f32]) -> Value {
    Value::Array(v.iter().map(|&x| num(x)).collect())
}

/// The glTF JSON (without `buffers`) and the binary buffer it refers to.
fn document(scene: &Scene) -> Result<(Value, Vec<u8>)> {
    let mut bin = BinWriter::default();
    let mut meshes = Vec::new();
    for mesh in &scene.meshes {
        let mut attributes = serde_json::Map::new();
        attributes.insert("POSITION".into(), json!(bin.vec3(&mesh.positions, true)));
        if !mesh.normals.is_empty() {
            attributes.insert("NORMAL".into(), json!(bin.vec3(&mesh.normals, false)));
        }
        for (name, uvs) in [("TEXCOORD_0", &mesh.uvs), ("TEXCOORD_1", &mesh.uvs1)] {
            if !uvs.is_empty() {
                attributes.insert(name.into(), json!(bin.floats(bytemuck::cast_slice::<Vec2, f32>(uvs), 2, "VEC2")));
            }
        }
        for (name, v) in [("COLOR_0", &mesh.colors), ("TANGENT", &mesh.tangents)] {
            if !v.is_empty() {
                attributes.insert(name.into(), json!(bin.floats(bytemuck::cast_slice::<Vec4, f32>(v), 4, "VEC4")));
            }
        }
        let indices = bin.indices(&mesh.indices, mesh.positions.len());
        meshes.push(json!({
            "name": mesh.name,
            "primitives": [{ "attributes": attributes, "indices": indices, "material": mesh.material }],
        }));
    }
    let mut used = Vec::new();
    let mut textures = TextureWriter::default();
    for t in &scene.textures {
        let mut png = std::io::Cursor::new(Vec::new());
        image::RgbaImage::from_raw(t.width, t.height, t.rgba8.clone())
            .ok_or_else(|| anyhow!("texture '{}': {}x{} does not match its bytes", t.name, t.width, t.height))?
            .write_to(&mut png, image::ImageFormat::Png)?;
        let view = bin.view(&png.into_inner(), 0);
        textures.images.push(json!({ "name": t.name, "bufferView": view, "mimeType": "image/png" }));
    }
    let materials: Vec<Value> = scene.materials.iter().map(|m| material(m, &mut used, &mut textures)).collect();
    let mut nodes: Vec<Value> = scene
        .instances
        .iter()
        .map(|inst| {
            let mut node = json!({ "name": scene.meshes[inst.mesh as usize].name, "mesh": inst.mesh });
            if inst.transform != Mat4::IDENTITY {
                node["matrix"] = nums(&inst.transform.to_cols_array());
            }
            node
        })
        .collect();
    nodes.push(camera_node(&scene.camera));
    // KHR_lights_punctual: one light and one node per punctual light.
    let mut lights = Vec::new();
    for (i, l) in scene.punctual_lights.iter().enumerate() {
        let mut def = json!({ "color": nums(&l.color.to_array()), "intensity": num(l.intensity) });
        let mut node = json!({ "name": format!("light{i}"), "extensions": { "KHR_lights_punctual": { "light": i } } });
        match l.kind {
            PunctualKind::Point { position } => {
                def["type"] = json!("point");
                if let Some(r) = l.range {
                    def["range"] = num(r);
                }
                node["translation"] = nums(&position.to_array());
            }
            PunctualKind::Directional { direction } => {
                def["type"] = json!("directional");
                let q = Quat::from_rotation_arc(Vec3::NEG_Z, direction.normalize());
                node["rotation"] = nums(&q.to_array());
            }
        }
        lights.push(def);
        nodes.push(node);
    }
    if !lights.is_empty() {
        used.push("KHR_lights_punctual");
    }
    let mut doc = json!({
        "asset": { "version": "2.0", "generator": "trisample" },
        "extensionsUsed": used,
        "scene": 0,
        "scenes": [{
            "name": scene.name,
            "nodes": (0..nodes.len()).collect::<Vec<_>>(),
            "extras": { "trisample": { "background": nums(&scene.background.to_array()) } },
        }],
        "nodes": nodes,
        "cameras": [{
            "type": "perspective",
            "perspective": { "yfov": num(yfov_radians(scene.camera.fov_y_deg)), "znear": 0.001 },
        }],
        "meshes": meshes,
        "materials": materials,
        "accessors": bin.accessors,
        "bufferViews": bin.views,
    });
    if !textures.images.is_empty() {
        doc["images"] = Value::Array(textures.images);
        doc["textures"] = Value::Array(textures.textures);
        doc["samplers"] = Value::Array(textures.samplers);
    }
    if !lights.is_empty() {
        doc["extensions"] = json!({ "KHR_lights_punctual": { "lights": lights } });
    }
    Ok((doc, bin.data))
}

/// The glTF textures and samplers that materials' texture references become (one texture per
/// image × sampler).
#[derive(Default)]
struct TextureWriter {
    images: Vec<Value>,
    textures: Vec<Value>,
    samplers: Vec<Value>,
    keys: Vec<(u32, SamplerDesc)>,
    sampler_keys: Vec<SamplerDesc>,
}

fn sampler_json(s: &SamplerDesc) -> Value {
    let wrap = |w: Wrap| match w {
        Wrap::Repeat => 10497,
        Wrap::MirroredRepeat => 33648,
        Wrap::ClampToEdge => 33071,
    };
    let mag = match s.mag {
        Filter::Nearest => 9728,
        Filter::Linear => 9729,
    };
    let min = match (s.min, s.mipmap) {
        (Filter::Nearest, None) => 9728,
        (Filter::Linear, None) => 9729,
        (Filter::Nearest, Some(Filter::Nearest)) => 9984,
        (Filter::Linear, Some(Filter::Nearest)) => 9985,
        (Filter::Nearest, Some(Filter::Linear)) => 9986,
        (Filter::Linear, Some(Filter::Linear)) => 9987,
    };
    json!({ "wrapS": wrap(s.wrap_s), "wrapT": wrap(s.wrap_t), "magFilter": mag, "minFilter": min })
}

impl TextureWriter {
    /// A textureInfo object for `r` (with `extra` fields such as a normal map's scale).
    fn info(&mut self, r: &TextureRef, used: &mut Vec<&'static str>, extra: Value) -> Value {
        let key = (r.texture, r.sampler);
        let index = match self.keys.iter().position(|k| *k == key) {
            Some(i) => i,
            None => {
                let s = match self.sampler_keys.iter().position(|k| *k == r.sampler) {
                    Some(s) => s,
                    None => {
                        self.sampler_keys.push(r.sampler);
                        self.samplers.push(sampler_json(&r.sampler));
                        self.samplers.len() - 1
                    }
                };
                self.keys.push(key);
                self.textures.push(json!({ "source": r.texture, "sampler": s }));
                self.textures.len() - 1
            }
        };
        let mut info = json!({ "index": index });
        if r.tex_coord != 0 {
            info["texCoord"] = json!(r.tex_coord);
        }
        if r.transform != super::UV_IDENTITY {
            // uv' = T·R·S·uv: column 0 of R·S is sx·(cos, −sin), column 1 sy·(sin, cos).
            let [a, b] = r.transform;
            let sx = (a[0] * a[0] + b[0] * b[0]).sqrt();
            let sy = (a[1] * a[1] + b[1] * b[1]).sqrt();
            let rotation = (-b[0]).atan2(a[0]);
            if !used.contains(&"KHR_texture_transform") {
                used.push("KHR_texture_transform");
            }
            info["extensions"] = json!({ "KHR_texture_transform": {
                "offset": [num(a[2]), num(b[2])], "rotation": num(rotation), "scale": [num(sx), num(sy)] } });
        }
        if let (Value::Object(o), Value::Object(e)) = (&mut info, extra) {
            o.extend(e);
        }
        info
    }
}

fn material(m: &Material, used: &mut Vec<&'static str>, textures: &mut TextureWriter) -> Value {
    let mut use_ext = |name: &'static str| {
        if !used.contains(&name) {
            used.push(name);
        }
        name
    };
    let c = m.base_color;
    let mut out = json!({
        "name": m.name,
        "pbrMetallicRoughness": {
            "baseColorFactor": nums(&[c.x, c.y, c.z, m.alpha]),
            "metallicFactor": num(m.reflectance),
            "roughnessFactor": num(m.roughness),
        },
    });
    let mut ext = serde_json::Map::new();
    if m.is_emissive() {
        // emissiveFactor is limited to [0, 1]: scale by a power of two so that
        // factor × strength gives back the emittance exactly.
        let max = m.emittance.max_element();
        let strength = if max <= 1.0 { 1.0 } else { 2f32.powi(max.log2().ceil() as i32) };
        out["emissiveFactor"] = nums(&(m.emittance / strength).to_array());
        if strength != 1.0 {
            ext.insert(use_ext("KHR_materials_emissive_strength").into(), json!({ "emissiveStrength": num(strength) }));
        }
    }
    if m.transparency > 0.0 {
        ext.insert(use_ext("KHR_materials_transmission").into(), json!({ "transmissionFactor": num(m.transparency) }));
    }
    if m.ior != 1.5 {
        ext.insert(use_ext("KHR_materials_ior").into(), json!({ "ior": num(m.ior) }));
    }
    if !ext.is_empty() {
        out["extensions"] = Value::Object(ext);
    }
    if let AlphaMode::Mask { cutoff } = m.alpha_mode {
        out["alphaMode"] = json!("MASK");
        out["alphaCutoff"] = num(cutoff);
    }
    if let Some(t) = &m.base_color_texture {
        out["pbrMetallicRoughness"]["baseColorTexture"] = textures.info(t, used, json!({}));
    }
    if let Some(t) = &m.metallic_roughness_texture {
        out["pbrMetallicRoughness"]["metallicRoughnessTexture"] = textures.info(t, used, json!({}));
    }
    if let Some(t) = &m.normal_texture {
        out["normalTexture"] = textures.info(t, used, json!({ "scale": num(m.normal_scale) }));
    }
    if let Some(t) = &m.occlusion_texture {
        out["occlusionTexture"] = textures.info(t, used, json!({ "strength": num(m.occlusion_strength) }));
    }
    if let Some(t) = &m.emissive_texture {
        out["emissiveTexture"] = textures.info(t, used, json!({}));
    }
    out
}

/// An f32 `yfov` in radians that the loader turns back into exactly `deg`, when one is near.
fn yfov_radians(deg: f32) -> f32 {
    let back = |r: f32| f64::from(r).to_degrees() as f32;
    let r0 = f64::from(deg).to_radians() as f32;
    let step = |r: f32, k: i32| f32::from_bits((r.to_bits() as i64 + i64::from(k)) as u32);
    (0..=4).flat_map(|k| [k, -k]).map(|k| step(r0, k)).find(|&r| back(r) == deg).unwrap_or(r0)
}

/// The camera as a node: glTF cameras look down −Z with +Y up.
fn camera_node(c: &Camera) -> Value {
    let forward = (c.target - c.eye).normalize();
    let right = forward.cross(c.up).normalize();
    let up = right.cross(forward);
    let m = Mat4::from_cols(right.extend(0.0), up.extend(0.0), (-forward).extend(0.0), c.eye.extend(1.0));
    json!({ "name": "camera", "camera": 0, "matrix": nums(&m.to_cols_array()) })
}

#[derive(Default)]
struct BinWriter {
    data: Vec<u8>,
    views: Vec<Value>,
    accessors: Vec<Value>,
}

const ARRAY_BUFFER: u32 = 34962;
const ELEMENT_ARRAY_BUFFER: u32 = 34963;
const FLOAT: u32 = 5126;
const UNSIGNED_SHORT: u32 = 5123;
const UNSIGNED_INT: u32 = 5125;

impl BinWriter {
    /// A view over `bytes`; `target` 0 for none (images).
    fn view(&mut self, bytes: &[u8], target: u32) -> usize {
        while !self.data.len().is_multiple_of(4) {
            self.data.push(0);
        }
        let mut v = json!({ "buffer": 0, "byteOffset": self.data.len(), "byteLength": bytes.len() });
        if target != 0 {
            v["target"] = json!(target);
        }
        self.views.push(v);
        self.data.extend_from_slice(bytes);
        self.views.len() - 1
    }

    /// A FLOAT accessor of `n`-component elements.
    fn floats(&mut self, v: &[f32], n: usize, ty: &str) -> usize {
        let view = self.view(bytemuck::cast_slice(v), ARRAY_BUFFER);
        self.accessors.push(json!({ "bufferView": view, "componentType": FLOAT, "count": v.len() / n, "type": ty }));
        self.accessors.len() - 1
    }

    fn vec3(&mut self, v: &[Vec3], bounds: bool) -> usize {
        let view = self.view(bytemuck::cast_slice(v), ARRAY_BUFFER);
        let mut acc = json!({ "bufferView": view, "componentType": FLOAT, "count": v.len(), "type": "VEC3" });
        if bounds {
            let lo = v.iter().fold(Vec3::INFINITY, |a, &b| a.min(b));
            let hi = v.iter().fold(Vec3::NEG_INFINITY, |a, &b| a.max(b));
            acc["min"] = nums(&lo.to_array());
            acc["max"] = nums(&hi.to_array());
        }
        self.accessors.push(acc);
        self.accessors.len() - 1
    }

    fn indices(&mut self, tris: &[[u32; 3]], vertices: usize) -> usize {
        let flat: &[u32] = bytemuck::cast_slice(tris);
        let (view, component) = if vertices <= usize::from(u16::MAX) + 1 {
            let short: Vec<u16> = flat.iter().map(|&i| i as u16).collect();
            (self.view(bytemuck::cast_slice(&short), ELEMENT_ARRAY_BUFFER), UNSIGNED_SHORT)
        } else {
            (self.view(bytemuck::cast_slice(flat), ELEMENT_ARRAY_BUFFER), UNSIGNED_INT)
        };
        self.accessors
            .push(json!({ "bufferView": view, "componentType": component, "count": flat.len(), "type": "SCALAR" }));
        self.accessors.len() - 1
    }
}

fn glb_container(json: &[u8], bin: &[u8]) -> Vec<u8> {
    let pad = |n: usize| n.div_ceil(4) * 4;
    let total = 12 + 8 + pad(json.len()) + 8 + pad(bin.len());
    let mut out = Vec::with_capacity(total);
    out.extend_from_slice(b"glTF");
    out.extend_from_slice(&2u32.to_le_bytes());
    out.extend_from_slice(&(total as u32).to_le_bytes());
    out.extend_from_slice(&(pad(json.len()) as u32).to_le_bytes());
    out.extend_from_slice(b"JSON");
    out.extend_from_slice(json);
    out.resize(12 + 8 + pad(json.len()), b' ');
    out.extend_from_slice(&(pad(bin.len()) as u32).to_le_bytes());
    out.extend_from_slice(b"BIN\0");
    out.extend_from_slice(bin);
    out.resize(total, 0);
    out
}

fn percent_encode(name: &str) -> String {
    name.bytes()
        .map(|b| match b {
            b'A'..=b'Z' | b'a'..=b'z' | b'0'..=b'9' | b'-' | b'_' | b'.' | b'~' => (b as char).to_string(),
            _ => format!("%{b:02X}"),
        })
        .collect()
}

/// A unit UV sphere with smooth normals: `slices · (2 · stacks − 2)` triangles, outward-facing.
pub fn uv_sphere(name: &str, stacks: u32, slices: u32, material: u32) -> Mesh {
    let (stacks, slices) = (stacks.max(2), slices.max(3));
    let mut positions = Vec::new();
    for i in 0..=stacks {
        let theta = std::f32::consts::PI * i as f32 / stacks as f32;
        for j in 0..=slices {
            let phi = std::f32::consts::TAU * j as f32 / slices as f32;
            positions.push(Vec3::new(theta.sin() * phi.cos(), theta.cos(), theta.sin() * phi.sin()));
        }
    }
    let mut indices = Vec::new();
    for i in 0..stacks {
        for j in 0..slices {
            let a = i * (slices + 1) + j;
            let b = a + slices + 1;
            if i != 0 {
                indices.push([a, a + 1, b]);
            }
            if i != stacks - 1 {
                indices.push([a + 1, b + 1, b]);
            }
        }
    }
    Mesh { name: name.to_string(), normals: positions.clone(), positions, indices, material, ..Default::default() }
}

/// An axis-aligned quad grid in y = `y`, cells of `size`, keeping the cells `keep(ix, iz)` says.
fn floor_cells(name: &str, material: u32, n: (i32, i32), z0: i32, size: f32, keep: impl Fn(i32, i32) -> bool) -> Mesh {
    let mut positions = Vec::new();
    let mut indices = Vec::new();
    for iz in z0..z0 + n.1 {
        for ix in -n.0 / 2..n.0 - n.0 / 2 {
            if !keep(ix, iz) {
                continue;
            }
            let (x0, x1) = (ix as f32 * size, (ix + 1) as f32 * size);
            let (za, zb) = (iz as f32 * size, (iz + 1) as f32 * size);
            let base = positions.len() as u32;
            // Counter-clockwise seen from above: the geometric normal is +Y.
            positions.extend([
                Vec3::new(x0, 0.0, za),
                Vec3::new(x0, 0.0, zb),
                Vec3::new(x1, 0.0, zb),
                Vec3::new(x1, 0.0, za),
            ]);
            indices.push([base, base + 1, base + 2]);
            indices.push([base, base + 2, base + 3]);
        }
    }
    Mesh { name: name.to_string(), positions, normals: Vec::new(), indices, material, ..Default::default() }
}

/// A rectangle facing down (−Y) at height `y`, with explicit downward normals, for lights.
fn ceiling_quad(name: &str, material: u32, center: Vec3, half: f32) -> Mesh {
    let (x0, x1, z0, z1, y) = (center.x - half, center.x + half, center.z - half, center.z + half, center.y);
    Mesh {
        name: name.to_string(),
        positions: vec![Vec3::new(x1, y, z0), Vec3::new(x1, y, z1), Vec3::new(x0, y, z1), Vec3::new(x0, y, z0)],
        normals: vec![Vec3::NEG_Y; 4],
        indices: vec![[0, 1, 2], [0, 2, 3]],
        material,
        ..Default::default()
    }
}

/// A unit cube centred on the origin (12 triangles, outward-facing, flat).
fn cube(name: &str, material: u32) -> Mesh {
    let mut positions = Vec::new();
    let mut indices = Vec::new();
    for axis in 0..3 {
        for sign in [-1.0f32, 1.0] {
            let n = Vec3::from_array(std::array::from_fn(|k| if k == axis { sign } else { 0.0 }));
            let u = Vec3::from_array(std::array::from_fn(|k| if k == (axis + 1) % 3 { 1.0 } else { 0.0 }));
            let v = n.cross(u);
            let base = positions.len() as u32;
            for (a, b) in [(-1.0, -1.0), (1.0, -1.0), (1.0, 1.0), (-1.0, 1.0)] {
                positions.push((n + u * a + v * b) * 0.5);
            }
            indices.push([base, base + 1, base + 2]);
            indices.push([base, base + 2, base + 3]);
        }
    }
    Mesh { name: name.to_string(), positions, normals: Vec::new(), indices, material, ..Default::default() }
}

/// The paper's figure 2: a checkerboard floor of 1 m cells to near the horizon, a mirror
/// sphere, a glass sphere and a glossy cube under a sky, lit by a large emissive panel high
/// overhead (a stand-in for the sun: the renderer has area lights only).
pub fn checker_scene() -> Scene {
    let glass = Material {
        transparency: 1.0,
        ior: 1.5,
        roughness: 0.0,
        reflectance: 0.0,
        ..Material::diffuse("glass", Vec3::ONE)
    };
    let mirror = Material { reflectance: 1.0, roughness: 0.0, ..Material::diffuse("mirror", Vec3::splat(0.95)) };
    let glossy =
        Material { reflectance: 0.5, roughness: 0.3, ..Material::diffuse("glossy", Vec3::new(0.85, 0.55, 0.2)) };
    let sun = Material { emittance: Vec3::new(30.0, 28.0, 25.0), ..Material::diffuse("sun", Vec3::splat(0.8)) };
    let materials = vec![
        Material::diffuse("checker_light", Vec3::splat(0.8)),
        Material::diffuse("checker_dark", Vec3::splat(0.06)),
        mirror,
        glass,
        glossy,
        sun,
    ];
    // 64 × 64 cells: x in [−32, 32), z in [−56, 8): from under the camera to ~56 m away.
    let cells = (64, 64);
    let meshes = vec![
        floor_cells("checker_light", 0, cells, -56, 1.0, |x, z| (x + z).rem_euclid(2) == 0),
        floor_cells("checker_dark", 1, cells, -56, 1.0, |x, z| (x + z).rem_euclid(2) == 1),
        uv_sphere("mirror_sphere", 12, 24, 2),
        uv_sphere("glass_sphere", 12, 24, 3),
        cube("glossy_cube", 4),
        ceiling_quad("sun", 5, Vec3::new(0.0, 40.0, -16.0), 6.0),
    ];
    let place = |s: f32, r: Quat, t: Vec3| Mat4::from_scale_rotation_translation(Vec3::splat(s), r, t);
    let instances = vec![
        Instance { mesh: 0, transform: Mat4::IDENTITY },
        Instance { mesh: 1, transform: Mat4::IDENTITY },
        Instance { mesh: 2, transform: place(0.6, Quat::IDENTITY, Vec3::new(-1.4, 0.6, -0.6)) },
        Instance { mesh: 3, transform: place(0.55, Quat::IDENTITY, Vec3::new(0.15, 0.55, 0.8)) },
        Instance {
            mesh: 4,
            transform: place(0.9, Quat::from_rotation_y(35f32.to_radians()), Vec3::new(1.5, 0.45, -0.5)),
        },
        Instance { mesh: 5, transform: Mat4::IDENTITY },
    ];
    Scene {
        textures: Vec::new(),
        name: "checker".to_string(),
        meshes,
        instances,
        materials,
        camera: Camera {
            eye: Vec3::new(0.0, 1.15, 4.0),
            target: Vec3::new(0.0, 0.45, 0.0),
            up: Vec3::Y,
            fov_y_deg: 45.0,
        },
        background: Vec3::new(0.45, 0.62, 0.95),
        punctual_lights: Vec::new(),
        sky: None,
    }
}

/// A scene of at least `triangles` triangles (and at most about `1.5·sqrt(triangles)` more) for
/// scaling benchmarks: a displaced, smoothly shaded terrain grid inside an open box (floor,
/// ceiling, back and coloured side walls) lit by a ceiling light. 1M triangles and more work.
pub fn heavy_scene(triangles: usize) -> Scene {
    let fixed = 12; // five walls and the light, two triangles each
    let wanted = triangles.saturating_sub(fixed).max(2);
    let w = ((wanted as f64 / 2.0).sqrt().ceil() as usize).max(1);
    let h = wanted.div_ceil(2 * w).max(1);
    let materials = vec![
        Material::diffuse("white", Vec3::new(0.73, 0.71, 0.68)),
        Material::diffuse("red", Vec3::new(0.63, 0.065, 0.05)),
        Material::diffuse("green", Vec3::new(0.14, 0.45, 0.091)),
        Material { reflectance: 0.2, roughness: 0.5, ..Material::diffuse("terrain", Vec3::new(0.55, 0.5, 0.42)) },
        Material { emittance: Vec3::splat(15.0), ..Material::diffuse("light", Vec3::splat(0.78)) },
    ];
    let quad = |name: &str, material: u32, p: [Vec3; 4]| Mesh {
        name: name.to_string(),
        positions: p.to_vec(),
        normals: Vec::new(),
        indices: vec![[0, 1, 2], [0, 2, 3]],
        material,
        ..Default::default()
    };
    let (s, top) = (5.0f32, 6.0f32);
    let v = Vec3::new;
    let mut meshes = vec![
        quad("floor", 0, [v(-s, 0.0, -s), v(-s, 0.0, s), v(s, 0.0, s), v(s, 0.0, -s)]),
        quad("ceiling", 0, [v(s, top, -s), v(s, top, s), v(-s, top, s), v(-s, top, -s)]),
        quad("back_wall", 0, [v(-s, 0.0, -s), v(s, 0.0, -s), v(s, top, -s), v(-s, top, -s)]),
        quad("left_wall", 1, [v(-s, 0.0, s), v(-s, 0.0, -s), v(-s, top, -s), v(-s, top, s)]),
        quad("right_wall", 2, [v(s, 0.0, -s), v(s, 0.0, s), v(s, top, s), v(s, top, -s)]),
        ceiling_quad("light", 4, v(0.0, top - 0.01, 0.0), 1.5),
        terrain(w, h, 4.6, 3),
    ];
    meshes.rotate_right(1); // the terrain first: the big mesh leads, as in most real scenes
    let instances = (0..meshes.len() as u32).map(|mesh| Instance { mesh, transform: Mat4::IDENTITY }).collect();
    Scene {
        textures: Vec::new(),
        name: format!("heavy-{triangles}"),
        meshes,
        instances,
        materials,
        camera: Camera { eye: v(0.0, 4.6, 12.5), target: v(0.0, 1.3, 0.0), up: Vec3::Y, fov_y_deg: 45.0 },
        background: Vec3::ZERO,
        punctual_lights: Vec::new(),
        sky: None,
    }
}

/// A `w × h`-cell height field over [−half, half]², 2·w·h triangles with analytic normals.
fn terrain(w: usize, h: usize, half: f32, material: u32) -> Mesh {
    let height = |x: f32, z: f32| {
        0.5 + 0.45 * (1.3 * x).sin() * (0.9 * z).cos()
            + 0.12 * (4.1 * x + 2.7 * z).sin()
            + 0.05 * (9.0 * z - 7.0 * x).cos()
    };
    let grad = |x: f32, z: f32| {
        let dx = 0.45 * 1.3 * (1.3 * x).cos() * (0.9 * z).cos()
            + 0.12 * 4.1 * (4.1 * x + 2.7 * z).cos()
            + 0.05 * 7.0 * (9.0 * z - 7.0 * x).sin();
        let dz = -0.45 * 0.9 * (1.3 * x).sin() * (0.9 * z).sin() + 0.12 * 2.7 * (4.1 * x + 2.7 * z).cos()
            - 0.05 * 9.0 * (9.0 * z - 7.0 * x).sin();
        (dx, dz)
    };
    let mut positions = Vec::with_capacity((w + 1) * (h + 1));
    let mut normals = Vec::with_capacity((w + 1) * (h + 1));
    for j in 0..=h {
        let z = -half + 2.0 * half * j as f32 / h as f32;
        for i in 0..=w {
            let x = -half + 2.0 * half * i as f32 / w as f32;
            positions.push(Vec3::new(x, height(x, z), z));
            let (dx, dz) = grad(x, z);
            normals.push(Vec3::new(-dx, 1.0, -dz).normalize());
        }
    }
    let mut indices = Vec::with_capacity(2 * w * h);
    let row = (w + 1) as u32;
    for j in 0..h as u32 {
        for i in 0..w as u32 {
            let a = j * row + i;
            let b = a + row;
            // Counter-clockwise seen from above (+Y).
            indices.push([a, b, b + 1]);
            indices.push([a, b + 1, a + 1]);
        }
    }
    Mesh { name: "terrain".to_string(), positions, normals, indices, material, ..Default::default() }
}
