//! A scene's statistics for `scene-info`: sizes, lights, which material features it uses, and
//! what its file used that trisample ignores.

use super::Scene;
use glam::DVec3;
use std::fmt;

/// What a scene holds. Only materials of meshes that are placed by some instance count towards
/// `features_used`.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct SceneInfo {
    pub name: String,
    pub meshes: usize,
    pub instances: usize,
    /// World triangles: each instance counts its mesh's triangles.
    pub triangles: u64,
    pub materials: usize,
    /// Emissive world triangles (the area lights).
    pub lights: u64,
    /// Point and directional lights.
    pub punctual_lights: usize,
    /// Cameras the scene's file offers (a built-in scene: its one camera; a glTF file without
    /// cameras: 0, and a framing camera is used).
    pub cameras: usize,
    /// World-space bounding box of all placed triangles.
    pub bounds_min: [f32; 3],
    pub bounds_max: [f32; 3],
    /// Of "emissive" (emittance > 0), "reflection" (reflectance > 0), "transparency"
    /// (transparency > 0), "roughness" (a reflective or transparent material with roughness > 0,
    /// i.e. glossy rather than perfectly specular), "vertex normals" (per-vertex normals) and
    /// "instancing" (a mesh placed more than once), "punctual lights" (point or directional
    /// lights), "base colour textures", "metallic-roughness textures", "normal maps",
    /// "occlusion textures", "emissive textures", "TEXCOORD_1", "vertex colours", "alpha mask"
    /// and "sky", in that order.
    pub features_used: Vec<String>,
    /// What the scene's file used that trisample ignores (see [`crate::scene::Loaded::ignored`]).
    pub ignored: Vec<String>,
}

/// Statistics of `scene`; `ignored` is what the loader reported (empty for built-in scenes).
pub fn scene_info(scene: &Scene, ignored: &[String]) -> SceneInfo {
    let mut triangles = 0u64;
    let mut lights = 0u64;
    let mut uses = vec![0usize; scene.meshes.len()];
    let (mut lo, mut hi) = (DVec3::splat(f64::INFINITY), DVec3::splat(f64::NEG_INFINITY));
    for inst in &scene.instances {
        let Some(mesh) = scene.meshes.get(inst.mesh as usize) else { continue };
        uses[inst.mesh as usize] += 1;
        let n = mesh.indices.len() as u64;
        triangles += n;
        if scene.materials.get(mesh.material as usize).is_some_and(|m| m.is_emissive()) {
            lights += n;
        }
        let m = inst.transform.as_dmat4();
        for p in &mesh.positions {
            let w = m.transform_point3(p.as_dvec3());
            lo = lo.min(w);
            hi = hi.max(w);
        }
    }
    if triangles == 0 {
        (lo, hi) = (DVec3::ZERO, DVec3::ZERO);
    }
    let placed: Vec<_> = scene.meshes.iter().zip(&uses).filter(|(_, &u)| u > 0).map(|(m, _)| m).collect();
    let used_materials: Vec<_> = placed.iter().filter_map(|m| scene.materials.get(m.material as usize)).collect();
    let any = |f: &dyn Fn(&super::Material) -> bool| used_materials.iter().any(|m| f(m));
    let mut features = Vec::new();
    let mut flag = |on: bool, name: &str| {
        if on {
            features.push(name.to_string());
        }
    };
    flag(any(&|m| m.is_emissive()), "emissive");
    flag(any(&|m| m.reflectance > 0.0), "reflection");
    flag(any(&|m| m.transparency > 0.0), "transparency");
    flag(any(&|m| (m.reflectance > 0.0 || m.transparency > 0.0) && m.roughness > 0.0), "roughness");
    flag(placed.iter().any(|m| !m.normals.is_empty()), "vertex normals");
    flag(uses.iter().any(|&u| u > 1), "instancing");
    flag(!scene.punctual_lights.is_empty(), "punctual lights");
    flag(any(&|m| m.base_color_texture.is_some()), "base colour textures");
    flag(any(&|m| m.metallic_roughness_texture.is_some()), "metallic-roughness textures");
    flag(any(&|m| m.normal_texture.is_some()), "normal maps");
    flag(any(&|m| m.occlusion_texture.is_some()), "occlusion textures");
    flag(any(&|m| m.emissive_texture.is_some()), "emissive textures");
    flag(any(&|m| m.texture_refs().any(|(_, t, _)| t.tex_coord == 1)), "TEXCOORD_1");
    flag(placed.iter().any(|m| !m.colors.is_empty()), "vertex colours");
    flag(any(&|m| m.is_masked()), "alpha mask");
    flag(scene.sky.is_some(), "sky");
    SceneInfo {
        name: scene.name.clone(),
        meshes: scene.meshes.len(),
        instances: scene.instances.len(),
        triangles,
        materials: scene.materials.len(),
        lights,
        punctual_lights: scene.punctual_lights.len(),
        cameras: 1,
        bounds_min: lo.as_vec3().to_array(),
        bounds_max: hi.as_vec3().to_array(),
        features_used: features,
        ignored: ignored.to_vec(),
    }
}

impl fmt::Display for SceneInfo {
    fn fmt(&self, f: &mut fmt::Formatter) -> fmt::Result {
        let list = |v: &[String]| if v.is_empty() { "none".to_string() } else { v.join(", ") };
        writeln!(f, "scene      {}", self.name)?;
        writeln!(f, "meshes     {}", self.meshes)?;
        writeln!(f, "instances  {}", self.instances)?;
        writeln!(f, "triangles  {}", self.triangles)?;
        writeln!(f, "materials  {}", self.materials)?;
        writeln!(f, "lights     {} emissive triangles, {} punctual", self.lights, self.punctual_lights)?;
        let cams = if self.cameras == 0 { " (a default framing camera is used)" } else { "" };
        writeln!(f, "cameras    {}{cams}", self.cameras)?;
        let [a, b, c] = self.bounds_min;
        let [x, y, z] = self.bounds_max;
        writeln!(f, "bounds     ({a}, {b}, {c}) .. ({x}, {y}, {z})")?;
        writeln!(f, "features   {}", list(&self.features_used))?;
        if self.ignored.is_empty() {
            write!(f, "ignored    none")
        } else {
            write!(f, "ignored")?;
            for line in &self.ignored {
                write!(f, "\n  - {line}")?;
            }
            Ok(())
        }
    }
}
