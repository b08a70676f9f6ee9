//! What a glTF file holds, read from its JSON alone: for `scene-info` on a file that cannot be
//! loaded (an extension trisample cannot honour, broken binary data), so the user still learns
//! what is in it, next to why it does not render.

use super::glb;
use std::fmt;
use std::path::Path;

/// Counts and extensions of a glTF file's JSON.
#[derive(Clone, Debug, Default, PartialEq, serde::Serialize)]
pub struct FileSummary {
    pub path: String,
    /// `asset.generator`, `asset.version`.
    pub generator: Option<String>,
    pub version: Option<String>,
    pub scenes: usize,
    pub nodes: usize,
    pub meshes: usize,
    pub primitives: usize,
    /// Primitives by mode name (TRIANGLES, LINES, …).
    pub primitive_modes: Vec<(String, usize)>,
    pub materials: usize,
    pub textures: usize,
    pub images: usize,
    pub cameras: usize,
    pub punctual_lights: usize,
    pub animations: usize,
    pub skins: usize,
    pub extensions_used: Vec<String>,
    pub extensions_required: Vec<String>,
    /// Why the JSON itself could not be read, if it could not.
    pub unreadable: Option<String>,
}

fn len(v: &serde_json::Value, key: &str) -> usize {
    v[key].as_array().map_or(0, Vec::len)
}

fn strings(v: &serde_json::Value, key: &str) -> Vec<String> {
    v[key].as_array().map_or_else(Vec::new, |a| a.iter().filter_map(|s| s.as_str().map(str::to_string)).collect())
}

/// Reads what it can of `path`'s JSON; never fails (what went wrong is in `unreadable`).
pub fn describe_file(path: &Path) -> FileSummary {
    let mut out = FileSummary { path: path.display().to_string(), ..Default::default() };
    let bytes = match std::fs::read(path) {
        Ok(b) => b,
        Err(e) => {
            out.unreadable = Some(format!("cannot read the file: {e}"));
            return out;
        }
    };
    let expect_glb = path.extension().is_some_and(|e| e.eq_ignore_ascii_case("glb"));
    let json = match glb::split_container(&bytes, expect_glb) {
        Ok(c) => c.json,
        Err(e) => {
            out.unreadable = Some(format!("{e:#}"));
            return out;
        }
    };
    let v: serde_json::Value = match serde_json::from_slice(json) {
        Ok(v) => v,
        Err(e) => {
            out.unreadable = Some(format!("invalid JSON: {e}"));
            return out;
        }
    };
    out.generator = v["asset"]["generator"].as_str().map(str::to_string);
    out.version = v["asset"]["version"].as_str().map(str::to_string);
    out.scenes = len(&v, "scenes");
    out.nodes = len(&v, "nodes");
    out.meshes = len(&v, "meshes");
    out.materials = len(&v, "materials");
    out.textures = len(&v, "textures");
    out.images = len(&v, "images");
    out.cameras = len(&v, "cameras");
    out.animations = len(&v, "animations");
    out.skins = len(&v, "skins");
    out.punctual_lights = len(&v["extensions"]["KHR_lights_punctual"], "lights");
    out.extensions_used = strings(&v, "extensionsUsed");
    out.extensions_required = strings(&v, "extensionsRequired");
    let mut modes: Vec<(String, usize)> = Vec::new();
    for mesh in v["meshes"].as_array().into_iter().flatten() {
        for prim in mesh["primitives"].as_array().into_iter().flatten() {
            out.primitives += 1;
            let name = match prim["mode"].as_u64().unwrap_or(4) {
                0 => "POINTS",
                1 => "LINES",
                2 => "LINE_LOOP",
                3 => "LINE_STRIP",
                4 => "TRIANGLES",
                5 => "TRIANGLE_STRIP",
                6 => "TRIANGLE_FAN",
                _ => "invalid",
            };
            match modes.iter_mut().find(|(m, _)| m == name) {
                Some((_, n)) => *n += 1,
                None => modes.push((name.to_string(), 1)),
            }
        }
    }
    out.primitive_modes = modes;
    out
}

impl fmt::Display for FileSummary {
    fn fmt(&self, f: &mut fmt::Formatter) -> fmt::Result {
        let list = |v: &[String]| if v.is_empty() { "none".to_string() } else { v.join(", ") };
        writeln!(f, "file       {}", self.path)?;
        if let Some(why) = &self.unreadable {
            return write!(f, "unreadable {why}");
        }
        writeln!(
            f,
            "asset      glTF {}{}",
            self.version.as_deref().unwrap_or("?"),
            self.generator.as_deref().map_or(String::new(), |g| format!(", generator '{g}'"))
        )?;
        writeln!(f, "scenes     {}, nodes {}", self.scenes, self.nodes)?;
        let modes: Vec<String> = self.primitive_modes.iter().map(|(m, n)| format!("{n} {m}")).collect();
        writeln!(f, "meshes     {} ({} primitives: {})", self.meshes, self.primitives, list(&modes))?;
        writeln!(f, "materials  {}, textures {}, images {}", self.materials, self.textures, self.images)?;
        writeln!(f, "cameras    {}", self.cameras)?;
        writeln!(f, "lights     {} punctual", self.punctual_lights)?;
        writeln!(f, "animations {}, skins {}", self.animations, self.skins)?;
        writeln!(f, "extensions used {}", list(&self.extensions_used))?;
        write!(f, "extensions required {}", list(&self.extensions_required))
    }
}
