//! The methods users pick instead of supersampling against host-side oracles built
//! from plain frames: the bilinear upscaler against a host resample of classic frames traced at
//! exactly its low-resolution sample positions (and the edge upscaler: its radiance against the
//! same oracle, its display against the bilinear one where the image is flat and against a host
//! twin of EASU + RCAS everywhere), FXAA against a host twin of its own edge test, and selective
//! supersampling at an intermediate mask against classic and full supersampling pixel by pixel,
//! with the mask recomputed on the host.
//!
//! The Cornell box has no textures and its light pattern is fixed (no per-pixel random numbers),
//! so a sample's radiance depends on its ray direction only: two frames that shoot the same ray
//! get the same bits.

#[path = "../common/mod.rs"]
mod common;
mod fxaa;
mod selective;
mod upscale;

use std::collections::HashMap;

use common::*;
use trisample::image_io::Rgba8Image;
use trisample::render::{Frame, RenderSettings, Renderer};
use trisample::sampling::{Method, SamplingParams, Upscaler};
use trisample::scene::cornell_box;

fn settings(width: u32, height: u32, sampling: SamplingParams) -> RenderSettings {
    let sampling = sampling.settings().unwrap_or_else(|e| panic!("{sampling:?}: {e:#}"));
    RenderSettings { width, height, light_samples: 2, sampling, ..RenderSettings::default() }
}

fn method(m: Method) -> SamplingParams {
    SamplingParams { method: m, ..SamplingParams::default() }
}

fn render(r: &mut Renderer, s: &RenderSettings, what: &str) -> Frame {
    let f = r.render(s).unwrap_or_else(|e| panic!("{what}: {e:#}"));
    assert_finite_frame(&f, what);
    f
}

fn rgb(p: [f32; 4]) -> [f32; 3] {
    [p[0], p[1], p[2]]
}

/// An image that is neither black nor flat: the 90th percentile of its mean channel is lit
/// (> 0.05; the Cornell box at exposure 1 is dark, with its median near 0.002-0.07 and a tenth of
/// it black) and at least twice the 10th percentile.
fn assert_has_contrast(hdr: &[[f32; 3]], what: &str) {
    let mut lum: Vec<f32> = hdr.iter().map(|p| (p[0] + p[1] + p[2]) / 3.0).collect();
    lum.sort_by(f32::total_cmp);
    let q = |f: f64| lum[((lum.len() - 1) as f64 * f) as usize];
    let (p10, p90) = (q(0.1), q(0.9));
    assert!(p90 > 0.05, "{what}: black image (90th percentile mean channel {p90})");
    assert!(p90 > 2.0 * p10, "{what}: flat image (10th and 90th percentile mean channel {p10}, {p90})");
}

fn from_rgb8(width: u32, height: u32, f: impl Fn(u32, u32) -> [u8; 3]) -> Rgba8Image {
    let mut pixels = Vec::with_capacity((width * height) as usize);
    for y in 0..height {
        for x in 0..width {
            let [r, g, b] = f(x, y);
            pixels.push([r, g, b, 255]);
        }
    }
    Rgba8Image { width, height, pixels }
}
