//! The reference image of a frame: F×F samples a pixel on a pattern no method shares
//! (`pattern.rs`), rendered as F² classic sub-frames, each with its one sample a pixel moved to
//! one of the pattern's positions, averaged in linear radiance and then tone mapped. The average
//! of each quarter of the pattern gives the reference's floor, its own error (`floor.rs`).
//! Cached on disk under a key of everything that decides the image (`key.rs`).

mod floor;
mod key;
pub mod pattern;

pub use floor::{ReferenceFloor, UNCONVERGED_STEPS};
pub use pattern::{Exact, ReferencePattern};

use crate::image_io::Rgba8Image;
use crate::render::{RenderSettings, Renderer};
use crate::sampling::{SamplingSettings, Scheme};
use crate::tonemap::display;
use anyhow::{bail, Context, Result};
use std::path::{Path, PathBuf};

/// `reference.method` in the bench's outputs.
pub const PATTERN_NAME: &str = "sheared";

/// A frame's reference and what is known of its own error.
#[derive(Clone, Debug)]
pub struct Reference {
    pub image: Rgba8Image,
    pub floor: ReferenceFloor,
    /// Loaded from the cache rather than rendered now.
    pub cached: bool,
}

/// The settings every sub-frame of the reference of `s` renders with (before its offset):
/// classic, one sample a pixel, no reuse; the method's own sampling settings play no part.
pub fn frame_settings(s: &RenderSettings) -> RenderSettings {
    RenderSettings { sampling: SamplingSettings::new(Scheme::Classic), ..s.clone() }
}

/// The texture footprint of a reference sample, one of F×F a pixel: 1/F pixel, as every method's
/// samples take their own spacing. A classic sub-frame would take a whole pixel, and the reference
/// would then hold every texture blurred by a pixel before its box: a ruler that favours the
/// methods whose samples take a pixel's footprint (classic, the old selective supersamples) and
/// counts detail the finer methods resolve as error.
pub fn footprint(factor: u32) -> f32 {
    1.0 / factor as f32
}

/// The cache key of a reference image.
pub fn reference_key(r: &Renderer, s: &RenderSettings, factor: u32) -> String {
    key::key(r.scene(), r.backend, &frame_settings(s), factor)
}

/// [`key::key`] without a renderer (tests of the key).
pub fn scene_key(
    scene: &crate::scene::Scene,
    backend: crate::shaders::Backend,
    s: &RenderSettings,
    factor: u32,
) -> String {
    key::key(scene, backend, &frame_settings(s), factor)
}

/// The cache folder: $TRISAMPLE_CACHE, else $XDG_CACHE_HOME/trisample, else ~/.cache/trisample.
pub fn default_cache_dir() -> PathBuf {
    if let Some(d) = std::env::var_os("TRISAMPLE_CACHE") {
        return PathBuf::from(d);
    }
    let base = std::env::var_os("XDG_CACHE_HOME")
        .map(PathBuf::from)
        .or_else(|| std::env::var_os("HOME").map(|h| PathBuf::from(h).join(".cache")))
        .unwrap_or_else(|| PathBuf::from(".cache"));
    base.join("trisample")
}

/// Checks a reference factor: F×F samples a pixel in four quarters, F a power of two from 2 to
/// 64, on a frame narrow enough that f32 keeps its positions off every method's.
pub fn check_factor(factor: u32, width: u32, height: u32) -> Result<()> {
    if factor < 2 || !factor.is_power_of_two() || factor > 64 {
        bail!("reference factor {factor} (--reference-ss): a power of two from 2 to 64");
    }
    let max = ReferencePattern::new(factor).max_side();
    if width.max(height) > max {
        bail!(
            "reference factor {factor} (--reference-ss) on a {width}x{height} frame: at most {max} pixels a side (f32 \
             rounds sample positions this far from the origin onto other methods' positions); use a smaller factor"
        );
    }
    Ok(())
}

/// Renders the reference, or loads it from `cache_dir` when it was rendered before.
/// Returns the image and whether it came from the cache.
pub fn reference_image(
    r: &mut Renderer,
    s: &RenderSettings,
    factor: u32,
    cache_dir: &Path,
) -> Result<(Rgba8Image, bool)> {
    let rf = reference(r, s, factor, cache_dir)?;
    Ok((rf.image, rf.cached))
}

/// The reference of frame `s` at factor F with its floor, from the cache or rendered now (and
/// cached).
pub fn reference(r: &mut Renderer, s: &RenderSettings, factor: u32, cache_dir: &Path) -> Result<Reference> {
    check_factor(factor, s.width, s.height)?;
    let stem = cache_dir.join(format!("reference-{}", reference_key(r, s, factor)));
    let (png, json) = (stem.with_extension("png"), stem.with_extension("json"));
    if let Some(cached) = load_cached(&png, &json, s, factor) {
        return Ok(cached);
    }
    let (image, quarters) = render_reference(r, s, factor)?;
    let floor = ReferenceFloor::measure(factor, &image, &quarters)?;
    std::fs::create_dir_all(cache_dir).with_context(|| format!("creating {}", cache_dir.display()))?;
    image.save_png(&png)?;
    let text = serde_json::json!({"flip_mean": floor.flip_mean, "mse": floor.mse, "unconverged_share": floor.unconverged_share});
    std::fs::write(&json, text.to_string()).with_context(|| format!("writing {}", json.display()))?;
    Ok(Reference { image, floor, cached: false })
}

/// A cached reference: its PNG at the frame's size and its floor's numbers.
fn load_cached(png: &Path, json: &Path, s: &RenderSettings, factor: u32) -> Option<Reference> {
    let rgba = image::open(png).ok()?.to_rgba8();
    if rgba.width() != s.width || rgba.height() != s.height {
        return None;
    }
    let v: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(json).ok()?).ok()?;
    let num = |k: &str| v.get(k)?.as_f64();
    let floor = ReferenceFloor::from_parts(factor, num("flip_mean")?, num("mse")?, num("unconverged_share")?);
    let pixels = rgba.pixels().map(|p| p.0).collect();
    Some(Reference { image: Rgba8Image { width: s.width, height: s.height, pixels }, floor, cached: true })
}

/// The reference and its four quarters' images: one classic sub-frame a sample of the pattern.
fn render_reference(r: &mut Renderer, s: &RenderSettings, factor: u32) -> Result<(Rgba8Image, Vec<Rgba8Image>)> {
    let pattern = ReferencePattern::new(factor);
    let base = frame_settings(s);
    let n = (s.width * s.height) as usize;
    let mut quarters = Vec::with_capacity(4);
    let mut total = vec![[0.0f64; 3]; n];
    for q in 0..4 {
        let mut sum = vec![[0.0f64; 3]; n];
        for p in pattern.quarter(q) {
            let mut sub = base.clone();
            sub.sampling.offset = pattern::sub_frame_offset(p);
            sub.sampling.footprint = Some(footprint(factor));
            let f = r.render(&sub)?;
            for (acc, px) in sum.iter_mut().zip(&f.hdr) {
                for k in 0..3 {
                    acc[k] += f64::from(px[k]);
                }
            }
        }
        for (t, q) in total.iter_mut().zip(&sum) {
            for k in 0..3 {
                t[k] += q[k];
            }
        }
        let side = pattern.quarter_side();
        quarters.push(tone_map(&sum, f64::from(side * side), s));
    }
    Ok((tone_map(&total, f64::from(factor * factor), s), quarters))
}

/// The display image of summed radiance over `count` sub-frames.
fn tone_map(sum: &[[f64; 3]], count: f64, s: &RenderSettings) -> Rgba8Image {
    let pixels = sum
        .iter()
        .map(|c| {
            let v = c.map(|x| (display((x / count) as f32, s.exposure) * 255.0 + 0.5).floor().clamp(0.0, 255.0) as u8);
            [v[0], v[1], v[2], 255]
        })
        .collect();
    Rgba8Image { width: s.width, height: s.height, pixels }
}

/// The reference's edge pixels (`Renderer::edge_mask` at the reference's rate), cached next to the
/// reference image as a black-and-white PNG. Returns the mask and whether it came from the cache.
pub fn edge_mask(r: &mut Renderer, s: &RenderSettings, factor: u32, cache_dir: &Path) -> Result<(Vec<bool>, bool)> {
    let path = cache_dir.join(format!("edges-{}.png", reference_key(r, s, factor)));
    if let Ok(img) = image::open(&path) {
        let luma = img.to_luma8();
        if luma.width() == s.width && luma.height() == s.height {
            return Ok((luma.pixels().map(|p| p.0[0] > 127).collect(), true));
        }
    }
    let mask = r.edge_mask(s, factor)?;
    std::fs::create_dir_all(cache_dir).with_context(|| format!("creating {}", cache_dir.display()))?;
    let bytes: Vec<u8> = mask.iter().map(|&e| if e { 255 } else { 0 }).collect();
    image::GrayImage::from_raw(s.width, s.height, bytes)
        .context("edge mask size")?
        .save(&path)
        .with_context(|| format!("writing {}", path.display()))?;
    Ok((mask, false))
}
