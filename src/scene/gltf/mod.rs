//! glTF 2.0 loading: `.gltf` (external `.bin` files and base64 `data:` URIs) and `.glb`.
//!
//! The JSON is deserialised with the `gltf` crate's types (and read as plain JSON for the
//! extensions that crate does not model), but nothing is handed to its validation or readers
//! (both index arrays unchecked and can panic on malformed input): every reference, offset,
//! length and count is checked here, and each failure is an error naming the glTF element, e.g.
//! `meshes[2].primitives[0]: index 9041 out of range for 812 vertices`.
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

pub(crate) mod base64;
mod data;
mod describe;
mod material;
mod mesh;
mod meshopt;

pub use describe::{describe_file, FileSummary};

use super::info::{scene_info, SceneInfo};
use super::{Camera, Instance, Material, Mesh, PunctualKind, PunctualLight, Scene, Texture};
use anyhow::{anyhow, bail, Result};
use data::Buffers;
use glam::{DMat4, DQuat, DVec3, Vec3};
use gltf::json::accessor::Type;
use gltf::json::camera::Type as CameraType;
use gltf::json::validation::Checked;
use gltf::json::Root;
use std::collections::HashMap;
use std::path::Path;

/// Extensions whose content the loader maps (a file may require these).
pub const SUPPORTED_EXTENSIONS: &[&str] = &[
    "KHR_materials_emissive_strength",
    "KHR_materials_transmission",
    "KHR_materials_ior",
    "KHR_lights_punctual",
    "KHR_texture_transform",
    "KHR_mesh_quantization",
    "EXT_meshopt_compression",
    "KHR_meshopt_compression",
    "EXT_mesh_gpu_instancing",
    "EXT_texture_webp",
];

/// Extensions a file may require that are approximated rather than honoured (listed in
/// [`Loaded::ignored`] with what was done).
pub const APPROXIMATED_EXTENSIONS: &[(&str, &str)] = &[
    ("KHR_materials_unlit", "approximated: unlit materials are lit like the others"),
    ("KHR_materials_variants", "approximated: each primitive's default material is used"),
    (
        "KHR_materials_pbrSpecularGlossiness",
        "approximated: diffuse → base colour, 1 − glossiness → roughness, no metal; specular ignored",
    ),
];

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

/// Why a required extension cannot be honoured, with what to do about it.
fn unsupported_reason(ext: &str) -> Option<&'static str> {
    match ext {
        "KHR_draco_mesh_compression" => Some(
            "Draco-compressed meshes are not supported (no maintained Rust decoder); convert the file first, e.g. `npx @gltf-transform/cli copy in.glb out.glb` (decodes Draco) or `gltfpack -i in.glb -o out.glb` (re-encodes with meshopt, which trisample reads)",
        ),
        "KHR_texture_basisu" => Some(
            "KTX2 / Basis Universal textures are not supported; convert them to PNG or JPEG, e.g. `npx @gltf-transform/cli png in.glb out.glb`",
        ),
        _ => None,
    }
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
    let container = data::split_container(bytes, expect_glb)?;
    let raw: serde_json::Value =
        serde_json::from_slice(container.json).map_err(|e| anyhow!("invalid glTF JSON: {e}"))?;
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
    let root: Root = serde_json::from_value(typed).map_err(|e| anyhow!("invalid glTF JSON: {e}"))?;
    if !root.asset.version.starts_with("2.") {
        bail!("asset.version is '{}': only glTF 2.x is supported", root.asset.version);
    }
    let unsupported: Vec<&str> = root
        .extensions_required
        .iter()
        .map(String::as_str)
        .filter(|e| !SUPPORTED_EXTENSIONS.contains(e) && !APPROXIMATED_EXTENSIONS.iter().any(|(a, _)| a == e))
        .collect();
    if !unsupported.is_empty() {
        let reasons: Vec<String> =
            unsupported.iter().filter_map(|e| unsupported_reason(e).map(|r| format!("{e}: {r}"))).collect();
        bail!(
            "extensionsRequired: trisample cannot honour {} (supported: {}){}{}",
            unsupported.join(", "),
            SUPPORTED_EXTENSIONS.join(", "),
            if reasons.is_empty() { "" } else { ". " },
            reasons.join(". ")
        );
    }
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

/// A glTF punctual light before a node places it.
struct LightDef {
    /// Point (or spot, drawn as a point); else directional.
    point: bool,
    color: Vec3,
    intensity: f32,
    range: Option<f32>,
}

/// A mesh placement found while walking the hierarchy.
struct Placed {
    node: usize,
    mesh: u32,
    world: DMat4,
}

impl Loader<'_> {
    fn note_file_level(&mut self) {
        let root = self.root;
        for ext in &root.extensions_used {
            if SUPPORTED_EXTENSIONS.contains(&ext.as_str()) {
                continue;
            }
            if let Some((_, what)) = APPROXIMATED_EXTENSIONS.iter().find(|(a, _)| a == ext) {
                self.ignored.note(&format!("{ext} {what}"), None);
                continue;
            }
            let why = match ext.as_str() {
                "KHR_draco_mesh_compression" => {
                    "Draco primitives are drawn from their uncompressed fallback, or skipped"
                }
                "KHR_texture_basisu" => "KTX2 textures are drawn from their PNG/JPEG fallback, or dropped",
                "KHR_materials_volume"
                | "KHR_materials_specular"
                | "KHR_materials_clearcoat"
                | "KHR_materials_sheen"
                | "KHR_materials_iridescence"
                | "KHR_materials_anisotropy"
                | "KHR_materials_dispersion" => "the paper's material model has no such lobe",
                _ => "extension not supported",
            };
            self.ignored.note(&format!("{ext} ignored ({why})"), None);
        }
        let animations = self.raw["animations"].as_array().map_or(0, Vec::len);
        if animations > 0 {
            self.ignored.note(&format!("{animations} animations ignored"), None);
        }
    }

    fn build(mut self, fallback_name: &str, options: &LoadOptions) -> Result<Loaded> {
        let root = self.root;
        let parents = check_hierarchy(root)?;
        let (scene_index, roots) = scene_roots(root, &parents, options.scene)?;
        if root.scenes.len() > 1 {
            let s = scene_index.unwrap_or(0);
            self.ignored.note(
                &format!(
                    "scenes other than scenes[{s}] ignored ({} scenes in the file; --scene-index picks one)",
                    root.scenes.len()
                ),
                None,
            );
        }

        // Walk the hierarchy (iteratively: a deep chain of nodes must not overflow the stack).
        let mut placed = Vec::new();
        let mut camera_nodes: Vec<(usize, usize, DMat4)> = Vec::new();
        let mut punctual_lights = Vec::new();
        let mut stack: Vec<(usize, DMat4)> = roots.iter().rev().map(|&n| (n, DMat4::IDENTITY)).collect();
        while let Some((n, parent)) = stack.pop() {
            let node = &root.nodes[n]; // in range: check_hierarchy / scene_roots
            let world = parent * local_transform(n, node)?;
            if !world.is_finite() {
                bail!("{}: the composed world transform is not finite", node_name(root, n));
            }
            if let Some(mesh) = node.mesh {
                let m = mesh.value();
                if m >= root.meshes.len() {
                    bail!("nodes[{n}].mesh: mesh {m} out of range for {} meshes", root.meshes.len());
                }
                if node.skin.is_some() {
                    self.ignored.note("skins ignored (meshes drawn in their bind pose)", Some(format!("nodes[{n}]")));
                }
                let ids = self.convert_mesh(m)?;
                let transforms = self.instancing(n)?;
                for local in transforms.as_deref().unwrap_or(&[DMat4::IDENTITY]) {
                    let w = world * *local;
                    if !w.is_finite() {
                        bail!("nodes[{n}].extensions.EXT_mesh_gpu_instancing: an instance transform is not finite");
                    }
                    for &mesh in &ids {
                        placed.push(Placed { node: n, mesh, world: w });
                    }
                }
            }
            if let Some(cam) = node.camera {
                let c = cam.value();
                if c >= root.cameras.len() {
                    bail!("nodes[{n}].camera: camera {c} out of range for {} cameras", root.cameras.len());
                }
                camera_nodes.push((c, n, world));
            }
            if let Some(light) = node.extensions.as_ref().and_then(|e| e.khr_lights_punctual.as_ref()) {
                punctual_lights.push(self.place_light(n, light.light.value(), world)?);
            }
            for child in node.children.iter().flatten().rev() {
                stack.push((child.value(), world));
            }
        }
        let scene_label = scene_index.map_or("the file".to_string(), |s| format!("scenes[{s}]"));
        if placed.is_empty() {
            let skipped: Vec<&str> =
                self.ignored.entries.iter().filter(|(w, _)| w.contains("skipped")).map(|(w, _)| w.as_str()).collect();
            bail!(
                "{scene_label}: no node places a triangle mesh: nothing to render{}",
                if skipped.is_empty() { String::new() } else { format!(" ({})", skipped.join("; ")) }
            );
        }

        // World-space bounds, and the coordinate limit after each node's transform.
        let (mut lo, mut hi) = (DVec3::splat(f64::INFINITY), DVec3::splat(f64::NEG_INFINITY));
        for p in &placed {
            let mesh = &self.meshes[p.mesh as usize];
            for (i, v) in mesh.positions.iter().enumerate() {
                let w = p.world.transform_point3(v.as_dvec3());
                let within = w.is_finite() && w.abs().max_element() <= MAX_COORDINATE;
                if !within {
                    bail!(
                        "{}: mesh '{}' position {i} lands at {w} in world space: coordinates must be finite and within ±{MAX_COORDINATE:e}",
                        node_name(root, p.node),
                        mesh.name
                    );
                }
                lo = lo.min(w);
                hi = hi.max(w);
            }
        }

        let (camera, camera_source) = self.choose_camera(options, &camera_nodes, lo, hi)?;
        let background = match scene_index {
            Some(s) => scene_background(s, root)?,
            None => Vec3::ZERO,
        };
        let name = scene_index
            .and_then(|s| root.scenes[s].name.clone())
            .filter(|n| !n.is_empty())
            .unwrap_or_else(|| fallback_name.to_string());
        for note in super::textures::fit_texture_groups(&mut self.textures, &self.materials) {
            self.ignored.note(&note, None);
        }
        let instances = placed.iter().map(|p| Instance { mesh: p.mesh, transform: p.world.as_mat4() }).collect();
        let scene = Scene {
            textures: self.textures,
            name,
            meshes: self.meshes,
            instances,
            materials: self.materials,
            camera,
            background,
            punctual_lights,
            sky: None,
        };
        scene.validate()?;
        let cameras = root.cameras.iter().enumerate().map(|(i, c)| describe_camera(i, c)).collect();
        Ok(Loaded { scene, ignored: self.ignored.into_list(), cameras, camera_source, lighting: Default::default() })
    }

    /// `nodes[n].extensions.EXT_mesh_gpu_instancing`: one local transform per instance
    /// (translation × rotation × scale from its accessors), or None without the extension.
    fn instancing(&mut self, n: usize) -> Result<Option<Vec<DMat4>>> {
        let ext = &self.raw["nodes"][n]["extensions"]["EXT_mesh_gpu_instancing"];
        if !ext.is_object() {
            return Ok(None);
        }
        let here = format!("nodes[{n}].extensions.EXT_mesh_gpu_instancing");
        let attrs = &ext["attributes"];
        let accessor = |key: &str| -> Result<Option<usize>> {
            match &attrs[key] {
                serde_json::Value::Null => Ok(None),
                v => v
                    .as_u64()
                    .map(|a| Some(a as usize))
                    .ok_or_else(|| anyhow!("{here}.attributes.{key} is not an accessor index")),
            }
        };
        let (t, r, s) = (accessor("TRANSLATION")?, accessor("ROTATION")?, accessor("SCALE")?);
        let translation = match t {
            Some(a) => {
                Some(self.buffers.read_floats::<3>(a, &format!("{here}.attributes.TRANSLATION"), &[Type::Vec3])?)
            }
            None => None,
        };
        let rotation = match r {
            Some(a) => Some(self.buffers.read_floats::<4>(a, &format!("{here}.attributes.ROTATION"), &[Type::Vec4])?),
            None => None,
        };
        let scale = match s {
            Some(a) => Some(self.buffers.read_floats::<3>(a, &format!("{here}.attributes.SCALE"), &[Type::Vec3])?),
            None => None,
        };
        let counts: Vec<usize> =
            [translation.as_ref().map(Vec::len), rotation.as_ref().map(Vec::len), scale.as_ref().map(Vec::len)]
                .into_iter()
                .flatten()
                .collect();
        let Some(&count) = counts.first() else {
            bail!("{here}: no TRANSLATION, ROTATION or SCALE attribute");
        };
        if counts.iter().any(|&c| c != count) {
            bail!("{here}: the attributes have different counts {counts:?}");
        }
        let mut out = Vec::with_capacity(count);
        for i in 0..count {
            let t = translation.as_ref().map_or(DVec3::ZERO, |v| DVec3::from_array(v[i].map(f64::from)));
            let q = rotation.as_ref().map_or(DQuat::IDENTITY, |v| DQuat::from_array(v[i].map(f64::from)));
            let s = scale.as_ref().map_or(DVec3::ONE, |v| DVec3::from_array(v[i].map(f64::from)));
            if !(t.is_finite() && s.is_finite() && q.is_finite() && q.length() > 0.0) {
                bail!("{here}: instance {i} has a non-finite translation or scale, or a zero rotation");
            }
            out.push(DMat4::from_scale_rotation_translation(s, q.normalize(), t));
        }
        Ok(Some(out))
    }

    fn choose_camera(
        &mut self,
        options: &LoadOptions,
        camera_nodes: &[(usize, usize, DMat4)],
        lo: DVec3,
        hi: DVec3,
    ) -> Result<(Camera, String)> {
        let root = self.root;
        let is_perspective = |c: usize| root.cameras[c].type_ == Checked::Valid(CameraType::Perspective);
        let chosen = match options.camera {
            Some(c) => {
                if c >= root.cameras.len() {
                    let list: Vec<String> =
                        root.cameras.iter().enumerate().map(|(i, cam)| describe_camera(i, cam)).collect();
                    bail!(
                        "camera {c} out of range: the file has {} cameras{}{}",
                        root.cameras.len(),
                        if list.is_empty() { "" } else { ": " },
                        list.join(", ")
                    );
                }
                let Some(&found) = camera_nodes.iter().find(|(cam, _, _)| *cam == c) else {
                    bail!("cameras[{c}]: no node of the scene uses it, so it has no position");
                };
                Some(found)
            }
            None => {
                for &(c, n, _) in camera_nodes.iter().filter(|(c, _, _)| !is_perspective(*c)) {
                    self.ignored.note("orthographic cameras ignored", Some(format!("cameras[{c}] at nodes[{n}]")));
                }
                camera_nodes.iter().copied().find(|(c, _, _)| is_perspective(*c))
            }
        };
        match chosen {
            Some((c, n, world)) => {
                let cam = camera_from_node(root, c, n, world)?;
                let label = root.cameras[c].name.as_deref().map_or(String::new(), |s| format!(" '{s}'"));
                Ok((cam, format!("cameras[{c}]{label} at nodes[{n}]")))
            }
            None => Ok((framing_camera(lo, hi), "default framing camera".to_string())),
        }
    }

    /// The light `l` placed by node `n` with world transform `world`.
    fn place_light(&self, n: usize, l: usize, world: DMat4) -> Result<PunctualLight> {
        let root = self.root;
        let Some(def) = self.light_defs.get(l) else {
            bail!(
                "nodes[{n}]: light {l} out of range for {} lights (extensions.KHR_lights_punctual.light)",
                self.light_defs.len()
            );
        };
        let kind = if def.point {
            let p = world.transform_point3(DVec3::ZERO);
            if !(p.is_finite() && p.abs().max_element() <= MAX_COORDINATE) {
                bail!(
                    "{}: light {l} lands at {p}: coordinates must be finite and within ±{MAX_COORDINATE:e}",
                    node_name(root, n)
                );
            }
            PunctualKind::Point { position: p.as_vec3() }
        } else {
            let d = world.transform_vector3(DVec3::NEG_Z).normalize_or_zero();
            if !(d.is_finite() && d != DVec3::ZERO) {
                bail!("{}: the world transform gives directional light {l} no direction", node_name(root, n));
            }
            PunctualKind::Directional { direction: d.as_vec3() }
        };
        Ok(PunctualLight { kind, color: def.color, intensity: def.intensity, range: def.range })
    }

    fn default_material(&mut self) -> u32 {
        *self.default_material.get_or_insert_with(|| {
            self.materials.push(Material::diffuse("default", Vec3::splat(0.8)));
            (self.materials.len() - 1) as u32
        })
    }
}

fn node_name(root: &Root, n: usize) -> String {
    match root.nodes.get(n).and_then(|node| node.name.as_deref()) {
        Some(name) => format!("nodes[{n}] ('{name}')"),
        None => format!("nodes[{n}]"),
    }
}

/// Checks that nodes form a forest: child indices in range, one parent each, no cycles.
/// Returns each node's parent.
fn check_hierarchy(root: &Root) -> Result<Vec<Option<usize>>> {
    let count = root.nodes.len();
    let mut parent: Vec<Option<usize>> = vec![None; count];
    for (i, node) in root.nodes.iter().enumerate() {
        for (k, child) in node.children.iter().flatten().enumerate() {
            let c = child.value();
            if c >= count {
                bail!("nodes[{i}].children[{k}]: node {c} out of range for {count} nodes");
            }
            if c == i {
                bail!("nodes[{i}].children[{k}]: the node is its own child");
            }
            if let Some(p) = parent[c] {
                bail!("nodes[{c}] is a child of both nodes[{p}] and nodes[{i}] (glTF nodes must form a tree)");
            }
            parent[c] = Some(i);
        }
    }
    // With one parent each, a cycle shows as a walk up the parents that meets itself.
    let mut state = vec![0u8; count]; // 0 unseen, 1 on the current walk, 2 known to reach a root
    for start in 0..count {
        let mut walk = Vec::new();
        let mut x = start;
        loop {
            match state[x] {
                2 => break,
                1 => bail!("nodes[{x}]: the node hierarchy has a cycle through this node"),
                _ => {}
            }
            state[x] = 1;
            walk.push(x);
            match parent[x] {
                Some(p) => x = p,
                None => break,
            }
        }
        for w in walk {
            state[w] = 2;
        }
    }
    Ok(parent)
}

/// The scene to load and its root nodes: `choice` (`--scene-index`), else `scene`, else
/// `scenes[0]`, else every parentless node.
fn scene_roots(root: &Root, parents: &[Option<usize>], choice: Option<usize>) -> Result<(Option<usize>, Vec<usize>)> {
    let s = match (choice, root.scene) {
        (Some(s), _) if s < root.scenes.len() => Some(s),
        (Some(s), _) => bail!("scene index {s} out of range: the file has {} scenes", root.scenes.len()),
        (None, Some(s)) if s.value() < root.scenes.len() => Some(s.value()),
        (None, Some(s)) => bail!("scene: scenes[{}] out of range for {} scenes", s.value(), root.scenes.len()),
        (None, None) if !root.scenes.is_empty() => Some(0),
        (None, None) => None,
    };
    let Some(s) = s else {
        return Ok((None, (0..root.nodes.len()).filter(|&n| parents[n].is_none()).collect()));
    };
    let mut roots = Vec::new();
    for (k, n) in root.scenes[s].nodes.iter().enumerate() {
        let n = n.value();
        if n >= root.nodes.len() {
            bail!("scenes[{s}].nodes[{k}]: node {n} out of range for {} nodes", root.nodes.len());
        }
        if let Some(p) = parents[n] {
            bail!("scenes[{s}].nodes[{k}]: nodes[{n}] is listed as a root but is a child of nodes[{p}]");
        }
        roots.push(n);
    }
    Ok((Some(s), roots))
}

/// A node's local transform: its matrix, or translation × rotation × scale.
fn local_transform(n: usize, node: &gltf::json::Node) -> Result<DMat4> {
    let f = |v: &[f32]| v.iter().all(|x| x.is_finite());
    if let Some(m) = &node.matrix {
        if !f(m) {
            bail!("nodes[{n}].matrix is not finite");
        }
        return Ok(DMat4::from_cols_array(&m.map(f64::from)));
    }
    let t = node.translation.unwrap_or([0.0; 3]);
    let r = node.rotation.as_ref().map_or([0.0, 0.0, 0.0, 1.0], |q| q.0);
    let s = node.scale.unwrap_or([1.0; 3]);
    if !f(&t) {
        bail!("nodes[{n}].translation is not finite");
    }
    if !f(&s) {
        bail!("nodes[{n}].scale is not finite");
    }
    let q = DQuat::from_array(r.map(f64::from));
    if !f(&r) || q.length() == 0.0 {
        bail!("nodes[{n}].rotation {r:?} is not a rotation quaternion");
    }
    let t = DVec3::from_array(t.map(f64::from));
    let s = DVec3::from_array(s.map(f64::from));
    Ok(DMat4::from_scale_rotation_translation(s, q.normalize(), t))
}

fn camera_from_node(root: &Root, c: usize, n: usize, world: DMat4) -> Result<Camera> {
    let cam = &root.cameras[c];
    match cam.type_ {
        Checked::Valid(CameraType::Perspective) => {}
        Checked::Valid(CameraType::Orthographic) => {
            bail!("cameras[{c}]: orthographic cameras are not supported (only perspective)")
        }
        Checked::Invalid => bail!("cameras[{c}].type is not 'perspective' or 'orthographic'"),
    }
    let Some(p) = &cam.perspective else {
        bail!("cameras[{c}]: type 'perspective' but no perspective object");
    };
    let yfov = p.yfov;
    if !(yfov.is_finite() && yfov > 0.0 && f64::from(yfov) < std::f64::consts::PI) {
        bail!("cameras[{c}].perspective.yfov {yfov} is not in (0, π) radians");
    }
    let eye = world.transform_point3(DVec3::ZERO);
    let forward = world.transform_vector3(DVec3::NEG_Z);
    let up = world.transform_vector3(DVec3::Y);
    if !(eye.is_finite() && forward.cross(up).length() > 0.0) {
        bail!("{} (cameras[{c}]): the node's world transform gives no view direction", node_name(root, n));
    }
    // glTF has no target point: put one along the view direction, far enough from the eye that
    // f32 rounding of eye and target does not bend the direction.
    let reach = eye.abs().max_element().max(1.0);
    Ok(Camera {
        eye: eye.as_vec3(),
        target: (eye + forward.normalize() * reach).as_vec3(),
        up: up.normalize().as_vec3(),
        fov_y_deg: f64::from(yfov).to_degrees() as f32,
    })
}

/// The framing camera's view: from the front-right (azimuth from +Z towards +X) and above.
pub const FRAMING_AZIMUTH_DEG: f64 = 30.0;
pub const FRAMING_ELEVATION_DEG: f64 = 20.0;
pub const FRAMING_FOV_DEG: f64 = 45.0;
/// A scene whose bounding box is at most this high for its width is a ground-plane scene.
pub const FLAT_SCENE: f64 = 0.3;
/// The share of a ground-plane scene's width (about its centre) that the framing fits.
pub const FLAT_FIT: f64 = 0.6;

/// Looks at the box's centre from the elevated front-right diagonal, just far enough that its
/// eight corners fit a square view of [`FRAMING_FOV_DEG`] with a 5 % margin (wider images see
/// more at the sides). For a ground-plane scene (box height at most [`FLAT_SCENE`] of its width)
/// only the central [`FLAT_FIT`] of its width is fitted, and the view is then raised until that
/// part's nearest corner touches the bottom margin, so the floor fills the lower part of the
/// image (running out of it at the bottom and sides) and the sky shows above it.
pub(crate) fn framing_camera(lo: DVec3, hi: DVec3) -> Camera {
    let center = (lo + hi) * 0.5;
    let (az, el) = (FRAMING_AZIMUTH_DEG.to_radians(), FRAMING_ELEVATION_DEG.to_radians());
    let to_eye = DVec3::new(az.sin() * el.cos(), el.sin(), az.cos() * el.cos());
    let forward = -to_eye;
    let right = forward.cross(DVec3::Y).normalize();
    let up = right.cross(forward);
    let tan = (FRAMING_FOV_DEG.to_radians() * 0.5).tan() * 0.95;
    let size = hi - lo;
    let flat = size.y <= FLAT_SCENE * size.x.max(size.z);
    // A ground plane extends past the view: only its central part is fitted.
    let extent = if flat { DVec3::new(FLAT_FIT, 1.0, FLAT_FIT) } else { DVec3::ONE };
    let corners: Vec<DVec3> = (0..8)
        .map(|i| {
            let c = DVec3::new(
                if i & 1 == 0 { lo.x } else { hi.x },
                if i & 2 == 0 { lo.y } else { hi.y },
                if i & 4 == 0 { lo.z } else { hi.z },
            );
            (c - center) * extent
        })
        .collect();
    // A corner r (relative to the centre) at depth D + r·forward from the eye fits when
    // |r·right| and |r·up| are within tan·depth: D >= |r·x| / tan − r·forward.
    let mut distance: f64 = 0.0;
    for r in &corners {
        distance = distance.max(r.dot(right).abs().max(r.dot(up).abs()) / tan - r.dot(forward));
    }
    let radius = (hi - lo).length() * 0.5;
    // A point-sized scene still gets a camera in front of it; never inside the box.
    let distance = if radius > 0.0 { distance.max(radius * 1.05) } else { 1.0 };
    let mut eye = center + to_eye * distance;
    let mut target = center;
    if radius > 0.0 && flat {
        // Raise the camera (along its up) by the most that keeps every corner above the bottom
        // margin: corner i stays when its height r·up − s is at least −tan × its depth.
        let s = corners.iter().map(|r| r.dot(up) + tan * (distance + r.dot(forward))).fold(f64::INFINITY, f64::min);
        if s.is_finite() && s > 0.0 {
            eye += up * s;
            target += up * s;
        }
    }
    Camera { eye: eye.as_vec3(), target: target.as_vec3(), up: Vec3::Y, fov_y_deg: FRAMING_FOV_DEG as f32 }
}

fn describe_camera(i: usize, c: &gltf::json::Camera) -> String {
    let name = c.name.as_deref().map_or(String::new(), |n| format!(" '{n}'"));
    match (&c.type_, &c.perspective) {
        (Checked::Valid(CameraType::Perspective), Some(p)) => {
            format!("cameras[{i}]{name} (perspective, yfov {:.1}°)", f64::from(p.yfov).to_degrees())
        }
        (Checked::Valid(CameraType::Orthographic), _) => format!("cameras[{i}]{name} (orthographic, not supported)"),
        _ => format!("cameras[{i}]{name} (malformed)"),
    }
}

/// `scenes[s].extras.trisample.background`, if present.
fn scene_background(s: usize, root: &Root) -> Result<Vec3> {
    let Some(raw) = &root.scenes[s].extras else {
        return Ok(Vec3::ZERO);
    };
    let value: serde_json::Value = serde_json::from_str(raw.get()).map_err(|e| anyhow!("scenes[{s}].extras: {e}"))?;
    let Some(bg) = value.get("trisample").and_then(|t| t.get("background")) else {
        return Ok(Vec3::ZERO);
    };
    let rgb: Option<Vec<f32>> = bg.as_array().map(|a| a.iter().filter_map(|v| v.as_f64()).map(|v| v as f32).collect());
    match rgb {
        Some(v) if v.len() == 3 && v.iter().all(|c| c.is_finite() && *c >= 0.0) => Ok(Vec3::new(v[0], v[1], v[2])),
        _ => bail!(
            "scenes[{s}].extras.trisample.background: expected [r, g, b] of finite non-negative numbers, got {bg}"
        ),
    }
}

/// `extensions.KHR_lights_punctual.lights`, each checked; spot cones are noted as ignored.
fn convert_light_defs(root: &Root, ignored: &mut Ignored) -> Result<Vec<LightDef>> {
    use gltf::json::extensions::scene::khr_lights_punctual::Type;
    let lights = root.extensions.as_ref().and_then(|e| e.khr_lights_punctual.as_ref());
    let mut defs = Vec::new();
    for (i, light) in lights.map_or(&[][..], |l| &l.lights[..]).iter().enumerate() {
        let label = match &light.name {
            Some(name) => format!("extensions.KHR_lights_punctual.lights[{i}] ('{name}')"),
            None => format!("extensions.KHR_lights_punctual.lights[{i}]"),
        };
        let point = match light.type_ {
            Checked::Valid(Type::Point) => true,
            Checked::Valid(Type::Directional) => false,
            Checked::Valid(Type::Spot) => {
                ignored.note(
                    "spot cone ignored (spot lights drawn as point lights)",
                    Some(format!("KHR_lights_punctual.lights[{i}]")),
                );
                true
            }
            Checked::Invalid => bail!("{label}.type is not 'point', 'directional' or 'spot'"),
        };
        let color = Vec3::from_array(light.color);
        if !(color.is_finite() && color.min_element() >= 0.0) {
            bail!("{label}.color {:?} must be finite and non-negative", light.color);
        }
        let intensity = light.intensity;
        if !(intensity.is_finite() && intensity >= 0.0) {
            bail!("{label}.intensity {intensity} must be finite and non-negative");
        }
        if !(color * intensity).is_finite() {
            bail!("{label}: color × intensity overflows");
        }
        let range = match light.range {
            Some(r) if !(r.is_finite() && r > 0.0) => bail!("{label}.range {r} must be positive"),
            Some(r) if point => Some(r),
            _ => None, // directional lights have no range (the extension ignores it)
        };
        defs.push(LightDef { point, color, intensity, range });
    }
    Ok(defs)
}

fn mode_name(m: gltf::json::mesh::Mode) -> &'static str {
    use gltf::json::mesh::Mode;
    match m {
        Mode::Points => "POINTS",
        Mode::Lines => "LINES",
        Mode::LineLoop => "LINE_LOOP",
        Mode::LineStrip => "LINE_STRIP",
        Mode::Triangles => "TRIANGLES",
        Mode::TriangleStrip => "TRIANGLE_STRIP",
        Mode::TriangleFan => "TRIANGLE_FAN",
    }
}

/// What the file uses that is ignored, grouped by kind, in the order first met.
#[derive(Default)]
struct Ignored {
    entries: Vec<(String, Vec<String>)>,
}

impl Ignored {
    fn note(&mut self, what: &str, element: Option<String>) {
        let at = match self.entries.iter().position(|(w, _)| w == what) {
            Some(at) => at,
            None => {
                self.entries.push((what.to_string(), Vec::new()));
                self.entries.len() - 1
            }
        };
        let elements = &mut self.entries[at].1;
        if let Some(e) = element {
            if !elements.contains(&e) {
                elements.push(e);
            }
        }
    }

    fn into_list(self) -> Vec<String> {
        const SHOWN: usize = 4;
        self.entries
            .into_iter()
            .map(|(what, elements)| {
                if elements.is_empty() {
                    return what;
                }
                let mut list = elements[..elements.len().min(SHOWN)].join(", ");
                if elements.len() > SHOWN {
                    list += &format!(" and {} more", elements.len() - SHOWN);
                }
                format!("{what}: {list}")
            })
            .collect()
    }
}
