//! glTF materials → trisample materials (the mapping table is in the module docs of `gltf`), and
//! the textures they use: images decoded once each, samplers, `KHR_texture_transform`.

use super::Loader;
use crate::scene::{AlphaMode, Filter, Material, SamplerDesc, Texture, TextureRef, Wrap};
use anyhow::{bail, Result};
use glam::Vec3;
use serde_json::Value;

/// A number field of a JSON object, or `default` when absent; an error when present but not a
/// number.
fn number(v: &Value, key: &str, default: f64, what: &str) -> Result<f64> {
    match &v[key] {
        Value::Null => Ok(default),
        Value::Number(n) => n.as_f64().ok_or_else(|| anyhow::anyhow!("{what}.{key} is not a number")),
        other => bail!("{what}.{key} is {other}, not a number"),
    }
}

fn numbers<const N: usize>(v: &Value, key: &str, default: [f64; N], what: &str) -> Result<[f64; N]> {
    match &v[key] {
        Value::Null => Ok(default),
        Value::Array(a) if a.len() == N => {
            let mut out = [0.0; N];
            for (k, x) in a.iter().enumerate() {
                out[k] = x.as_f64().ok_or_else(|| anyhow::anyhow!("{what}.{key}[{k}] is not a number"))?;
            }
            Ok(out)
        }
        other => bail!("{what}.{key} is {other}, not an array of {N} numbers"),
    }
}

/// glTF sampler enums.
fn wrap(code: &Value, what: &str) -> Result<Wrap> {
    match code.as_u64() {
        None if code.is_null() => Ok(Wrap::Repeat),
        Some(10497) => Ok(Wrap::Repeat),
        Some(33648) => Ok(Wrap::MirroredRepeat),
        Some(33071) => Ok(Wrap::ClampToEdge),
        _ => bail!("{what} {code} is not REPEAT (10497), MIRRORED_REPEAT (33648) or CLAMP_TO_EDGE (33071)"),
    }
}

fn sampler_desc(s: &Value, what: &str) -> Result<SamplerDesc> {
    let mag = match s["magFilter"].as_u64() {
        None if s["magFilter"].is_null() => Filter::Linear,
        Some(9728) => Filter::Nearest,
        Some(9729) => Filter::Linear,
        _ => bail!("{what}.magFilter {} is not NEAREST (9728) or LINEAR (9729)", s["magFilter"]),
    };
    let (min, mipmap) = match s["minFilter"].as_u64() {
        None if s["minFilter"].is_null() => (Filter::Linear, Some(Filter::Linear)),
        Some(9728) => (Filter::Nearest, None),
        Some(9729) => (Filter::Linear, None),
        Some(9984) => (Filter::Nearest, Some(Filter::Nearest)),
        Some(9985) => (Filter::Linear, Some(Filter::Nearest)),
        Some(9986) => (Filter::Nearest, Some(Filter::Linear)),
        Some(9987) => (Filter::Linear, Some(Filter::Linear)),
        _ => bail!("{what}.minFilter {} is not a glTF minification filter", s["minFilter"]),
    };
    Ok(SamplerDesc {
        wrap_s: wrap(&s["wrapS"], &format!("{what}.wrapS"))?,
        wrap_t: wrap(&s["wrapT"], &format!("{what}.wrapT"))?,
        mag,
        min,
        mipmap,
    })
}

/// `KHR_texture_transform` as the rows of uv' = T·R·S·uv: offset, rotation (counter-clockwise
/// in uv space, as the extension defines it), scale.
fn uv_transform(t: &Value, what: &str) -> Result<[[f32; 3]; 2]> {
    let [ox, oy] = numbers(t, "offset", [0.0, 0.0], what)?;
    let r = number(t, "rotation", 0.0, what)?;
    let [sx, sy] = numbers(t, "scale", [1.0, 1.0], what)?;
    let (s, c) = r.sin_cos();
    let m = [[c * sx, s * sy, ox], [-s * sx, c * sy, oy]].map(|row| row.map(|v| v as f32));
    if !m.iter().flatten().all(|v| v.is_finite()) {
        bail!("{what}: the texture transform is not finite");
    }
    Ok(m)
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
        let pbr = &m.pbr_metallic_roughness;
        let ext = m.extensions.as_ref();
        let [r, g, b, alpha] = pbr.base_color_factor.0;
        let emissive = m.emissive_factor.0;
        let strength = ext.and_then(|e| e.emissive_strength.as_ref()).map_or(1.0, |s| s.emissive_strength.0);
        let transmission = ext.and_then(|e| e.transmission.as_ref());
        let transparency = transmission.map_or(0.0, |t| t.transmission_factor.0);
        let ior = ext.and_then(|e| e.ior.as_ref()).map_or(1.5, |x| x.ior.0);

        let unit = |v: f32| (0.0..=1.0).contains(&v);
        let non_negative = |v: &[f32]| v.iter().all(|c| c.is_finite() && *c >= 0.0);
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
        let cutoff = m.alpha_cutoff.map_or(0.5, |c| c.0);
        let alpha_mode = match raw["alphaMode"].as_str() {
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
                    Some(element.clone()),
                );
                AlphaMode::Mask { cutoff: 0.5 }
            }
            Some(other) => bail!("{label}.alphaMode '{other}' is not OPAQUE, MASK or BLEND"),
        };
        let normal_scale = number(&raw["normalTexture"], "scale", 1.0, &format!("{label}.normalTexture"))? as f32;
        let occlusion_strength =
            number(&raw["occlusionTexture"], "strength", 1.0, &format!("{label}.occlusionTexture"))? as f32;
        if !normal_scale.is_finite() {
            bail!("{label}.normalTexture.scale {normal_scale} is not finite");
        }
        if !unit(occlusion_strength) {
            bail!("{label}.occlusionTexture.strength {occlusion_strength} is not in [0, 1]");
        }
        let mut mat = Material {
            name: m.name.clone().unwrap_or_else(|| format!("material{i}")),
            base_color: Vec3::new(r, g, b),
            emittance,
            roughness: pbr.roughness_factor.0,
            reflectance: pbr.metallic_factor.0,
            transparency,
            ior,
            alpha,
            alpha_mode,
            normal_scale,
            occlusion_strength,
            ..Material::diffuse("", Vec3::ONE)
        };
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
        }
        mat.normal_texture = self.texture_ref(&raw["normalTexture"], &format!("materials[{i}].normalTexture"))?;
        mat.occlusion_texture =
            self.texture_ref(&raw["occlusionTexture"], &format!("materials[{i}].occlusionTexture"))?;
        // An emissive texture without emission (factor 0) changes nothing.
        if mat.is_emissive() {
            mat.emissive_texture =
                self.texture_ref(&raw["emissiveTexture"], &format!("materials[{i}].emissiveTexture"))?;
        }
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

    /// The [`TextureRef`] of a textureInfo object (`info` is JSON null when the material has none),
    /// or None when its image cannot be used (noted).
    fn texture_ref(&mut self, info: &Value, here: &str) -> Result<Option<TextureRef>> {
        if info.is_null() {
            return Ok(None);
        }
        let root = self.root;
        let Some(t) = info["index"].as_u64().map(|t| t as usize) else {
            bail!("{here}.index is missing or not a texture index");
        };
        if t >= root.textures.len() {
            bail!("{here}: texture {t} out of range for {} textures", root.textures.len());
        }
        let mut tex_coord = info["texCoord"].as_u64().unwrap_or(0);
        let mut transform = crate::scene::UV_IDENTITY;
        let tt = &info["extensions"]["KHR_texture_transform"];
        if tt.is_object() {
            transform = uv_transform(tt, &format!("{here}.extensions.KHR_texture_transform"))?;
            if let Some(c) = tt["texCoord"].as_u64() {
                tex_coord = c;
            }
        }
        if tex_coord > 1 {
            self.ignored.note(
                &format!("textures on TEXCOORD_{tex_coord} ignored (only TEXCOORD_0 and TEXCOORD_1)"),
                Some(here.to_string()),
            );
            return Ok(None);
        }
        let raw_texture = &self.raw["textures"][t];
        let sampler = match raw_texture["sampler"].as_u64() {
            None => SamplerDesc::default(),
            Some(s) if (s as usize) < root.samplers.len() => {
                sampler_desc(&self.raw["samplers"][s as usize], &format!("samplers[{s}]"))?
            }
            Some(s) => bail!("textures[{t}].sampler: sampler {s} out of range for {} samplers", root.samplers.len()),
        };
        let webp = &raw_texture["extensions"]["EXT_texture_webp"]["source"];
        let source = match (webp.as_u64(), raw_texture["source"].as_u64()) {
            (Some(s), _) => s as usize,
            (None, Some(s)) => s as usize,
            (None, None) => {
                let why = if raw_texture["extensions"]["KHR_texture_basisu"].is_object() {
                    "a KTX2 (KHR_texture_basisu) image without a PNG/JPEG fallback"
                } else {
                    "no source image"
                };
                self.ignored.note(&format!("textures with {why} dropped"), Some(format!("textures[{t}]")));
                return Ok(None);
            }
        };
        if source >= root.images.len() {
            bail!("textures[{t}].source: image {source} out of range for {} images", root.images.len());
        }
        let Some(texture) = self.image(source, t)? else { return Ok(None) };
        Ok(Some(TextureRef { texture, tex_coord: tex_coord as u32, transform, sampler }))
    }

    /// The scene texture of glTF image `i` (decoded on first use); None when it cannot be read or
    /// decoded (noted once: the material is drawn without it).
    fn image(&mut self, i: usize, t: usize) -> Result<Option<u32>> {
        if let Some(&known) = self.image_textures.get(&i) {
            return Ok(known);
        }
        let root = self.root;
        let name = root.images[i].name.clone().unwrap_or_else(|| format!("image{i}"));
        let decoded = self.buffers.image_bytes(i).and_then(|bytes| {
            image::load_from_memory(&bytes).map_err(|e| anyhow::anyhow!("cannot decode the image: {e}"))
        });
        let result = match decoded {
            Ok(img) => {
                let rgba = img.to_rgba8();
                self.textures.push(Texture {
                    name,
                    width: rgba.width(),
                    height: rgba.height(),
                    rgba8: rgba.into_raw(),
                });
                Some(self.textures.len() as u32 - 1)
            }
            Err(e) => {
                self.ignored
                    .note(&format!("images[{i}] (textures[{t}].source) unusable, drawn without it: {e:#}"), None);
                None
            }
        };
        self.image_textures.insert(i, result);
        Ok(result)
    }
}
