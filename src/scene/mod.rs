//! The scene model: meshes, instances with transforms, materials (the paper's five properties plus
//! a base colour), a camera, area lights (emissive triangles) and punctual lights (point and
//! directional, `lights.rs`). No Vulkan here.

mod cornell;
mod features;
mod flatten;
mod gen;
mod gltf;
mod info;
mod lights;
pub mod path;
pub mod reproject;
pub mod suite;

pub use self::gltf::{
    load_scene, load_scene_with, load_slice, LoadOptions, Loaded, MAX_COORDINATE, SUPPORTED_EXTENSIONS,
};
pub use cornell::cornell_box;
pub use features::ShadingFeatures;
pub use flatten::{WorldGeometry, WorldLight};
pub use gen::{checker_scene, heavy_scene, uv_sphere, write_gltf, write_gltf_with, BufferMode, EMBED_LIMIT};
pub use info::{scene_info, SceneInfo};
pub use lights::{PunctualKind, PunctualLight};

use glam::{Mat4, Vec2, Vec3};

/// Textures a scene may have (the shader's fixed-size sampler array).
pub const MAX_TEXTURES: usize = 16;

/// A material: exactly the paper's five properties plus a base colour.
#[derive(Clone, Debug, PartialEq)]
pub struct Material {
    pub name: String,
    /// Diffuse albedo, and the tint of metallic reflection and of transmission.
    pub base_color: Vec3,
    /// Emitted radiance (W·sr⁻¹·m⁻², linear RGB). Non-zero makes every triangle an area light.
    pub emittance: Vec3,
    /// 0 = perfect mirror; larger widens the specular lobe.
    pub roughness: f32,
    /// Share of light reflected specularly (metal / mirror), in [0, 1].
    pub reflectance: f32,
    /// Share of the non-metallic part transmitted through a dielectric, in [0, 1].
    pub transparency: f32,
    /// Index of refraction of the dielectric (and of its Fresnel reflection).
    pub ior: f32,
    /// A texture (index into `Scene::textures`) multiplying `base_color`, sampled at the mesh's
    /// `uvs` (glTF `baseColorTexture`, REPEAT wrapping, trilinear mip-mapping).
    pub base_color_texture: Option<u32>,
}

/// An RGBA8 image in sRGB (alpha unused), rows top to bottom; uv (0, 0) is its top-left corner.
#[derive(Clone, Debug, PartialEq)]
pub struct Texture {
    pub name: String,
    pub width: u32,
    pub height: u32,
    pub rgba8: Vec<u8>,
}

impl Material {
    pub fn diffuse(name: &str, base_color: Vec3) -> Self {
        Material {
            name: name.to_string(),
            base_color,
            emittance: Vec3::ZERO,
            roughness: 1.0,
            reflectance: 0.0,
            transparency: 0.0,
            ior: 1.5,
            base_color_texture: None,
        }
    }

    pub fn is_emissive(&self) -> bool {
        self.emittance.max_element() > 0.0
    }
}

/// A triangle mesh in object space with one material.
#[derive(Clone, Debug)]
pub struct Mesh {
    pub name: String,
    pub positions: Vec<Vec3>,
    /// Per-vertex normals; empty means flat shading with the geometric normal.
    pub normals: Vec<Vec3>,
    pub indices: Vec<[u32; 3]>,
    pub material: u32,
    /// Per-vertex texture coordinates (glTF TEXCOORD_0); empty means none (uv 0 everywhere).
    pub uvs: Vec<Vec2>,
}

/// One placement of a mesh in the world.
#[derive(Clone, Debug)]
pub struct Instance {
    pub mesh: u32,
    pub transform: Mat4,
}

/// A pinhole camera.
#[derive(Clone, Debug, PartialEq)]
pub struct Camera {
    pub eye: Vec3,
    pub target: Vec3,
    pub up: Vec3,
    /// Vertical field of view in degrees.
    pub fov_y_deg: f32,
}

/// Everything a frame needs to know about the world.
#[derive(Clone, Debug)]
pub struct Scene {
    pub name: String,
    pub meshes: Vec<Mesh>,
    pub instances: Vec<Instance>,
    pub materials: Vec<Material>,
    pub camera: Camera,
    /// Radiance returned by rays that leave the scene.
    pub background: Vec3,
    /// Point and directional lights (glTF `KHR_lights_punctual`), besides the emissive triangles.
    pub punctual_lights: Vec<PunctualLight>,
    /// Base-colour textures that materials refer to by index.
    pub textures: Vec<Texture>,
}

impl Scene {
    /// Checks the invariants every later stage relies on; each failure names the element.
    pub fn validate(&self) -> anyhow::Result<()> {
        use anyhow::bail;
        if self.instances.is_empty() {
            bail!("scene '{}' has no instances: nothing to render", self.name);
        }
        for (m, mesh) in self.meshes.iter().enumerate() {
            let n = mesh.positions.len();
            if mesh.indices.is_empty() {
                bail!("meshes[{m}] ('{}'): no triangles", mesh.name);
            }
            if mesh.material as usize >= self.materials.len() {
                bail!(
                    "meshes[{m}] ('{}'): material {} out of range for {} materials",
                    mesh.name,
                    mesh.material,
                    self.materials.len()
                );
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
            for tri in &mesh.indices {
                if let Some(&bad) = tri.iter().find(|&&i| i as usize >= n) {
                    bail!("meshes[{m}] ('{}'): index {bad} out of range for {n} vertices", mesh.name);
                }
            }
        }
        for (i, inst) in self.instances.iter().enumerate() {
            if inst.mesh as usize >= self.meshes.len() {
                bail!("instances[{i}]: mesh {} out of range for {} meshes", inst.mesh, self.meshes.len());
            }
            if !inst.transform.is_finite() {
                bail!("instances[{i}]: transform is not finite");
            }
        }
        if self.textures.len() > MAX_TEXTURES {
            bail!("scene '{}': {} textures, at most {MAX_TEXTURES} are supported", self.name, self.textures.len());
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
            if let Some(t) = mat.base_color_texture {
                if t as usize >= self.textures.len() {
                    bail!(
                        "materials[{i}] ('{}'): base colour texture {t} out of range for {} textures",
                        mat.name,
                        self.textures.len()
                    );
                }
            }
        }
        for (i, light) in self.punctual_lights.iter().enumerate() {
            light.validate(i)?;
        }
        validate_camera(&self.camera)
    }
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
        && m.ior >= 1.0;
    if !ok {
        anyhow::bail!(
            "materials[{i}] ('{}'): properties out of range (roughness, reflectance and transparency in [0, 1], IOR >= 1, finite non-negative emittance): {m:?}",
            m.name
        );
    }
    Ok(())
}

fn validate_camera(c: &Camera) -> anyhow::Result<()> {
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
