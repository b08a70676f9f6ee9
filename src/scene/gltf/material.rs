//! glTF materials → trisample materials (the mapping table is in the module docs of `gltf`):
//! factors checked against their glTF ranges, the alpha mode, the specular-glossiness
//! approximation, and which textures each uses (read in `texture.rs`).

use super::fields::{number, numbers};
use super::Loader;
use crate::scene::{AlphaMode, Material};
use anyhow::{bail, Result};
use glam::Vec3;
use serde_json::Value;

fn unit(v: f32) -> bool {
    (0.0..=1.0).contains(&v)
}

fn non_negative(v: &[f32]) -> bool {
    v.iter().all(|c| c.is_finite() && *c >= 0.0)
}

/// materials[`i`]'s factors as a material without textures, each checked against its glTF range
/// (`label` names the material in errors).
fn factors(i: usize, m: &gltf::json::Material, label: &str) -> Result<Material> {
    let pbr = &m.pbr_metallic_roughness;
    let ext = m.extensions.as_ref();
    let [r, g, b, alpha] = pbr.base_color_factor.0;
    let emissive = m.emissive_factor.0;
    let strength = ext.and_then(|e| e.emissive_strength.as_ref()).map_or(1.0, |s| s.emissive_strength.0);
    let transmission = ext.and_then(|e| e.transmission.as_ref());
    let transparency = transmission.map_or(0.0, |t| t.transmission_factor.0);
    let ior = ext.and_then(|e| e.ior.as_ref()).map_or(1.5, |x| x.ior.0);

    if !non_negative(&[r, g, b]) {
        bail!("{label}: pbrMetallicRoughness.baseColorFactor {:?} must be finite and non-negative", [r, g, b]);
    }
    for (field, v) in [
        ("pbrMetallicRoughness.baseColorFactor alpha", alpha),
        ("pbrMetallicRoughness.metallicFactor", pbr.metallic_factor.0),
        ("pbrMetallicRoughness.roughnessFactor", pbr.roughness_factor.0),
        ("extensions.KHR_materials_transmission.transmissionFactor", transparency),
    ] {
        if !unit(v) {
            bail!("{label}: {field} {v} is not in [0, 1]");
        }
    }
    if !non_negative(&emissive) {
        bail!("{label}: emissiveFactor {emissive:?} must be finite and non-negative");
    }
    if !non_negative(&[strength]) {
        bail!("{label}: extensions.KHR_materials_emissive_strength.emissiveStrength {strength} must be finite and non-negative");
    }
    if !(ior.is_finite() && ior >= 1.0) {
        bail!("{label}: extensions.KHR_materials_ior.ior {ior} must be at least 1");
    }
    let emittance = Vec3::from_array(emissive) * strength;
    if !emittance.is_finite() {
        bail!("{label}: emissiveFactor × emissiveStrength overflows");
    }
    Ok(Material {
        name: m.name.clone().unwrap_or_else(|| format!("material{i}")),
        base_color: Vec3::new(r, g, b),
        emittance,
        roughness: pbr.roughness_factor.0,
        reflectance: pbr.metallic_factor.0,
        transparency,
        ior,
        alpha,
        double_sided: m.double_sided,
        ..Material::diffuse("", Vec3::ONE)
    })
}

/// `normalTexture.scale` and `occlusionTexture.strength` (read as JSON: they are kept even when
/// the texture itself is dropped), checked.
fn map_strengths(raw: &Value, label: &str) -> Result<(f32, f32)> {
    let normal_scale = number(&raw["normalTexture"], "scale", 1.0, &format!("{label}.normalTexture"))? as f32;
    let occlusion_strength =
        number(&raw["occlusionTexture"], "strength", 1.0, &format!("{label}.occlusionTexture"))? as f32;
    if !normal_scale.is_finite() {
        bail!("{label}.normalTexture.scale {normal_scale} is not finite");
    }
    if !unit(occlusion_strength) {
        bail!("{label}.occlusionTexture.strength {occlusion_strength} is not in [0, 1]");
    }
    Ok((normal_scale, occlusion_strength))
}

impl Loader<'_> {
    /// materials[`i`] (each texture decoded on first use).
    pub(super) fn convert_material(&mut self, i: usize) -> Result<Material> {
        let root = self.root;
        let m = &root.materials[i];
        let raw = &self.raw["materials"][i];
        let label = match &m.name {
            Some(name) => format!("materials[{i}] ('{name}')"),
            None => format!("materials[{i}]"),
        };
        let element = match &m.name {
            Some(name) => format!("materials[{i}] '{name}'"),
            None => format!("materials[{i}]"),
        };
        let mut mat = factors(i, m, &label)?;
        mat.alpha_mode = self.alpha_mode(m, raw, &label, &element)?;
        (mat.normal_scale, mat.occlusion_strength) = map_strengths(raw, &label)?;
        self.material_textures(i, raw, &label, &mut mat)?;
        let transmission = m.extensions.as_ref().and_then(|e| e.transmission.as_ref());
        if transmission.is_some_and(|t| t.transmission_texture.is_some()) {
            self.ignored.note("transmission texture ignored (the factor is used)", Some(element.clone()));
        }
        if mat.occlusion_texture.is_some() && mat.occlusion_strength > 0.0 {
            // Occlusion only darkens ambient light: recorded so a user knows where it applies.
            self.ignored.note(
                "occlusion textures applied to the sky and ground light only (not to direct light)",
                Some(element),
            );
        }
        Ok(mat)
    }

    /// `alphaMode` and `alphaCutoff`; BLEND is approximated by a cut-out at alpha 0.5 (noted on
    /// `element`).
    fn alpha_mode(&mut self, m: &gltf::json::Material, raw: &Value, label: &str, element: &str) -> Result<AlphaMode> {
        let cutoff = m.alpha_cutoff.map_or(0.5, |c| c.0);
        Ok(match raw["alphaMode"].as_str() {
            None | Some("OPAQUE") => AlphaMode::Opaque,
            Some("MASK") => {
                if !(cutoff.is_finite() && cutoff >= 0.0) {
                    bail!("{label}: alphaCutoff {cutoff} must be finite and non-negative");
                }
                AlphaMode::Mask { cutoff }
            }
            Some("BLEND") => {
                self.ignored.note(
                    "alphaMode BLEND approximated: drawn as a cut-out at alpha 0.5 (no partial coverage)",
                    Some(element.to_string()),
                );
                AlphaMode::Mask { cutoff: 0.5 }
            }
            Some(other) => bail!("{label}.alphaMode '{other}' is not OPAQUE, MASK or BLEND"),
        })
    }

    /// The textures of materials[`i`] (`raw`, as JSON), onto `mat`.
    fn material_textures(&mut self, i: usize, raw: &Value, label: &str, mat: &mut Material) -> Result<()> {
        let pbr_raw = &raw["pbrMetallicRoughness"];
        mat.base_color_texture = self.texture_ref(
            &pbr_raw["baseColorTexture"],
            &format!("materials[{i}].pbrMetallicRoughness.baseColorTexture"),
        )?;
        mat.metallic_roughness_texture = self.texture_ref(
            &pbr_raw["metallicRoughnessTexture"],
            &format!("materials[{i}].pbrMetallicRoughness.metallicRoughnessTexture"),
        )?;
        let sg = &raw["extensions"]["KHR_materials_pbrSpecularGlossiness"];
        if sg.is_object() {
            self.specular_glossiness(i, sg, label, mat)?;
        }
        mat.normal_texture = self.texture_ref(&raw["normalTexture"], &format!("materials[{i}].normalTexture"))?;
        mat.occlusion_texture =
            self.texture_ref(&raw["occlusionTexture"], &format!("materials[{i}].occlusionTexture"))?;
        // An emissive texture without emission (factor 0) changes nothing.
        if mat.is_emissive() {
            mat.emissive_texture =
                self.texture_ref(&raw["emissiveTexture"], &format!("materials[{i}].emissiveTexture"))?;
        }
        Ok(())
    }

    /// `KHR_materials_pbrSpecularGlossiness` (`sg`) in place of the metallic-roughness factors
    /// and textures.
    fn specular_glossiness(&mut self, i: usize, sg: &Value, label: &str, mat: &mut Material) -> Result<()> {
        // The deprecated specular-glossiness model, approximated (noted at file level).
        let here = format!("{label}.extensions.KHR_materials_pbrSpecularGlossiness");
        let [dr, dg, db, da] = numbers(sg, "diffuseFactor", [1.0; 4], &here)?.map(|v| v as f32);
        let gloss = number(sg, "glossinessFactor", 1.0, &here)? as f32;
        if ![dr, dg, db].iter().all(|c| c.is_finite() && *c >= 0.0) || !unit(da) || !unit(gloss) {
            bail!("{here}: diffuseFactor must be finite and non-negative (alpha and glossinessFactor in [0, 1])");
        }
        mat.base_color = Vec3::new(dr, dg, db);
        mat.alpha = da;
        mat.reflectance = 0.0;
        mat.roughness = 1.0 - gloss;
        mat.metallic_roughness_texture = None;
        let at = format!("materials[{i}].extensions.KHR_materials_pbrSpecularGlossiness.diffuseTexture");
        mat.base_color_texture = self.texture_ref(&sg["diffuseTexture"], &at)?;
        Ok(())
    }
}
