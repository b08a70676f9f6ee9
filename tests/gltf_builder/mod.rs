//! A small glTF writer for tests: buffers, views, accessors, images, textures, materials, meshes
//! and nodes added one at a time, written as a `.glb`. Tests describe exactly the file they need
//! (quantized, sparse, meshopt-compressed, textured…) without any third-party asset.
#![allow(dead_code)]

use glam::{Vec2, Vec3};
use serde_json::{json, Value};
use std::path::{Path, PathBuf};

pub const BYTE: u32 = 5120;
pub const UNSIGNED_BYTE: u32 = 5121;
pub const SHORT: u32 = 5122;
pub const UNSIGNED_SHORT: u32 = 5123;
pub const UNSIGNED_INT: u32 = 5125;
pub const FLOAT: u32 = 5126;

pub struct Doc {
    pub json: Value,
    pub bin: Vec<u8>,
    /// Bytes of the EXT_meshopt_compression fallback buffer (buffers[1], no data), if used.
    pub fallback: usize,
}

fn push(v: &mut Value, key: &str, item: Value) -> usize {
    let a = v[key].as_array_mut().expect("array");
    a.push(item);
    a.len() - 1
}

impl Default for Doc {
    fn default() -> Self {
        Doc::new()
    }
}

impl Doc {
    pub fn new() -> Doc {
        Doc {
            json: json!({
                "asset": { "version": "2.0", "generator": "trisample tests" },
                "scene": 0,
                "scenes": [{ "nodes": [] }],
                "nodes": [], "meshes": [], "materials": [], "accessors": [], "bufferViews": [],
                "images": [], "textures": [], "samplers": [],
                "extensionsUsed": [],
            }),
            bin: Vec::new(),
            fallback: 0,
        }
    }

    /// A view of `count` elements of `stride` bytes compressed with EXT_meshopt_compression
    /// (`compressed` in buffers[0]; the view itself lies in the data-less fallback buffers[1]).
    pub fn meshopt_view(&mut self, compressed: &[u8], count: usize, stride: usize, mode: &str, filter: &str) -> usize {
        self.use_extension("EXT_meshopt_compression", true);
        while !self.bin.len().is_multiple_of(4) {
            self.bin.push(0);
        }
        let offset = self.bin.len();
        self.bin.extend_from_slice(compressed);
        let len = count * stride;
        let mut v = json!({ "buffer": 1, "byteOffset": self.fallback, "byteLength": len,
            "extensions": { "EXT_meshopt_compression": {
                "buffer": 0, "byteOffset": offset, "byteLength": compressed.len(), "byteStride": stride,
                "count": count, "mode": mode, "filter": filter } } });
        if mode == "ATTRIBUTES" {
            v["byteStride"] = json!(stride);
        }
        self.fallback += len.div_ceil(4) * 4;
        push(&mut self.json, "bufferViews", v)
    }

    pub fn use_extension(&mut self, name: &str, required: bool) {
        if !self.json["extensionsUsed"].as_array().unwrap().iter().any(|e| e == name) {
            push(&mut self.json, "extensionsUsed", json!(name));
        }
        if required {
            if self.json.get("extensionsRequired").is_none() {
                self.json["extensionsRequired"] = json!([]);
            }
            push(&mut self.json, "extensionsRequired", json!(name));
        }
    }

    /// Appends `bytes` (4-aligned) to the binary buffer and returns a view over them.
    pub fn view(&mut self, bytes: &[u8], stride: Option<usize>) -> usize {
        while !self.bin.len().is_multiple_of(4) {
            self.bin.push(0);
        }
        let mut v = json!({ "buffer": 0, "byteOffset": self.bin.len(), "byteLength": bytes.len() });
        if let Some(s) = stride {
            v["byteStride"] = json!(s);
        }
        self.bin.extend_from_slice(bytes);
        push(&mut self.json, "bufferViews", v)
    }

    pub fn accessor(&mut self, view: Option<usize>, component: u32, count: usize, ty: &str, normalized: bool) -> usize {
        let mut a = json!({ "componentType": component, "count": count, "type": ty });
        if let Some(v) = view {
            a["bufferView"] = json!(v);
        }
        if normalized {
            a["normalized"] = json!(true);
        }
        push(&mut self.json, "accessors", a)
    }

    /// A float accessor of `n`-component elements (`ty` VEC2/VEC3/VEC4/SCALAR), with min/max for
    /// VEC3 (POSITION needs them).
    pub fn floats(&mut self, data: &[f32], ty: &str) -> usize {
        let n = match ty {
            "SCALAR" => 1,
            "VEC2" => 2,
            "VEC3" => 3,
            _ => 4,
        };
        let view = self.view(bytemuck::cast_slice(data), None);
        let a = self.accessor(Some(view), FLOAT, data.len() / n, ty, false);
        if n == 3 {
            let (mut lo, mut hi) = ([f32::INFINITY; 3], [f32::NEG_INFINITY; 3]);
            for p in data.chunks_exact(3) {
                for k in 0..3 {
                    lo[k] = lo[k].min(p[k]);
                    hi[k] = hi[k].max(p[k]);
                }
            }
            self.json["accessors"][a]["min"] = json!(lo);
            self.json["accessors"][a]["max"] = json!(hi);
        }
        a
    }

    pub fn vec3s(&mut self, v: &[Vec3]) -> usize {
        self.floats(bytemuck::cast_slice(v), "VEC3")
    }

    pub fn vec2s(&mut self, v: &[Vec2]) -> usize {
        self.floats(bytemuck::cast_slice(v), "VEC2")
    }

    pub fn indices(&mut self, idx: &[u32]) -> usize {
        let short: Vec<u16> = idx.iter().map(|&i| i as u16).collect();
        let view = self.view(bytemuck::cast_slice(&short), None);
        self.accessor(Some(view), UNSIGNED_SHORT, idx.len(), "SCALAR", false)
    }

    /// An image stored in a bufferView: PNG (lossless, with alpha) or JPEG (RGB, quality 95).
    pub fn image(&mut self, img: &image::RgbaImage, jpeg: bool) -> usize {
        let mut bytes = std::io::Cursor::new(Vec::new());
        let mime = if jpeg {
            let rgb = image::DynamicImage::ImageRgba8(img.clone()).to_rgb8();
            let enc = image::codecs::jpeg::JpegEncoder::new_with_quality(&mut bytes, 95);
            rgb.write_with_encoder(enc).unwrap();
            "image/jpeg"
        } else {
            img.write_to(&mut bytes, image::ImageFormat::Png).unwrap();
            "image/png"
        };
        let view = self.view(&bytes.into_inner(), None);
        push(&mut self.json, "images", json!({ "bufferView": view, "mimeType": mime }))
    }

    /// A texture of `image` through a new sampler (`sampler`: glTF sampler JSON, or null for none).
    pub fn texture(&mut self, image: usize, sampler: Value) -> usize {
        let mut t = json!({ "source": image });
        if !sampler.is_null() {
            let s = push(&mut self.json, "samplers", sampler);
            t["sampler"] = json!(s);
        }
        push(&mut self.json, "textures", t)
    }

    pub fn material(&mut self, m: Value) -> usize {
        push(&mut self.json, "materials", m)
    }

    pub fn mesh(&mut self, primitives: Value) -> usize {
        push(&mut self.json, "meshes", json!({ "primitives": primitives }))
    }

    /// A node, listed among the scene's roots.
    pub fn node(&mut self, node: Value) -> usize {
        let n = push(&mut self.json, "nodes", node);
        self.json["scenes"][0]["nodes"].as_array_mut().unwrap().push(json!(n));
        n
    }

    /// A perspective camera at `eye` looking at `target` (up +Y, or +Z when looking along Y).
    pub fn camera(&mut self, eye: Vec3, target: Vec3, yfov_deg: f32) {
        let f = (target - eye).normalize();
        let up0 = if f.cross(Vec3::Y).length() < 1e-3 { Vec3::NEG_Z } else { Vec3::Y };
        let r = f.cross(up0).normalize();
        let u = r.cross(f);
        let m = glam::Mat4::from_cols(r.extend(0.0), u.extend(0.0), (-f).extend(0.0), eye.extend(1.0));
        if self.json.get("cameras").is_none() {
            self.json["cameras"] = json!([]);
        }
        let c = push(
            &mut self.json,
            "cameras",
            json!({ "type": "perspective", "perspective": { "yfov": yfov_deg.to_radians(), "znear": 0.01 } }),
        );
        self.node(json!({ "camera": c, "matrix": m.to_cols_array() }));
    }

    /// A directional light shining along `dir` with `lux`.
    pub fn sun(&mut self, dir: Vec3, lux: f32) {
        self.use_extension("KHR_lights_punctual", false);
        if self.json["extensions"]["KHR_lights_punctual"].is_null() {
            self.json["extensions"] = json!({ "KHR_lights_punctual": { "lights": [] } });
        }
        let lights = self.json["extensions"]["KHR_lights_punctual"]["lights"].as_array_mut().unwrap();
        lights.push(json!({ "type": "directional", "intensity": lux }));
        let l = lights.len() - 1;
        let q = glam::Quat::from_rotation_arc(Vec3::NEG_Z, dir.normalize());
        self.node(json!({ "rotation": q.to_array(), "extensions": { "KHR_lights_punctual": { "light": l } } }));
    }

    /// Writes `<dir>/<name>.glb`.
    pub fn write(&self, dir: &Path, name: &str) -> PathBuf {
        let mut doc = self.json.clone();
        doc["buffers"] = json!([{ "byteLength": self.bin.len() }]);
        if self.fallback > 0 {
            doc["buffers"].as_array_mut().unwrap().push(
                json!({ "byteLength": self.fallback, "extensions": { "EXT_meshopt_compression": { "fallback": true } } }),
            );
        }
        for key in ["images", "textures", "samplers", "materials", "extensionsUsed"] {
            if doc[key].as_array().is_some_and(|a| a.is_empty()) {
                doc.as_object_mut().unwrap().remove(key);
            }
        }
        let json = serde_json::to_vec(&doc).unwrap();
        let pad = |n: usize| n.div_ceil(4) * 4;
        let total = 12 + 8 + pad(json.len()) + 8 + pad(self.bin.len());
        let mut out = Vec::with_capacity(total);
        out.extend_from_slice(b"glTF");
        out.extend_from_slice(&2u32.to_le_bytes());
        out.extend_from_slice(&(total as u32).to_le_bytes());
        out.extend_from_slice(&(pad(json.len()) as u32).to_le_bytes());
        out.extend_from_slice(b"JSON");
        out.extend_from_slice(&json);
        out.resize(12 + 8 + pad(json.len()), b' ');
        out.extend_from_slice(&(pad(self.bin.len()) as u32).to_le_bytes());
        out.extend_from_slice(b"BIN\0");
        out.extend_from_slice(&self.bin);
        out.resize(total, 0);
        let path = dir.join(format!("{name}.glb"));
        std::fs::write(&path, out).unwrap();
        path
    }
}

/// A square of side 2·half in the plane y = `y`, facing +Y, with uv (u along +x, v along +z,
/// 0..1 over the square): (positions, normals, uvs, indices).
pub fn quad(half: f32, y: f32) -> (Vec<Vec3>, Vec<Vec3>, Vec<Vec2>, Vec<u32>) {
    let p = [(-1.0, -1.0), (1.0, -1.0), (1.0, 1.0), (-1.0, 1.0)];
    let positions = p.iter().map(|&(x, z)| Vec3::new(x * half, y, z * half)).collect();
    let uvs = p.iter().map(|&(x, z)| Vec2::new((x + 1.0) * 0.5, (z + 1.0) * 0.5)).collect();
    // Counter-clockwise seen from above.
    (positions, vec![Vec3::Y; 4], uvs, vec![0, 2, 1, 0, 3, 2])
}

/// The attributes and indices of `quad` written into `doc`: a primitive JSON (without material).
pub fn quad_primitive(doc: &mut Doc, half: f32, y: f32) -> Value {
    let (p, n, uv, idx) = quad(half, y);
    let (pa, na, ua, ia) = (doc.vec3s(&p), doc.vec3s(&n), doc.vec2s(&uv), doc.indices(&idx));
    json!({ "attributes": { "POSITION": pa, "NORMAL": na, "TEXCOORD_0": ua }, "indices": ia })
}

pub fn tmp_dir(name: &str) -> PathBuf {
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR")).join("gltf_features").join(name);
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}
