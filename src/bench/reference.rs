//! The reference image of a frame: SSAA at a high factor (default 8×8), rendered as F²/4
//! sub-frames of 2×2 SSAA with sub-pixel offsets (so memory stays that of an S = 2 frame) and
//! averaged in linear radiance, then tone mapped. Cached on disk by a hash of everything that
//! decides it: scene, camera, frame settings, back-end and trisample's version.

use crate::image_io::Rgba8Image;
use crate::render::{RenderSettings, Renderer};
use crate::sampling::{Method, SamplingSettings};
use crate::tonemap::display;
use anyhow::{bail, Context, Result};
use std::path::{Path, PathBuf};

/// FNV-1a, 64-bit: stable across runs and platforms (std's hasher is not).
struct Fnv(u64);
impl Fnv {
    fn write(&mut self, bytes: &[u8]) {
        for b in bytes {
            self.0 ^= u64::from(*b);
            self.0 = self.0.wrapping_mul(0x0100_0000_01b3);
        }
    }
}

/// The cache key of a reference image.
pub fn reference_key(r: &Renderer, s: &RenderSettings, factor: u32) -> String {
    let mut h = Fnv(0xcbf2_9ce4_8422_2325);
    let scene = r.scene();
    for m in &scene.meshes {
        h.write(bytemuck::cast_slice(&m.positions));
        h.write(bytemuck::cast_slice(&m.normals));
        h.write(bytemuck::cast_slice(&m.indices));
        h.write(&m.material.to_le_bytes());
    }
    for i in &scene.instances {
        h.write(&i.mesh.to_le_bytes());
        h.write(bytemuck::cast_slice(&i.transform.to_cols_array()));
    }
    let text = format!(
        "{:?}|{:?}|{:?}|{}x{}|b{}|l{}|e{}|f{factor}|{}|{}",
        scene.materials,
        scene.camera,
        scene.background,
        s.width,
        s.height,
        s.bounces,
        s.light_samples,
        s.exposure,
        r.backend,
        env!("CARGO_PKG_VERSION")
    );
    h.write(text.as_bytes());
    format!("{:016x}", h.0)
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

/// Renders the reference, or loads it from `cache_dir` when it was rendered before.
/// Returns the image and whether it came from the cache.
pub fn reference_image(
    r: &mut Renderer,
    s: &RenderSettings,
    factor: u32,
    cache_dir: &Path,
) -> Result<(Rgba8Image, bool)> {
    if factor < 2 || !factor.is_power_of_two() {
        bail!("--reference-ss {factor}: must be a power of two >= 2");
    }
    let path = cache_dir.join(format!("reference-{}.png", reference_key(r, s, factor)));
    if let Ok(img) = image::open(&path) {
        let rgba = img.to_rgba8();
        if rgba.width() == s.width && rgba.height() == s.height {
            let pixels = rgba.pixels().map(|p| p.0).collect();
            return Ok((Rgba8Image { width: s.width, height: s.height, pixels }, true));
        }
    }
    let img = render_reference(r, s, factor)?;
    std::fs::create_dir_all(cache_dir).with_context(|| format!("creating {}", cache_dir.display()))?;
    img.save_png(&path)?;
    Ok((img, false))
}

fn render_reference(r: &mut Renderer, s: &RenderSettings, factor: u32) -> Result<Rgba8Image> {
    let sub = factor / 2; // sub-frames per axis, each an S = 2 frame
    let n = (s.width * s.height) as usize;
    let mut sum = vec![[0.0f64; 3]; n];
    for b in 0..sub {
        for a in 0..sub {
            // Sample i of the 2x frame stands for sample 2·sub·(i/2)… of the F× grid: shift by
            // (a + ½)/F − ¼ so the sub-frames tile the F×F positions of every pixel.
            let off = |k: u32| (k as f32 + 0.5) / factor as f32 - 0.25;
            let settings = RenderSettings {
                sampling: SamplingSettings {
                    method: Method::Ssaa,
                    ss: 2,
                    offset: [off(a), off(b)],
                    // Each sub-frame alone: jitter and history would move and blend its samples.
                    temporal: false,
                    ..s.sampling.clone()
                },
                ..s.clone()
            };
            let f = r.render(&settings)?;
            for (acc, p) in sum.iter_mut().zip(&f.hdr) {
                for k in 0..3 {
                    acc[k] += f64::from(p[k]);
                }
            }
        }
    }
    let frames = f64::from(sub * sub);
    let pixels = sum
        .iter()
        .map(|c| {
            let v = c.map(|x| (display((x / frames) as f32, s.exposure) * 255.0 + 0.5).floor().clamp(0.0, 255.0) as u8);
            [v[0], v[1], v[2], 255]
        })
        .collect();
    Ok(Rgba8Image { width: s.width, height: s.height, pixels })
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
