//! glTF extensions: which ones the loader maps ([`SUPPORTED_EXTENSIONS`]) or approximates
//! ([`APPROXIMATED_EXTENSIONS`]), the error for a required one it cannot honour (saying how to
//! convert the file), and the notes for the ones a file merely uses.

use super::Loader;
use anyhow::{bail, Result};
use gltf::json::Root;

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
/// [`super::Loaded::ignored`] with what was done).
pub const APPROXIMATED_EXTENSIONS: &[(&str, &str)] = &[
    ("KHR_materials_unlit", "approximated: unlit materials are lit like the others"),
    ("KHR_materials_variants", "approximated: each primitive's default material is used"),
    (
        "KHR_materials_pbrSpecularGlossiness",
        "approximated: diffuse → base colour, 1 − glossiness → roughness, no metal; specular ignored",
    ),
];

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

/// Fails when the file requires an extension that is neither supported nor approximated, naming
/// each one (with what to do about it, where something can be done).
pub(super) fn check_required(root: &Root) -> Result<()> {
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
    Ok(())
}

impl Loader<'_> {
    /// Notes what the whole file uses that is not drawn as it asks: the extensions it uses
    /// (approximated or ignored, with why) and its animations.
    pub(super) fn note_file_level(&mut self) {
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
}
