//! Animated GIFs of a sequence and of its FLIP maps (`--gif`).

use crate::image_io::Rgba8Image;
use anyhow::{Context, Result};
use std::path::Path;

/// An animated GIF of `frames` (25 frames a second, looping).
pub fn write_gif(path: &Path, frames: &[Rgba8Image]) -> Result<()> {
    use image::codecs::gif::{GifEncoder, Repeat};
    let file = std::fs::File::create(path).with_context(|| format!("writing {}", path.display()))?;
    let mut enc = GifEncoder::new_with_speed(std::io::BufWriter::new(file), 10);
    enc.set_repeat(Repeat::Infinite).with_context(|| format!("writing {}", path.display()))?;
    for f in frames {
        let raw: Vec<u8> = f.pixels.iter().flatten().copied().collect();
        let rgba = image::RgbaImage::from_raw(f.width, f.height, raw).context("GIF frame size")?;
        let frame = image::Frame::from_parts(rgba, 0, 0, image::Delay::from_numer_denom_ms(40, 1));
        enc.encode_frame(frame).with_context(|| format!("writing {}", path.display()))?;
    }
    Ok(())
}
