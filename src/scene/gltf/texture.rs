//! Textures as materials use them: a textureInfo (index, uv set, `KHR_texture_transform`), the
//! texture's sampler (wrap modes and filters) and its image, decoded once (PNG, JPEG or WebP;
//! an image that cannot be used is dropped with a note).

use super::fields::{number, numbers};
use super::Loader;
use crate::scene::{Filter, SamplerDesc, Texture, TextureRef, Wrap};
use anyhow::{bail, Result};
use serde_json::Value;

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
    /// The [`TextureRef`] of a textureInfo object (`info` is JSON null when the material has none),
    /// or None when its image cannot be used (noted).
    pub(super) fn texture_ref(&mut self, info: &Value, here: &str) -> Result<Option<TextureRef>> {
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
