//! The scene's invariants, which every later stage (flattening, texture planning, the GPU
//! uploads, the shaders) relies on without checking again: [`Scene::validate`].

use super::{plan_textures, AlphaMode, Camera, Material, Mesh, Scene};
use anyhow::{bail, Result};

impl Scene {
    /// Checks the invariants every later stage relies on; each failure names the element.
    pub fn validate(&self) -> Result<()> {
        if self.instances.is_empty() {
            bail!("scene '{}' has no instances: nothing to render", self.name);
        }
        for (m, mesh) in self.meshes.iter().enumerate() {
            validate_mesh(m, mesh, self.materials.len())?;
        }
        for (i, inst) in self.instances.iter().enumerate() {
            if inst.mesh as usize >= self.meshes.len() {
                bail!("instances[{i}]: mesh {} out of range for {} meshes", inst.mesh, self.meshes.len());
            }
            if !inst.transform.is_finite() {
                bail!("instances[{i}]: transform is not finite");
            }
        }
        for (i, t) in self.textures.iter().enumerate() {
            if t.width == 0 || t.height == 0 || t.rgba8.len() != t.width as usize * t.height as usize * 4 {
                bail!(
                    "textures[{i}] ('{}'): {}x{} with {} bytes of RGBA8 (must be non-empty, 4 bytes a texel)",
                    t.name,
                    t.width,
                    t.height,
                    t.rgba8.len()
                );
            }
        }
        for (i, mat) in self.materials.iter().enumerate() {
            validate_material(i, mat)?;
            validate_texture_refs(i, mat, self.textures.len())?;
        }
        if let Some(sky) = &self.sky {
            sky.validate()?;
        }
        plan_textures(self)?;
        for (i, light) in self.punctual_lights.iter().enumerate() {
            light.validate(i)?;
        }
        validate_camera(&self.camera)
    }
}

/// meshes[`m`]: triangles, a material among `materials`, per-vertex arrays as long as the
/// positions (or empty) and finite, indices in range.
fn validate_mesh(m: usize, mesh: &Mesh, materials: usize) -> Result<()> {
    let n = mesh.positions.len();
    if mesh.indices.is_empty() {
        bail!("meshes[{m}] ('{}'): no triangles", mesh.name);
    }
    if mesh.material as usize >= materials {
        bail!("meshes[{m}] ('{}'): material {} out of range for {} materials", mesh.name, mesh.material, materials);
    }
    if !mesh.normals.is_empty() && mesh.normals.len() != n {
        bail!("meshes[{m}] ('{}'): {} normals for {} positions", mesh.name, mesh.normals.len(), n);
    }
    if let Some(i) = mesh.positions.iter().position(|p| !p.is_finite()) {
        bail!("meshes[{m}] ('{}'): position {i} is not finite ({})", mesh.name, mesh.positions[i]);
    }
    if !mesh.uvs.is_empty() && mesh.uvs.len() != n {
        bail!("meshes[{m}] ('{}'): {} uvs for {} positions", mesh.name, mesh.uvs.len(), n);
    }
    if let Some(i) = mesh.uvs.iter().position(|p| !p.is_finite()) {
        bail!("meshes[{m}] ('{}'): uv {i} is not finite ({})", mesh.name, mesh.uvs[i]);
    }
    if let Some(i) = mesh.normals.iter().position(|p| !p.is_finite()) {
        bail!("meshes[{m}] ('{}'): normal {i} is not finite", mesh.name);
    }
    for (what, len, finite) in [
        ("uvs1", mesh.uvs1.len(), mesh.uvs1.iter().all(|v| v.is_finite())),
        ("colours", mesh.colors.len(), mesh.colors.iter().all(|v| v.is_finite())),
        ("tangents", mesh.tangents.len(), mesh.tangents.iter().all(|v| v.is_finite())),
    ] {
        if len != 0 && len != n {
            bail!("meshes[{m}] ('{}'): {len} {what} for {n} positions", mesh.name);
        }
        if !finite {
            bail!("meshes[{m}] ('{}'): {what} are not all finite", mesh.name);
        }
    }
    for tri in &mesh.indices {
        if let Some(&bad) = tri.iter().find(|&&i| i as usize >= n) {
            bail!("meshes[{m}] ('{}'): index {bad} out of range for {n} vertices", mesh.name);
        }
    }
    Ok(())
}

/// materials[`i`]'s texture references: each to one of `textures`, on TEXCOORD_0 or 1, with a
/// finite transform.
fn validate_texture_refs(i: usize, mat: &Material, textures: usize) -> Result<()> {
    for (role, t, _) in mat.texture_refs() {
        if t.texture as usize >= textures {
            bail!(
                "materials[{i}] ('{}'): {role} texture {} out of range for {} textures",
                mat.name,
                t.texture,
                textures
            );
        }
        if t.tex_coord > 1 {
            bail!("materials[{i}] ('{}'): {role} texture on TEXCOORD_{} (only 0 and 1)", mat.name, t.tex_coord);
        }
        if !t.transform.iter().flatten().all(|v| v.is_finite()) {
            bail!("materials[{i}] ('{}'): {role} texture transform is not finite", mat.name);
        }
    }
    Ok(())
}

fn validate_material(i: usize, m: &Material) -> anyhow::Result<()> {
    let unit = |v: f32| (0.0..=1.0).contains(&v);
    let ok = m.base_color.is_finite()
        && m.emittance.is_finite()
        && m.emittance.min_element() >= 0.0
        && unit(m.roughness)
        && unit(m.reflectance)
        && unit(m.transparency)
        && m.ior.is_finite()
        && m.ior >= 1.0
        && unit(m.alpha)
        && m.normal_scale.is_finite()
        && unit(m.occlusion_strength)
        && match m.alpha_mode {
            AlphaMode::Opaque => true,
            AlphaMode::Mask { cutoff } => cutoff.is_finite() && cutoff >= 0.0,
        };
    if !ok {
        anyhow::bail!(
            "materials[{i}] ('{}'): properties out of range (roughness, reflectance, transparency, alpha and occlusion strength in [0, 1], IOR >= 1, finite non-negative emittance, finite normal scale, alpha cutoff >= 0): {m:?}",
            m.name
        );
    }
    Ok(())
}

pub(super) fn validate_camera(c: &Camera) -> anyhow::Result<()> {
    let dir = c.target - c.eye;
    if !(c.eye.is_finite() && c.target.is_finite() && c.up.is_finite()) {
        anyhow::bail!("camera: eye, target and up must be finite");
    }
    if dir.length_squared() == 0.0 || dir.cross(c.up).length_squared() == 0.0 {
        anyhow::bail!("camera: eye equals target, or up is parallel to the view direction");
    }
    if !(c.fov_y_deg > 0.0 && c.fov_y_deg < 180.0) {
        anyhow::bail!("camera: vertical field of view {} is not in (0, 180) degrees", c.fov_y_deg);
    }
    Ok(())
}
