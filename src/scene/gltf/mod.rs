//! glTF 2.0 loading: `.gltf` (external `.bin` files and base64 `data:` URIs) and `.glb`.
//!
//! The JSON is deserialised with the `gltf` crate's types (and read as plain JSON for the
//! extensions that crate does not model), but nothing is handed to its validation or readers
//! (both index arrays unchecked and can panic on malformed input): every reference, offset,
//! length and count is checked here, and each failure is an error naming the glTF element, e.g.
//! `meshes[2].primitives[0]: index 9041 out of range for 812 vertices`.
//!
//! The way back, any [`Scene`] as glTF, is [`write_gltf`] (`write.rs`).
//!
//! # Material mapping
//!
//! Each glTF material becomes one trisample [`Material`] (same index; the default material, when
//! a primitive has none, is appended after them):
//!
//! | glTF                                                        | trisample      | default |
//! |-------------------------------------------------------------|----------------|---------|
//! | `pbrMetallicRoughness.baseColorFactor` (RGB; A: alpha)      | `base_color`, `alpha` | 1, 1, 1, 1 |
//! | `pbrMetallicRoughness.baseColorTexture` (sRGB RGBA)         | × base colour and alpha | none |
//! | `pbrMetallicRoughness.metallicFactor` × texture B           | `reflectance`  | 1       |
//! | `pbrMetallicRoughness.roughnessFactor` × texture G          | `roughness`    | 1       |
//! | `emissiveFactor` × `KHR_materials_emissive_strength` × `emissiveTexture` (sRGB) | `emittance` | 0 (strength 1) |
//! | `normalTexture` (tangent space, `scale`)                    | shading normal | none |
//! | `occlusionTexture` R (`strength`)                           | × sky and ground light | none |
//! | `KHR_materials_transmission.transmissionFactor`             | `transparency` | 0       |
//! | `KHR_materials_ior.ior`                                     | `ior`          | 1.5     |
//! | `alphaMode` MASK / `alphaCutoff`                            | `alpha_mode`: cut out below the cutoff | OPAQUE, 0.5 |
//! | `alphaMode` BLEND                                           | approximated: cut out below alpha 0.5 | |
//! | `COLOR_0`                                                   | × base colour and alpha | white |
//! | no `material` on a primitive                                | `default`: diffuse grey 0.8, roughness 1, reflectance 0, transparency 0, IOR 1.5 | |
//!
//! The defaults are glTF's (so a material without `pbrMetallicRoughness` is a rough white
//! metal, as the spec says); only the material-less primitive deviates, getting a plain diffuse
//! grey instead of glTF's white metal. Factors outside their glTF range ([0, 1]; IOR ≥ 1;
//! non-negative emission) are errors naming the material.
//!
//! Textures: PNG, JPEG and WebP (`EXT_texture_webp`) images, from a bufferView, a data URI or a
//! file; on TEXCOORD_0 or TEXCOORD_1; with `KHR_texture_transform` (offset, rotation, scale and
//! its texCoord override) and the sampler's wrap modes and filters. An image that cannot be read
//! or decoded (and KTX2 / `KHR_texture_basisu`) is dropped with a note: the material is drawn
//! without that texture. A normal map without TANGENT gets MikkTSpace tangents.
//!
//! What trisample does not model is listed in [`Loaded::ignored`] (never an error): transmission
//! textures, skins, morph targets, animations, orthographic cameras, spot-light cones, primitives
//! that are not triangles (points and lines are skipped) and every other optional extension. An
//! extension in `extensionsRequired` other than [`SUPPORTED_EXTENSIONS`] is an error naming it
//! (Draco's says how to convert the file).
//!
//! # Punctual lights
//!
//! `KHR_lights_punctual`: each node that names a light (`nodes[n].extensions.KHR_lights_punctual
//! .light`) places one [`PunctualLight`]: a point light at the node's world origin, a directional
//! light shining along the node's world −Z (position and scale ignored, as the extension says).
//! `color` and `intensity` (candela for point lights, lux for directional ones) are read as
//! radiometric units (see `scene/lights.rs`); `range` is kept for point lights. Spot lights are
//! loaded as point lights with their cone ignored (listed in [`Loaded::ignored`]). Colours must
//! be finite and non-negative, intensities finite and non-negative, ranges positive; a light
//! index out of range is an error naming the node.
//!
//! # Geometry, nodes, cameras
//!
//! Each TRIANGLES, TRIANGLE_STRIP or TRIANGLE_FAN primitive (indexed or not) becomes one
//! trisample [`Mesh`]; POINTS and LINES primitives are skipped with a note. A glTF mesh used by
//! several nodes is converted once and instanced; `EXT_mesh_gpu_instancing` places it once per
//! instance. Attributes may be float or, with `KHR_mesh_quantization`, (normalized) integers;
//! accessors may be sparse or zero-filled; buffer views may be `EXT_meshopt_compression`-ed.
//! Node transforms (matrix or TRS) are composed parent → child in f64. Missing normals mean flat
//! shading (as glTF asks). Positions must be finite and within ±[`MAX_COORDINATE`], in object
//! and in world space (the watertight ray/triangle test overflows f32 beyond that).
//!
//! A perspective camera's node gives eye (its origin), view direction (−Z) and up (+Y); glTF
//! has no target point, so `target` is placed along the view direction. [`LoadOptions::camera`]
//! picks `cameras[i]` (at the first node that uses it); by default the first perspective camera
//! met in the node hierarchy is used, and a file with none gets a framing camera: 45° vertical
//! field of view, looking at the world bounding box's centre from the front-right and above
//! (glTF is Y-up and models face +Z: from the direction (sin 30°·cos 20°, sin 20°, cos 30°·cos 20°)),
//! just far enough that all eight corners of the box fit the view with a 5 % margin; a flat
//! (ground-plane) scene is moved to the lower part of the image, leaving the top to the sky.
//!
//! The background radiance (glTF has none) comes from the scene's extras,
//! `scenes[i].extras.trisample.background: [r, g, b]`, as [`crate::scene::write_gltf`] writes
//! it; without it the background is black.

mod accessors;
pub(crate) mod base64;
mod camera;
mod data;
mod describe;
mod extensions;
mod fields;
mod glb;
mod ignored;
mod lights;
mod material;
mod mesh;
mod meshopt;
mod nodes;
mod scenes;
mod texture;
mod uri;
mod write;

pub use describe::{describe_file, FileSummary};
pub use extensions::SUPPORTED_EXTENSIONS;
pub use write::{write_gltf, write_gltf_with, BufferMode, EMBED_LIMIT};

use super::info::{scene_info, SceneInfo};
use super::{Instance, Material, Mesh, Scene, Texture};
use anyhow::{anyhow, bail, Result};
use camera::describe_camera;
use data::Buffers;
use glam::Vec3;
use gltf::json::Root;
use ignored::Ignored;
use lights::{convert_light_defs, LightDef};
use nodes::{check_hierarchy, world_bounds};
use scenes::{nothing_to_render, scene_background, scene_name, scene_roots};
use std::collections::HashMap;
use std::path::Path;

/// Largest coordinate magnitude accepted, in object and world space.
pub const MAX_COORDINATE: f64 = 1e18;

/// Choices made while loading.
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct LoadOptions {
    /// Use glTF `cameras[i]` (at the first node that references it); `None`: the first
    /// perspective camera in the hierarchy, or a framing camera when there is none.
    pub camera: Option<usize>,
    /// Load glTF `scenes[i]`; `None`: the file's `scene`, else `scenes[0]`.
    pub scene: Option<usize>,
}

/// A loaded scene and what the loader learnt on the way.
#[derive(Clone, Debug)]
pub struct Loaded {
    pub scene: Scene,
    /// What the file uses that trisample ignores or approximates, one line each (e.g.
    /// "LINES primitives skipped (only triangles are drawn): meshes[0].primitives[1]").
    pub ignored: Vec<String>,
    /// The file's `cameras`, one description each, by index (what [`LoadOptions::camera`] picks
    /// from).
    pub cameras: Vec<String>,
    /// Where the scene's camera came from ("cameras[0] 'main' at nodes[3]", or "default framing
    /// camera").
    pub camera_source: String,
    /// Which lights and background the scene got ([`crate::scene::apply_lighting`]; the loader
    /// leaves the default: the file's own).
    pub lighting: super::Lighting,
}

impl Loaded {
    /// The scene's statistics, with the file's camera count and ignored features.
    pub fn info(&self) -> SceneInfo {
        let mut info = scene_info(&self.scene, &self.ignored);
        info.cameras = self.cameras.len();
        info
    }
}

/// Loads a `.gltf` or `.glb` file with the default options.
pub fn load_scene(path: &Path) -> Result<Scene> {
    Ok(load_scene_with(path, &LoadOptions::default())?.scene)
}

/// Loads a `.gltf` or `.glb` file. Every error message starts with the path and names the
/// element at fault.
pub fn load_scene_with(path: &Path, options: &LoadOptions) -> Result<Loaded> {
    let run = || -> Result<Loaded> {
        let bytes = std::fs::read(path).map_err(|e| anyhow!("cannot read the file: {e}"))?;
        let expect_glb = path.extension().is_some_and(|e| e.eq_ignore_ascii_case("glb"));
        let base_dir = path.parent().unwrap_or(Path::new("."));
        let name = path.file_stem().map_or("scene".into(), |s| s.to_string_lossy().into_owned());
        load_slice(&bytes, expect_glb, base_dir, &name, options)
    };
    run().map_err(|e| anyhow!("{}: {e:#}", path.display()))
}

/// Loads glTF from memory: `base_dir` resolves external buffer URIs, `name` names the scene when
/// the file does not.
pub fn load_slice(
    bytes: &[u8],
    expect_glb: bool,
    base_dir: &Path,
    name: &str,
    options: &LoadOptions,
) -> Result<Loaded> {
    let container = glb::split_container(bytes, expect_glb)?;
    let raw: serde_json::Value =
        serde_json::from_slice(container.json).map_err(|e| anyhow!("invalid glTF JSON: {e}"))?;
    let root = typed_root(&raw)?;
    if !root.asset.version.starts_with("2.") {
        bail!("asset.version is '{}': only glTF 2.x is supported", root.asset.version);
    }
    extensions::check_required(&root)?;
    let mut loader = Loader {
        root: &root,
        raw: &raw,
        buffers: Buffers::new(&root, &raw, base_dir, container.bin),
        mesh_map: vec![None; root.meshes.len()],
        meshes: Vec::new(),
        materials: Vec::new(),
        default_material: None,
        ignored: Ignored::default(),
        textures: Vec::new(),
        image_textures: HashMap::new(),
        light_defs: Vec::new(),
    };
    loader.note_file_level();
    loader.light_defs = convert_light_defs(&root, &mut loader.ignored)?;
    for i in 0..root.materials.len() {
        let mat = loader.convert_material(i)?;
        loader.materials.push(mat);
    }
    loader.build(name, options)
}

/// The document as the `gltf` crate's types.
fn typed_root(raw: &serde_json::Value) -> Result<Root> {
    // The `gltf` crate's types are stricter than the spec in places that do not matter here
    // (KHR_animation_pointer channels without a node, scenes without `nodes`): animations are only
    // counted, so they are left out of what it reads, and a scene's missing node list is empty.
    let mut typed = raw.clone();
    if let Some(o) = typed.as_object_mut() {
        o.remove("animations");
    }
    for scene in typed.get_mut("scenes").and_then(|s| s.as_array_mut()).into_iter().flatten() {
        if scene.is_object() && scene.get("nodes").is_none() {
            scene["nodes"] = serde_json::json!([]);
        }
    }
    serde_json::from_value(typed).map_err(|e| anyhow!("invalid glTF JSON: {e}"))
}

/// The loader's state: the document, its binary data, and what has been converted so far.
struct Loader<'a> {
    root: &'a Root,
    raw: &'a serde_json::Value,
    buffers: Buffers<'a>,
    /// glTF mesh → trisample meshes (one per kept primitive), converted on first use.
    mesh_map: Vec<Option<Vec<u32>>>,
    meshes: Vec<Mesh>,
    materials: Vec<Material>,
    default_material: Option<u32>,
    ignored: Ignored,
    /// Decoded images, and which scene texture each glTF image became (None: it could not be
    /// decoded, noted once).
    textures: Vec<Texture>,
    image_textures: HashMap<usize, Option<u32>>,
    /// `extensions.KHR_lights_punctual.lights`, checked; nodes place them.
    light_defs: Vec<LightDef>,
}

impl Loader<'_> {
    /// Builds the scene `options` picks: walks its hierarchy, checks the placed geometry, and
    /// takes the camera, background and name from the file (or makes them up).
    fn build(mut self, fallback_name: &str, options: &LoadOptions) -> Result<Loaded> {
        let root = self.root;
        let parents = check_hierarchy(root)?;
        let (scene_index, roots) = scene_roots(root, &parents, options.scene)?;
        self.note_other_scenes(scene_index);
        let walk = self.walk(&roots)?;
        if walk.placed.is_empty() {
            return Err(nothing_to_render(scene_index, &self.ignored));
        }
        let (lo, hi) = world_bounds(root, &self.meshes, &walk.placed)?;
        let (camera, camera_source) = self.choose_camera(options, &walk.cameras, lo, hi)?;
        let background = match scene_index {
            Some(s) => scene_background(s, root)?,
            None => Vec3::ZERO,
        };
        let name = scene_name(root, scene_index, fallback_name);
        for note in super::textures::fit_texture_groups(&mut self.textures, &self.materials) {
            self.ignored.note(&note, None);
        }
        let instances = walk.placed.iter().map(|p| Instance { mesh: p.mesh, transform: p.world.as_mat4() }).collect();
        let scene = Scene {
            textures: self.textures,
            name,
            meshes: self.meshes,
            instances,
            materials: self.materials,
            camera,
            background,
            punctual_lights: walk.lights,
            sky: None,
        };
        scene.validate()?;
        let cameras = root.cameras.iter().enumerate().map(|(i, c)| describe_camera(i, c)).collect();
        Ok(Loaded { scene, ignored: self.ignored.into_list(), cameras, camera_source, lighting: Default::default() })
    }

    /// The material of primitives that name none: appended after the file's, on first use.
    fn default_material(&mut self) -> u32 {
        *self.default_material.get_or_insert_with(|| {
            self.materials.push(Material::diffuse("default", Vec3::splat(0.8)));
            (self.materials.len() - 1) as u32
        })
    }
}
