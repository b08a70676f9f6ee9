//! The reference's own error, and which comparisons it leaves undecided.
//!
//! The reference's F² samples are four quarter patterns of (F/2)² samples each
//! (`pattern.rs`). Each quarter is a reference at half the density; the floor is the mean
//! distance (FLIP, and PSNR from the mean squared error) between the reference and its four
//! quarters. A quarter's error is about twice the reference's or more (an edge is resolved to
//! 4/F² instead of 1/F²), so its distance to the reference is at least the reference's own
//! error: the floor overstates it rather than hide it.
//!
//! A distance to the reference differs from the distance to the truth by at most the
//! reference's own error e (triangle inequality; for FLIP, whose per-pixel map is not a metric,
//! as a working rule). So an error within e of zero cannot be told from the reference, and two
//! errors, each off by up to e in either direction, can only be ordered when they are more than
//! 2e apart; a comparison that rests on a smaller gap is reported `within_reference_floor`.

use crate::bench::output::finite_or_string;
use crate::image_io::Rgba8Image;
use crate::metrics::{compare, psnr_from_mse};
use anyhow::Result;

/// A pixel whose quarters differ from the reference by more than this (8-bit display steps, in
/// any channel) has not converged at the quarters' density.
pub const UNCONVERGED_STEPS: i32 = 4;

/// `reference_floor` in results.json, temporal.json and summary.json.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize)]
pub struct ReferenceFloor {
    /// How it was measured: `quarters` (the reference against each of its four quarter-density
    /// patterns, F/2×F/2 samples each, averaged).
    pub method: &'static str,
    /// The reference's density it describes (F: F×F samples a pixel).
    pub ss: u32,
    /// Mean FLIP of a quarter against the reference.
    pub flip_mean: f64,
    /// PSNR of the quarters' mean squared error (dB; "inf" when they equal the reference).
    #[serde(serialize_with = "finite_or_string")]
    pub psnr: f64,
    /// The quarters' mean squared error (8-bit display values).
    pub mse: f64,
    /// Share of pixels where some quarter differs from the reference by more than
    /// `unconverged_steps` in some channel: where a denser reference would still move.
    pub unconverged_share: f64,
    pub unconverged_steps: i32,
}

impl ReferenceFloor {
    /// The floor of a reference against its quarters' images.
    pub fn measure(ss: u32, reference: &Rgba8Image, quarters: &[Rgba8Image]) -> Result<ReferenceFloor> {
        let (mut flip, mut mse) = (0.0, 0.0);
        let mut unconverged = vec![false; reference.pixels.len()];
        for q in quarters {
            let e = compare(q, reference)?;
            flip += e.flip_mean;
            mse += e.mse;
            for ((u, a), b) in unconverged.iter_mut().zip(&q.pixels).zip(&reference.pixels) {
                *u |= (0..3).any(|k| (i32::from(a[k]) - i32::from(b[k])).abs() > UNCONVERGED_STEPS);
            }
        }
        let n = quarters.len().max(1) as f64;
        Ok(ReferenceFloor::from_parts(ss, flip / n, mse / n, share(&unconverged)))
    }

    pub fn from_parts(ss: u32, flip_mean: f64, mse: f64, unconverged_share: f64) -> ReferenceFloor {
        ReferenceFloor {
            method: "quarters",
            ss,
            flip_mean,
            psnr: psnr_from_mse(mse),
            mse,
            unconverged_share,
            unconverged_steps: UNCONVERGED_STEPS,
        }
    }

    /// Whether two measured FLIP means are more than twice the floor apart: their order holds
    /// whatever the reference's own error.
    pub fn separates_flip(&self, a: f64, b: f64) -> bool {
        (a - b).abs() > 2.0 * self.flip_mean
    }

    /// Whether an error (FLIP mean, or PSNR as RMSE) is itself within the floor: the run cannot be
    /// told from the reference (one-sided: the reference's own error is all that is unknown).
    pub fn contains(&self, flip_mean: f64, psnr_db: f64) -> bool {
        flip_mean <= self.flip_mean || rmse(psnr_db) <= self.mse.sqrt()
    }

    /// A FLIP bound `flip ≤ target` between two measured errors (the target comes from a
    /// baseline's), moved by twice the floor: `side` +1 asks that it hold whatever the
    /// reference's error, −1 that it may hold.
    pub fn flip_holds(&self, flip: f64, target: f64, side: f64) -> bool {
        flip <= target - side * 2.0 * self.flip_mean
    }

    /// A PSNR bound `psnr ≥ target` moved by twice the floor, compared as root-mean-square errors,
    /// which obey the triangle inequality (see `flip_holds`).
    pub fn psnr_holds(&self, psnr_db: f64, target_db: f64, side: f64) -> bool {
        rmse(psnr_db) <= rmse(target_db) - side * 2.0 * self.mse.sqrt()
    }
}

/// RMSE (8-bit) of a PSNR in dB with peak 255 (∞ dB: 0).
fn rmse(psnr_db: f64) -> f64 {
    255.0 * 10f64.powf(-psnr_db / 20.0)
}

fn share(v: &[bool]) -> f64 {
    v.iter().filter(|&&b| b).count() as f64 / v.len().max(1) as f64
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn gaps_within_the_floor_do_not_separate() {
        // FLIP floor 0.002; RMSE floor 1 (PSNR 48.13 dB).
        let f = ReferenceFloor::from_parts(8, 0.002, 1.0, 0.01);
        assert!((f.psnr - 48.1308).abs() < 1e-3, "{}", f.psnr);
        // Two measured errors are ordered only beyond twice the floor.
        assert!(!f.separates_flip(0.0050, 0.0085) && f.separates_flip(0.0050, 0.0095));
        // 40 dB is RMSE 2.55, 44 dB 1.61: 0.94 apart, within 2 (40 dB may or may not reach a
        // 44 dB bound); 30 dB (8.06) is not (40 dB surely reaches 30, 30 surely misses 40).
        assert!(f.psnr_holds(40.0, 44.0, -1.0) && !f.psnr_holds(40.0, 44.0, 1.0));
        assert!(f.psnr_holds(40.0, 30.0, 1.0) && !f.psnr_holds(30.0, 40.0, -1.0));
        // A method equal to the reference, or off by less than the floor, is within it.
        assert!(f.contains(0.0, f64::INFINITY) && f.contains(0.0015, 45.0) && f.contains(0.01, 50.0));
        assert!(!f.contains(0.01, 40.0) && !f.contains(0.0025, 47.0));
        // Bounds: FLIP ≤ 0.010 holds for sure at 0.0055, may hold up to 0.014.
        assert!(f.flip_holds(0.0055, 0.010, 1.0) && !f.flip_holds(0.0065, 0.010, 1.0));
        assert!(f.flip_holds(0.0139, 0.010, -1.0) && !f.flip_holds(0.0141, 0.010, -1.0));
    }
}
