//! Error metrics of a rendered image against a reference, measured on the tone-mapped 8-bit
//! image the user sees (not on linear radiance): LDR-FLIP (NVIDIA's reference implementation,
//! via the `nv-flip` crate), MSE and PSNR.
//!
//! Alpha is ignored everywhere: the tone-map pass writes opaque pixels, and FLIP is defined on
//! RGB only.

mod flip;
mod psnr;
mod temporal;

pub use flip::{flip_map, FLIP_PIXELS_PER_DEGREE};
pub use psnr::{mse, psnr, psnr_from_mse};
pub use temporal::{flip_image, sequence_tpsnr, temporal_error_map, temporal_mse, temporal_psnr};

use crate::image_io::Rgba8Image;
use anyhow::{bail, Result};
use serde::{Serialize, Serializer};

/// FLIP value above which a pixel counts as visibly wrong in [`ErrorMetrics::flip_over_0_1`].
pub const FLIP_VISIBLE_THRESHOLD: f32 = 0.1;

/// Summary of how far a test image is from its reference.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct ErrorMetrics {
    /// Mean of the per-pixel LDR-FLIP map, in [0, 1]; the single number FLIP's authors recommend.
    pub flip_mean: f64,
    /// PSNR in dB over 8-bit RGB, peak 255; `f64::INFINITY` for identical images, which JSON
    /// cannot hold, so it is serialized as the string `"inf"`.
    #[serde(serialize_with = "serialize_psnr")]
    pub psnr: f64,
    /// Share of pixels whose FLIP value exceeds [`FLIP_VISIBLE_THRESHOLD`], in [0, 1].
    pub flip_over_0_1: f64,
    /// Mean squared error over 8-bit RGB values (0..=255 scale).
    pub mse: f64,
}

/// All metrics of `test` against `reference`; computes the FLIP map once.
pub fn compare(test: &Rgba8Image, reference: &Rgba8Image) -> Result<ErrorMetrics> {
    Ok(compare_with_map(test, reference)?.0)
}

/// [`compare`], also returning the per-pixel FLIP map it was computed from (row-major, top row
/// first), for measures over a subset of pixels such as [`missed_features`].
pub fn compare_with_map(test: &Rgba8Image, reference: &Rgba8Image) -> Result<(ErrorMetrics, Vec<f32>)> {
    let map = flip_map(test, reference)?;
    let mse = mse(test, reference)?;
    let metrics = ErrorMetrics {
        flip_mean: mean(&map),
        psnr: psnr_from_mse(mse),
        flip_over_0_1: share_above(&map, FLIP_VISIBLE_THRESHOLD),
        mse,
    };
    Ok((metrics, map))
}

/// Missed features: the share of edge pixels (`edges[i]`: pixel i of the reference covers more
/// than one object or material at the reference's sampling rate) whose FLIP exceeds
/// [`FLIP_VISIBLE_THRESHOLD`] (0.1), in [0, 1]. A frame without edge pixels has nothing to miss:
/// 0. `flip_map` and `edges` are the same screen's pixels in the same order; a length mismatch is
/// a caller's bug and panics.
pub fn missed_features(flip_map: &[f32], edges: &[bool]) -> f64 {
    assert_eq!(flip_map.len(), edges.len(), "missed_features: FLIP map and edge mask of different sizes");
    let (mut edge, mut missed) = (0usize, 0usize);
    for (&f, &e) in flip_map.iter().zip(edges) {
        if e {
            edge += 1;
            if f > FLIP_VISIBLE_THRESHOLD {
                missed += 1;
            }
        }
    }
    if edge == 0 {
        0.0
    } else {
        missed as f64 / edge as f64
    }
}

/// Mean in f64: NVIDIA's pool sums in f32, which drifts on multi-megapixel maps.
fn mean(values: &[f32]) -> f64 {
    values.iter().map(|&v| f64::from(v)).sum::<f64>() / values.len() as f64
}

fn share_above(values: &[f32], threshold: f32) -> f64 {
    values.iter().filter(|&&v| v > threshold).count() as f64 / values.len() as f64
}

/// Rejects pairs no metric is defined for, so callers get an error instead of a panic in FFI.
fn check_pair(test: &Rgba8Image, reference: &Rgba8Image) -> Result<()> {
    check_image("test", test)?;
    check_image("reference", reference)?;
    if (test.width, test.height) != (reference.width, reference.height) {
        bail!(
            "image size mismatch: test is {}x{}, reference is {}x{}",
            test.width,
            test.height,
            reference.width,
            reference.height
        );
    }
    Ok(())
}

fn check_image(name: &str, image: &Rgba8Image) -> Result<()> {
    if image.width == 0 || image.height == 0 {
        bail!("{name} image is empty ({}x{})", image.width, image.height);
    }
    let expected = image.width as usize * image.height as usize;
    if image.pixels.len() != expected {
        bail!(
            "{name} image is {}x{} but holds {} pixels instead of {expected}",
            image.width,
            image.height,
            image.pixels.len()
        );
    }
    Ok(())
}

fn serialize_psnr<S: Serializer>(psnr: &f64, serializer: S) -> Result<S::Ok, S::Error> {
    if psnr.is_infinite() && psnr.is_sign_positive() {
        serializer.serialize_str("inf")
    } else {
        serializer.serialize_f64(*psnr)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn image(width: u32, height: u32, value: u8) -> Rgba8Image {
        Rgba8Image { width, height, pixels: vec![[value, value, value, 255]; (width * height) as usize] }
    }

    #[test]
    fn infinite_psnr_serializes_as_string() {
        let m = ErrorMetrics { flip_mean: 0.0, psnr: f64::INFINITY, flip_over_0_1: 0.0, mse: 0.0 };
        let json = serde_json::to_value(m).unwrap();
        assert_eq!(json["psnr"], "inf");
        let m = ErrorMetrics { psnr: 30.5, ..m };
        assert_eq!(serde_json::to_value(m).unwrap()["psnr"], 30.5);
    }

    #[test]
    fn malformed_pixel_count_is_an_error() {
        let mut bad = image(4, 4, 0);
        bad.pixels.pop();
        let err = check_pair(&bad, &image(4, 4, 0)).unwrap_err().to_string();
        assert!(err.contains("15 pixels instead of 16"), "{err}");
    }

    #[test]
    fn empty_image_is_an_error() {
        assert!(compare(&image(0, 3, 0), &image(0, 3, 0)).is_err());
    }

    #[test]
    fn missed_features_counts_edge_pixels_strictly_above_0_1() {
        let map = [0.5, 0.1, 0.0, 0.9, 0.2, 0.05];
        // Edge pixels: 0 (0.5: missed), 1 (0.1: not above), 2 (0.0), 4 (0.2: missed); 3 is not an edge.
        let edges = [true, true, true, false, true, false];
        assert_eq!(missed_features(&map, &edges), 0.5);
        assert_eq!(missed_features(&map, &[true; 6]), 0.5);
        assert_eq!(missed_features(&[0.0; 3], &[true; 3]), 0.0);
        assert_eq!(missed_features(&[1.0; 3], &[true; 3]), 1.0);
    }

    #[test]
    fn missed_features_without_edges_is_zero() {
        assert_eq!(missed_features(&[0.9, 0.9], &[false, false]), 0.0);
        assert_eq!(missed_features(&[], &[]), 0.0);
    }

    #[test]
    #[should_panic(expected = "different sizes")]
    fn missed_features_rejects_mismatched_sizes() {
        missed_features(&[0.0; 3], &[true; 2]);
    }

    #[test]
    fn compare_with_map_agrees_with_compare() {
        let a = image(8, 8, 100);
        let b = image(8, 8, 140);
        let (m, map) = compare_with_map(&a, &b).unwrap();
        assert_eq!(m, compare(&a, &b).unwrap());
        assert_eq!(map.len(), 64);
        assert!((mean(&map) - m.flip_mean).abs() < 1e-12);
    }

    #[test]
    fn share_counts_strictly_above() {
        assert_eq!(share_above(&[0.1, 0.2, 0.0, 0.5], 0.1), 0.5);
    }
}
