//! The scene model: meshes, instances with transforms, materials (the paper's five properties plus
//! a base colour, and the textures and maps that feed them), a camera, area lights (emissive
//! triangles), punctual lights (point and directional, `lights.rs`) and an optional sky
//! (`rig.rs`, the default light rig). [`Scene::validate`] (`validate.rs`) checks what every later
//! stage relies on. No Vulkan here.

mod cornell;
mod exposure;
mod features;
mod flatten;
mod gen;
mod gltf;
mod info;
mod interior;
mod lights;
pub mod path;
pub mod reach;
pub mod rig;
pub mod suite;
mod tangents;
mod textures;
mod validate;

pub use self::gltf::{
    describe_file, load_scene, load_scene_with, load_slice, write_gltf, write_gltf_with, BufferMode, FileSummary,
    LoadOptions, Loaded, EMBED_LIMIT, MAX_COORDINATE, SUPPORTED_EXTENSIONS,
};
pub use cornell::cornell_box;
pub use exposure::{auto_exposure, meter, Exposure};
pub use features::ShadingFeatures;
pub use flatten::{WorldGeometry, WorldLight};
pub use gen::{checker_scene, heavy_scene, uv_sphere};
pub use info::{scene_info, SceneInfo};
pub use interior::interior_scene;
pub use lights::{PunctualKind, PunctualLight};
pub use rig::{
    apply_lighting, apply_lighting_exposed, default_rig, has_own_lights, BackgroundChoice, Lighting, LightsChoice, Sky,
};
pub use tangents::generate_tangents;
pub use textures::{plan_textures, TextureGroup, TexturePlan, TextureUse, MAX_GROUP_LAYERS, MAX_TEXTURE_GROUPS};

use glam::{Mat4, Vec2, Vec3, Vec4};
use validate::validate_camera;

/// How texture coordinates outside [0, 1] are wrapped (glTF sampler `wrapS` / `wrapT`).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum Wrap {
    #[default]
    Repeat,
    MirroredRepeat,
    ClampToEdge,
}

/// Texel filtering (glTF `magFilter` and the texel part of `minFilter`).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum Filter {
    Nearest,
    #[default]
    Linear,
}

/// How a texture is sampled: glTF's sampler. The default (a texture without sampler, or with
/// undefined filters) is REPEAT and trilinear.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct SamplerDesc {
    pub wrap_s: Wrap,
    pub wrap_t: Wrap,
    pub mag: Filter,
    pub min: Filter,
    /// Between mip levels; `None`: only level 0 (glTF minFilter NEAREST or LINEAR).
    pub mipmap: Option<Filter>,
}

impl Default for SamplerDesc {
    fn default() -> Self {
        SamplerDesc {
            wrap_s: Wrap::Repeat,
            wrap_t: Wrap::Repeat,
            mag: Filter::Linear,
            min: Filter::Linear,
            mipmap: Some(Filter::Linear),
        }
    }
}

/// A material's use of a texture: which image, which uv set, the uv transform and the sampler.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TextureRef {
    /// Index into [`Scene::textures`].
    pub texture: u32,
    /// The uv set: 0 = [`Mesh::uvs`] (TEXCOORD_0), 1 = [`Mesh::uvs1`] (TEXCOORD_1).
    pub tex_coord: u32,
    /// `KHR_texture_transform` as rows of a 2×3 matrix: uv' = (row0 · (u, v, 1), row1 · (u, v, 1)).
    pub transform: [[f32; 3]; 2],
    pub sampler: SamplerDesc,
}

impl TextureRef {
    /// Texture `texture` on TEXCOORD_0, no transform, REPEAT and trilinear.
    pub fn new(texture: u32) -> Self {
        TextureRef { texture, tex_coord: 0, transform: UV_IDENTITY, sampler: SamplerDesc::default() }
    }

    /// The transformed uv.
    pub fn apply(&self, uv: Vec2) -> Vec2 {
        let [a, b] = self.transform;
        Vec2::new(a[0] * uv.x + a[1] * uv.y + a[2], b[0] * uv.x + b[1] * uv.y + b[2])
    }
}

/// The identity uv transform.
pub const UV_IDENTITY: [[f32; 3]; 2] = [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0]];

/// Whether a surface is cut out by its alpha (glTF `alphaMode`; BLEND is loaded as a MASK, see
/// the glTF loader).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub enum AlphaMode {
    #[default]
    Opaque,
    /// Rays pass where alpha (factor × texture × vertex colour) is below `cutoff`.
    Mask { cutoff: f32 },
}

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
    /// A texture multiplying `base_color` (RGB, sRGB-encoded) and `alpha` (A) (glTF
    /// `baseColorTexture`).
    pub base_color_texture: Option<TextureRef>,
    /// Coverage for [`AlphaMode::Mask`] (glTF `baseColorFactor` alpha); unused when opaque.
    pub alpha: f32,
    pub alpha_mode: AlphaMode,
    /// Linear texture: B multiplies `reflectance` (metallic), G `roughness` (glTF
    /// `metallicRoughnessTexture`).
    pub metallic_roughness_texture: Option<TextureRef>,
    /// Tangent-space normal map (linear, RGB = XYZ · 0.5 + 0.5), with glTF `normalTexture.scale`
    /// scaling its X and Y.
    pub normal_texture: Option<TextureRef>,
    pub normal_scale: f32,
    /// Linear texture: R is the ambient occlusion of the sky and ground light (glTF
    /// `occlusionTexture`), applied as 1 + strength · (R − 1).
    pub occlusion_texture: Option<TextureRef>,
    pub occlusion_strength: f32,
    /// An sRGB texture multiplying `emittance` (glTF `emissiveTexture`).
    pub emissive_texture: Option<TextureRef>,
    /// glTF `doubleSided`: the surface emits from both sides. Otherwise only to the side its
    /// vertex normals point to; every surface is seen and lit from both sides either way.
    pub double_sided: bool,
}

/// An RGBA8 image, rows top to bottom; uv (0, 0) is its top-left corner. Whether its RGB is
/// sRGB-encoded depends on what uses it (base colour and emission: sRGB; the other maps: linear).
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
            alpha: 1.0,
            alpha_mode: AlphaMode::Opaque,
            metallic_roughness_texture: None,
            normal_texture: None,
            normal_scale: 1.0,
            occlusion_texture: None,
            occlusion_strength: 1.0,
            emissive_texture: None,
            double_sided: false,
        }
    }

    /// Every texture the material uses, with its role and whether it is sRGB-encoded.
    pub fn texture_refs(&self) -> impl Iterator<Item = (&'static str, &TextureRef, bool)> {
        [
            ("base colour", &self.base_color_texture, true),
            ("metallic-roughness", &self.metallic_roughness_texture, false),
            ("normal", &self.normal_texture, false),
            ("occlusion", &self.occlusion_texture, false),
            ("emissive", &self.emissive_texture, true),
        ]
        .into_iter()
        .filter_map(|(role, t, srgb)| t.as_ref().map(|t| (role, t, srgb)))
    }

    pub fn is_masked(&self) -> bool {
        matches!(self.alpha_mode, AlphaMode::Mask { .. })
    }

    pub fn is_emissive(&self) -> bool {
        self.emittance.max_element() > 0.0
    }
}

/// A triangle mesh in object space with one material.
#[derive(Clone, Debug, Default)]
pub struct Mesh {
    pub name: String,
    pub positions: Vec<Vec3>,
    /// Per-vertex normals; empty means flat shading with the geometric normal.
    pub normals: Vec<Vec3>,
    pub indices: Vec<[u32; 3]>,
    pub material: u32,
    /// Per-vertex texture coordinates (glTF TEXCOORD_0); empty means none (uv 0 everywhere).
    pub uvs: Vec<Vec2>,
    /// A second uv set (glTF TEXCOORD_1), for textures that name it; empty means none.
    pub uvs1: Vec<Vec2>,
    /// Per-vertex linear RGBA multiplying the base colour and alpha (glTF COLOR_0); empty: white.
    pub colors: Vec<Vec4>,
    /// Per-vertex tangents (xyz) with the bitangent's sign (w = ±1) for normal maps (glTF
    /// TANGENT, or generated with MikkTSpace); empty means none.
    pub tangents: Vec<Vec4>,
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
    /// Images that materials refer to by index ([`TextureRef::texture`]).
    pub textures: Vec<Texture>,
    /// A sky: the radiance of rays that leave the scene (replacing `background`) and a light
    /// from every direction above the horizon (the default light rig, `rig.rs`).
    pub sky: Option<Sky>,
}
