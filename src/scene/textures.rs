//! How a scene's textures reach the shader: every (image, colour space, sampler) that a material
//! uses is one layer of a 2D array image, and the images of one size, colour space and sampler
//! share an array. The trace pass binds at most [`MAX_TEXTURE_GROUPS`] arrays (one combined image
//! sampler each, so every glTF sampler's wrap modes and filters are the hardware's own), of at
//! most [`MAX_GROUP_LAYERS`] layers each (Vulkan's guaranteed minimum of `maxImageArrayLayers`).
//!
//! A file whose textures need more arrays than that is fitted by [`fit_texture_groups`] (the glTF
//! loader calls it and lists what it did): first every image is resampled to a power-of-two size,
//! then, if that is not enough, to one square size. Images larger than [`MAX_TEXTURE_SIDE`] are
//! always scaled down.

use super::{Material, SamplerDesc, Scene, Texture};
use anyhow::{bail, Result};
use std::collections::BTreeMap;

/// Array images a scene may bind (shade.glsl's MAX_TEXTURES, gpu::SAMPLED_ARRAY_LEN).
pub const MAX_TEXTURE_GROUPS: usize = 16;
/// Layers of one array image.
pub const MAX_GROUP_LAYERS: usize = 256;
/// Largest texture side kept as is; larger images are scaled down when loaded.
pub const MAX_TEXTURE_SIDE: u32 = 4096;

/// One use of an image: which image, decoded as sRGB or linear, through which sampler.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct TextureUse {
    pub texture: u32,
    pub srgb: bool,
    pub sampler: SamplerDesc,
}

/// One array image: its layers are `layers` (indices into `Scene::textures`), all of one size.
#[derive(Clone, Debug, PartialEq)]
pub struct TextureGroup {
    pub width: u32,
    pub height: u32,
    pub srgb: bool,
    pub sampler: SamplerDesc,
    pub layers: Vec<u32>,
}

/// Where every texture use lives: (group, layer).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct TexturePlan {
    pub groups: Vec<TextureGroup>,
    pub place: BTreeMap<TextureUse, (u32, u32)>,
}

impl TexturePlan {
    pub fn slot(&self, u: &TextureUse) -> Option<(u32, u32)> {
        self.place.get(u).copied()
    }
}

/// The uses of one material's textures.
pub fn material_uses(m: &Material) -> impl Iterator<Item = TextureUse> + '_ {
    m.texture_refs().map(|(_, t, srgb)| TextureUse { texture: t.texture, srgb, sampler: t.sampler })
}

fn uses_of(materials: &[Material]) -> Vec<TextureUse> {
    let mut uses: Vec<TextureUse> = materials.iter().flat_map(material_uses).collect();
    uses.sort();
    uses.dedup();
    uses
}

fn group(textures: &[Texture], uses: &[TextureUse]) -> TexturePlan {
    type Key = (u32, u32, bool, SamplerDesc);
    let mut by_key: BTreeMap<Key, Vec<TextureUse>> = BTreeMap::new();
    for u in uses {
        let Some(t) = textures.get(u.texture as usize) else { continue };
        by_key.entry((t.width, t.height, u.srgb, u.sampler)).or_default().push(*u);
    }
    let mut plan = TexturePlan::default();
    for ((width, height, srgb, sampler), members) in by_key {
        for chunk in members.chunks(MAX_GROUP_LAYERS) {
            let g = plan.groups.len() as u32;
            for (layer, u) in chunk.iter().enumerate() {
                plan.place.insert(*u, (g, layer as u32));
            }
            plan.groups.push(TextureGroup {
                width,
                height,
                srgb,
                sampler,
                layers: chunk.iter().map(|u| u.texture).collect(),
            });
        }
    }
    plan
}

/// The array images of `scene`'s textures; an error when they need more than
/// [`MAX_TEXTURE_GROUPS`] (a loaded file is fitted first, see [`fit_texture_groups`]).
pub fn plan_textures(scene: &Scene) -> Result<TexturePlan> {
    let plan = group(&scene.textures, &uses_of(&scene.materials));
    if plan.groups.len() > MAX_TEXTURE_GROUPS {
        bail!(
            "scene '{}': its textures need {} array images (one per size × colour space × sampler), at most {MAX_TEXTURE_GROUPS}",
            scene.name,
            plan.groups.len()
        );
    }
    Ok(plan)
}

fn resize(t: &mut Texture, width: u32, height: u32) {
    if (t.width, t.height) == (width, height) {
        return;
    }
    let Some(img) = image::RgbaImage::from_raw(t.width, t.height, std::mem::take(&mut t.rgba8)) else { return };
    let out = image::imageops::resize(&img, width, height, image::imageops::FilterType::Triangle);
    (t.width, t.height) = (width, height);
    t.rgba8 = out.into_raw();
}

/// The power of two nearest `n` (rounding up from 1.5 times the one below), at most `cap`.
fn nearest_pow2(n: u32, cap: u32) -> u32 {
    let lo = 1u32 << (31 - n.max(1).leading_zeros());
    let p = if f64::from(n) >= 1.5 * f64::from(lo) && lo < (1 << 30) { lo * 2 } else { lo };
    p.min(cap)
}

/// Scales images beyond [`MAX_TEXTURE_SIDE`] down and, when the materials' texture uses need more
/// than [`MAX_TEXTURE_GROUPS`] arrays, resamples images so that they share arrays. Returns what it
/// did, one line each (for the loader's list of approximations).
pub fn fit_texture_groups(textures: &mut [Texture], materials: &[Material]) -> Vec<String> {
    let mut notes = Vec::new();
    let mut big = Vec::new();
    for t in textures.iter_mut() {
        let side = t.width.max(t.height);
        if side > MAX_TEXTURE_SIDE {
            let s = f64::from(MAX_TEXTURE_SIDE) / f64::from(side);
            let (w, h) =
                (((f64::from(t.width) * s).round() as u32).max(1), ((f64::from(t.height) * s).round() as u32).max(1));
            big.push(format!("'{}' {}x{} → {w}x{h}", t.name, t.width, t.height));
            resize(t, w, h);
        }
    }
    if !big.is_empty() {
        notes.push(format!("textures larger than {MAX_TEXTURE_SIDE} texels scaled down: {}", big.join(", ")));
    }
    let uses = uses_of(materials);
    let before = group(textures, &uses).groups.len();
    if before <= MAX_TEXTURE_GROUPS {
        return notes;
    }
    for t in textures.iter_mut() {
        let (w, h) = (nearest_pow2(t.width, 2048), nearest_pow2(t.height, 2048));
        resize(t, w, h);
    }
    let mut what = "power-of-two sizes".to_string();
    if group(textures, &uses).groups.len() > MAX_TEXTURE_GROUPS {
        let side = textures.iter().map(|t| t.width.max(t.height)).max().unwrap_or(1).min(1024);
        for t in textures.iter_mut() {
            resize(t, side, side);
        }
        what = format!("{side}x{side}");
    }
    let after = group(textures, &uses).groups.len();
    notes.push(format!(
        "textures resampled to {what} so that they share array images ({before} size × colour space × sampler groups, at most {MAX_TEXTURE_GROUPS}; now {after})"
    ));
    notes
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn nearest_powers_of_two() {
        assert_eq!(nearest_pow2(1, 2048), 1);
        assert_eq!(nearest_pow2(5, 2048), 4);
        assert_eq!(nearest_pow2(6, 2048), 8);
        assert_eq!(nearest_pow2(1000, 2048), 1024);
        assert_eq!(nearest_pow2(4000, 2048), 2048);
    }
}
