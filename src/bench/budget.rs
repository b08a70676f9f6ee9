//! Budget mode: pick τ and L for a scene from a quick calibration sweep, either the most
//! accurate configuration that fits a frame-time budget, or the fastest one within an error
//! bound (FLIP mean against a cached SSAA reference).

use super::reference::reference_image;
use super::timing::time_frames;
use crate::metrics::compare;
use crate::render::{RenderSettings, Renderer};
use crate::sampling::levels::max_levels;
use crate::sampling::{Adaptive, SamplingSettings, Scheme};
use anyhow::{bail, Result};
use std::path::Path;

/// What the user asked for.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Goal {
    /// Lowest error whose median frame time is at most this many ms.
    BudgetMs(f64),
    /// Lowest frame time whose FLIP mean is at most this.
    MaxError(f64),
}

/// One calibration point.
#[derive(Clone, Debug, serde::Serialize)]
pub struct Candidate {
    pub levels: u32,
    pub threshold: f32,
    pub frame_ms: f64,
    pub flip_mean: f64,
    pub rays_per_pixel: f64,
}

/// The choice and the sweep it came from.
#[derive(Clone, Debug, serde::Serialize)]
pub struct Choice {
    pub goal: Goal,
    pub levels: u32,
    pub threshold: f32,
    pub predicted_frame_ms: f64,
    pub predicted_flip: f64,
    pub calibration: Vec<Candidate>,
}

const THRESHOLDS: [f32; 8] = [0.0, 0.005, 0.01, 0.02, 0.05, 0.1, 0.2, 0.5];
/// The reference of the calibration: cheaper than the bench's 16×16, cached all the same.
const REFERENCE_SS: u32 = 4;

/// Runs the calibration sweep over L ∈ {2, 3, 4} (where valid) × τ and picks per `goal`.
pub fn choose(r: &mut Renderer, s: &RenderSettings, goal: Goal, frames: usize, cache_dir: &Path) -> Result<Choice> {
    match goal {
        Goal::BudgetMs(v) | Goal::MaxError(v) if !(v.is_finite() && v > 0.0) => {
            bail!("budget {v}: must be a finite positive number")
        }
        _ => {}
    }
    let Some(adaptive) = s.sampling.adaptive().copied() else {
        bail!("--budget-ms / --max-error choose τ and L of an adaptive method: use --method quad or tri");
    };
    let (reference, _) = reference_image(r, s, REFERENCE_SS, cache_dir)?;
    let max_l = max_levels(s.width, s.height, adaptive.ss, adaptive.grid == crate::sampling::Grid::Tri);
    let pixels = f64::from(s.width) * f64::from(s.height);
    let mut calibration = Vec::new();
    for levels in (2..=4).filter(|&l| l <= max_l) {
        for &threshold in &THRESHOLDS {
            let scheme = Scheme::Adaptive(Adaptive { levels, threshold, ..adaptive });
            let cs = RenderSettings { sampling: SamplingSettings { scheme, ..s.sampling.clone() }, ..s.clone() };
            let (timing, frame) = time_frames(r, &cs, 1, frames)?;
            let err = compare(&frame.image, &reference)?;
            calibration.push(Candidate {
                levels,
                threshold,
                frame_ms: timing.frame_ms.median,
                flip_mean: err.flip_mean,
                rays_per_pixel: frame.stats.rays as f64 / pixels,
            });
        }
    }
    if calibration.is_empty() {
        bail!("{}x{} at --ss {} has fewer than 2 levels: nothing to choose", s.width, s.height, adaptive.ss);
    }
    let pick = match goal {
        Goal::BudgetMs(ms) => calibration
            .iter()
            .filter(|c| c.frame_ms <= ms)
            .min_by(|a, b| a.flip_mean.total_cmp(&b.flip_mean))
            .ok_or_else(|| fastest_error(&calibration, ms))?,
        Goal::MaxError(e) => calibration
            .iter()
            .filter(|c| c.flip_mean <= e)
            .min_by(|a, b| a.frame_ms.total_cmp(&b.frame_ms))
            .ok_or_else(|| best_error(&calibration, e))?,
    }
    .clone();
    Ok(Choice {
        goal,
        levels: pick.levels,
        threshold: pick.threshold,
        predicted_frame_ms: pick.frame_ms,
        predicted_flip: pick.flip_mean,
        calibration,
    })
}

fn fastest_error(c: &[Candidate], ms: f64) -> anyhow::Error {
    let f = c.iter().min_by(|a, b| a.frame_ms.total_cmp(&b.frame_ms)).expect("non-empty");
    anyhow::anyhow!(
        "--budget-ms {ms}: no configuration fits; the fastest (L={}, τ={}) takes {:.2} ms",
        f.levels,
        f.threshold,
        f.frame_ms
    )
}

fn best_error(c: &[Candidate], e: f64) -> anyhow::Error {
    let b = c.iter().min_by(|a, b| a.flip_mean.total_cmp(&b.flip_mean)).expect("non-empty");
    anyhow::anyhow!(
        "--max-error {e}: no configuration is that accurate; the best (L={}, τ={}) has FLIP {:.4}",
        b.levels,
        b.threshold,
        b.flip_mean
    )
}
