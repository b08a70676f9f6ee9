//! Temporal error of an image sequence against its reference sequence, on the 8-bit display
//! values, and FLIP maps as images.
//!
//! tPSNR (the temporal PSNR video super-resolution work reports): for consecutive frames k − 1, k
//! of the test sequence f and of the reference sequence r, the signed frame-to-frame differences
//! Δf = f_k − f_{k−1} and Δr = r_k − r_{k−1} (per RGB channel, in −255…255); the temporal MSE of
//! the pair is the mean over pixels and RGB channels of (Δf − Δr)², and tPSNR = 10 log10(255² /
//! tMSE) (+∞ when the differences agree everywhere). A sequence's tPSNR pools the pairs: the
//! mean tMSE over every pair, then the same formula. A method whose error changes from frame to
//! frame (flicker, crawling aliasing, a decision that refines different samples each frame) has
//! a low tPSNR even when each frame's PSNR is fine; an error that stays put on a still camera
//! costs nothing.

use super::{check_pair, psnr_from_mse};
use crate::image_io::Rgba8Image;
use anyhow::Result;

/// Temporal MSE of one pair of consecutive frames (see the module's text).
pub fn temporal_mse(prev: &Rgba8Image, cur: &Rgba8Image, ref_prev: &Rgba8Image, ref_cur: &Rgba8Image) -> Result<f64> {
    check_pair(cur, prev)?;
    check_pair(cur, ref_cur)?;
    check_pair(cur, ref_prev)?;
    let mut sum: u64 = 0;
    for (((p, c), rp), rc) in prev.pixels.iter().zip(&cur.pixels).zip(&ref_prev.pixels).zip(&ref_cur.pixels) {
        for k in 0..3 {
            let d = (i64::from(c[k]) - i64::from(p[k])) - (i64::from(rc[k]) - i64::from(rp[k]));
            sum += (d * d) as u64;
        }
    }
    Ok(sum as f64 / (3 * cur.pixels.len()) as f64)
}

/// Per pixel, the mean over RGB of (Δf − Δr)² for one pair (their mean is [`temporal_mse`]).
pub fn temporal_error_map(
    prev: &Rgba8Image,
    cur: &Rgba8Image,
    ref_prev: &Rgba8Image,
    ref_cur: &Rgba8Image,
) -> Result<Vec<f64>> {
    check_pair(cur, prev)?;
    check_pair(cur, ref_cur)?;
    check_pair(cur, ref_prev)?;
    let map = prev
        .pixels
        .iter()
        .zip(&cur.pixels)
        .zip(&ref_prev.pixels)
        .zip(&ref_cur.pixels)
        .map(|(((p, c), rp), rc)| {
            (0..3)
                .map(|k| {
                    let d = (i64::from(c[k]) - i64::from(p[k])) - (i64::from(rc[k]) - i64::from(rp[k]));
                    (d * d) as f64
                })
                .sum::<f64>()
                / 3.0
        })
        .collect();
    Ok(map)
}

/// tPSNR of a pair (dB; +∞ when the frame-to-frame differences agree).
pub fn temporal_psnr(prev: &Rgba8Image, cur: &Rgba8Image, ref_prev: &Rgba8Image, ref_cur: &Rgba8Image) -> Result<f64> {
    Ok(psnr_from_mse(temporal_mse(prev, cur, ref_prev, ref_cur)?))
}

/// A sequence's pooled tMSE and tPSNR over its consecutive pairs (None for fewer than 2 frames).
pub fn sequence_tpsnr(frames: &[Rgba8Image], reference: &[Rgba8Image]) -> Result<Option<(f64, f64)>> {
    anyhow::ensure!(
        frames.len() == reference.len(),
        "{} frames for {} reference frames",
        frames.len(),
        reference.len()
    );
    if frames.len() < 2 {
        return Ok(None);
    }
    let mut sum = 0.0;
    for k in 1..frames.len() {
        sum += temporal_mse(&frames[k - 1], &frames[k], &reference[k - 1], &reference[k])?;
    }
    let mse = sum / (frames.len() - 1) as f64;
    Ok(Some((mse, psnr_from_mse(mse))))
}

/// A FLIP map (values in [0, 1], row-major) drawn with FLIP's magma colour map, as NVIDIA's tool
/// shows it.
pub fn flip_image(map: &[f32], width: u32, height: u32) -> Rgba8Image {
    assert_eq!(map.len(), width as usize * height as usize, "flip_image: one value a pixel");
    let values = nv_flip::FlipImageFloat::with_data(width, height, map);
    let rgb = values.apply_color_lut(&nv_flip::magma_lut()).to_vec();
    let pixels = rgb.chunks_exact(3).map(|c| [c[0], c[1], c[2], 255]).collect();
    Rgba8Image { width, height, pixels }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn img(values: &[u8]) -> Rgba8Image {
        Rgba8Image { width: values.len() as u32, height: 1, pixels: values.iter().map(|&v| [v, v, v, 255]).collect() }
    }

    #[test]
    fn a_constant_error_costs_nothing_a_changing_one_does() {
        // The test sequence is the reference + 10 everywhere: the differences agree.
        let r = [img(&[10, 20]), img(&[30, 40])];
        let f = [img(&[20, 30]), img(&[40, 50])];
        assert_eq!(temporal_mse(&f[0], &f[1], &r[0], &r[1]).unwrap(), 0.0);
        assert_eq!(temporal_psnr(&f[0], &f[1], &r[0], &r[1]).unwrap(), f64::INFINITY);
        // A pixel that flickers by 6 while the reference stays: (6)² on one of two pixels.
        let r = [img(&[10, 20]), img(&[10, 20])];
        let f = [img(&[10, 20]), img(&[16, 20])];
        assert_eq!(temporal_mse(&f[0], &f[1], &r[0], &r[1]).unwrap(), 18.0);
        assert_eq!(temporal_error_map(&f[0], &f[1], &r[0], &r[1]).unwrap(), [36.0, 0.0]);
        // Signed: a frame that moves opposite to the reference counts both.
        let r = [img(&[10]), img(&[20])];
        let f = [img(&[20]), img(&[10])];
        assert_eq!(temporal_mse(&f[0], &f[1], &r[0], &r[1]).unwrap(), 400.0);
    }

    #[test]
    fn sequences_pool_the_pairs() {
        let r = vec![img(&[0]), img(&[0]), img(&[0])];
        let f = vec![img(&[0]), img(&[2]), img(&[2])];
        let (mse, psnr) = sequence_tpsnr(&f, &r).unwrap().unwrap();
        assert_eq!(mse, 2.0); // (4 + 0) / 2
        assert!((psnr - 10.0 * (255.0f64 * 255.0 / 2.0).log10()).abs() < 1e-12);
        assert!(sequence_tpsnr(&f[..1], &r[..1]).unwrap().is_none());
        assert!(sequence_tpsnr(&f, &r[..2]).is_err());
    }

    #[test]
    fn flip_image_is_magma() {
        let im = flip_image(&[0.0, 1.0], 2, 1);
        assert_eq!(im.pixels.len(), 2);
        // Magma runs from near black to pale yellow.
        assert!(im.pixels[0][..3].iter().all(|&c| c < 30), "{:?}", im.pixels[0]);
        assert!(im.pixels[1][0] > 200 && im.pixels[1][1] > 200, "{:?}", im.pixels[1]);
    }
}
