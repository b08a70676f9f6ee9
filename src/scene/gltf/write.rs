//! The glTF writer: [`write_gltf`] writes any [`Scene`] so that [`crate::scene::load_scene`]
//! gives it back exactly (geometry, normals, uvs, colours, tangents, materials with their
//! textures — as PNG — samplers and uv transforms, alpha modes, instance transforms, lights,
//! camera and background; a uv transform with shear is written as its nearest
//! offset/rotation/scale).
//!
//! `scenes/cornell.gltf` is `write_gltf(&cornell_box(), ..)` and `scenes/checker.gltf` is
//! `write_gltf(&checker_scene(), ..)`; `TRISAMPLE_WRITE_SCENES=1 cargo test --test gltf
//! committed_scenes` rewrites them.

use super::base64;
use crate::scene::{
    AlphaMode, Camera, Filter, Material, Mesh, PunctualKind, PunctualLight, SamplerDesc, Scene, Texture, TextureRef,
    Wrap,
};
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
/// The glTF JSON (without `buffers`) and the binary buffer it refers to.
fn document(scene: &Scene) -> Result<(Value, Vec<u8>)> {
    let mut bin = BinWriter::default();
    let meshes: Vec<Value> = scene.meshes.iter().map(|mesh| mesh_json(&mut bin, mesh)).collect();
    let mut used = Vec::new();
    let mut textures = TextureWriter::default();
    for t in &scene.textures {
        textures.images.push(image_json(&mut bin, t)?);
    }
    let materials: Vec<Value> = scene.materials.iter().map(|m| material(m, &mut used, &mut textures)).collect();
    let mut nodes = instance_nodes(scene);
    nodes.push(camera_node(&scene.camera));
    // KHR_lights_punctual: one light and one node per punctual light.
    let mut lights = Vec::new();
    for (i, l) in scene.punctual_lights.iter().enumerate() {
        let (def, node) = light_json(i, l);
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

/// A mesh as a one-primitive glTF mesh, its attributes and indices written to `bin`.
fn mesh_json(bin: &mut BinWriter, mesh: &Mesh) -> Value {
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
    json!({
        "name": mesh.name,
        "primitives": [{ "attributes": attributes, "indices": indices, "material": mesh.material }],
    })
}

/// A texture as a glTF image: PNG, in a view of `bin`.
fn image_json(bin: &mut BinWriter, t: &Texture) -> Result<Value> {
    let mut png = std::io::Cursor::new(Vec::new());
    image::RgbaImage::from_raw(t.width, t.height, t.rgba8.clone())
        .ok_or_else(|| anyhow!("texture '{}': {}x{} does not match its bytes", t.name, t.width, t.height))?
        .write_to(&mut png, image::ImageFormat::Png)?;
    let view = bin.view(&png.into_inner(), 0);
    Ok(json!({ "name": t.name, "bufferView": view, "mimeType": "image/png" }))
}

/// One node per instance (a matrix unless it is the identity).
fn instance_nodes(scene: &Scene) -> Vec<Value> {
    scene
        .instances
        .iter()
        .map(|inst| {
            let mut node = json!({ "name": scene.meshes[inst.mesh as usize].name, "mesh": inst.mesh });
            if inst.transform != Mat4::IDENTITY {
                node["matrix"] = nums(&inst.transform.to_cols_array());
            }
            node
        })
        .collect()
}

/// Punctual light `i` as a `KHR_lights_punctual` light and the node placing it: a point light
/// at the node's translation, a directional one along the node's rotated −Z.
fn light_json(i: usize, l: &PunctualLight) -> (Value, Value) {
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
    (def, node)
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
        if r.transform != crate::scene::UV_IDENTITY {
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
    if m.double_sided {
        out["doubleSided"] = json!(true);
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
