//! Writing what a frame produced: tone-mapped sRGB PNGs.

use anyhow::{bail, Context, Result};
use std::path::Path;

/// An 8-bit RGBA image as the tone-map pass wrote it (row-major, top row first).
#[derive(Clone, Debug, PartialEq)]
pub struct Rgba8Image {
    pub width: u32,
    pub height: u32,
    pub pixels: Vec<[u8; 4]>,
}

impl Rgba8Image {
    pub fn from_packed(width: u32, height: u32, packed: &[u32]) -> Self {
        let n = (width * height) as usize;
        let pixels = packed[..n].iter().map(|p| p.to_le_bytes()).collect();
        Rgba8Image { width, height, pixels }
    }

    pub fn pixel(&self, x: u32, y: u32) -> [u8; 4] {
        self.pixels[(y * self.width + x) as usize]
    }

    pub fn save_png(&self, path: &Path) -> Result<()> {
        match path.extension().and_then(|e| e.to_str()).map(str::to_ascii_lowercase) {
            Some(e) if e == "png" => {}
            _ => bail!("{}: only .png (tone-mapped) or .exr (linear, via --out) output is supported", path.display()),
        }
        let bytes: Vec<u8> = self.pixels.iter().flatten().copied().collect();
        image::save_buffer(path, &bytes, self.width, self.height, image::ColorType::Rgba8)
            .with_context(|| format!("writing {}", path.display()))
    }
}

/// Writes linear radiance (RGBA32F, row-major) as an OpenEXR file: the untone-mapped frame, for
/// comparisons with other renderers (docs/ALGORITHM.md §4).
pub fn save_exr(width: u32, height: u32, hdr: &[[f32; 4]], path: &Path) -> Result<()> {
    let n = (width as usize) * (height as usize);
    if hdr.len() < n {
        bail!("{}: {} pixels for a {width}x{height} image", path.display(), hdr.len());
    }
    let data: Vec<f32> = hdr[..n].iter().flat_map(|p| [p[0], p[1], p[2], 1.0]).collect();
    let img = image::Rgba32FImage::from_raw(width, height, data).context("EXR buffer size")?;
    img.save_with_format(path, image::ImageFormat::OpenExr).with_context(|| format!("writing {}", path.display()))
}

/// Writes a frame: linear OpenEXR when the name ends in `.exr`, else the tone-mapped sRGB PNG.
pub fn save_frame(image: &Rgba8Image, hdr: &[[f32; 4]], path: &Path) -> Result<()> {
    match path.extension().and_then(|e| e.to_str()).map(str::to_ascii_lowercase).as_deref() {
        Some("exr") => save_exr(image.width, image.height, hdr, path),
        _ => image.save_png(path),
    }
}
