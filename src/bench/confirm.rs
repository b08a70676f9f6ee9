//! Equal quality that was rendered. The sweep gives each configuration's curve at a few τ; where
//! a bound (a baseline's error within a tolerance) is crossed between two sweep points, the τ
//! and the figures there were once interpolated: a render that never ran. Here the crossing is
//! bracketed by real renders instead: bisection on τ (geometric, τ spans decades) between the
//! last sweep point within the bound and the first beyond it, until the bracket is narrower than
//! [`BRACKET_RATIO`] (or [`BRACKET_WIDTH`] from τ = 0) or [`MAX_RENDERS`] renders were made. The
//! row then reports the last render within the bound, timed like every sweep point
//! (`confirmed: true`); the interpolation stays beside it as `estimate`.

use super::quality::{baselines, bounds, equal_quality, first_failing, groups, holds_all, Bound, EqualQuality};
use super::quality::{Metric, Tolerance};
use super::reference::ReferenceFloor;
use super::{RunResult, RunSpec};
use anyhow::Result;

/// An interpolated equal-quality point (between two sweep points): named an estimate.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize)]
pub struct Estimate {
    #[serde(serialize_with = "super::quality::optional_threshold")]
    pub threshold: Option<f64>,
    pub rays_per_pixel: f64,
    pub flip_mean: f64,
    #[serde(serialize_with = "super::output::finite_or_string")]
    pub psnr: f64,
    pub fps: f64,
}

/// A decided equal-quality point: a sweep point that clears the row's bounds by more than twice
/// the floor.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize)]
pub struct Decided {
    #[serde(serialize_with = "super::quality::optional_threshold")]
    pub threshold: Option<f64>,
    pub rays_per_pixel: f64,
    /// rays / the baseline's rays.
    pub ray_ratio: f64,
}

/// Renders a bisection may make for one row.
pub const MAX_RENDERS: usize = 4;
/// A bracket [τ_in, τ_out] is narrow enough when τ_out ≤ 1.25 τ_in …
pub const BRACKET_RATIO: f64 = 1.25;
/// … or τ_out − τ_in ≤ 0.0005 (a bracket that starts at τ = 0).
pub const BRACKET_WIDTH: f64 = 5e-4;

/// Renders one configuration: `timed` measures it like a sweep point (fps), else one frame for
/// its rays and its error.
pub type Probe<'a> = dyn FnMut(&RunSpec, bool) -> Result<RunResult> + 'a;

/// The equal-quality rows of every configuration of a sweep (fixed methods and curves) against
/// each baseline × [`Tolerance::all`], every met row confirmed by renders, and each marked where
/// the reference's floor cannot decide it.
pub fn confirmed_rows(
    runs: &[RunResult],
    floor: Option<&ReferenceFloor>,
    probe: &mut Probe,
) -> Result<Vec<EqualQuality>> {
    let mut renders = Renders { probe, done: Vec::new() };
    let mut out = Vec::new();
    for (base_label, base) in baselines(runs) {
        for (label, idx) in groups(runs) {
            let curve: Vec<&RunResult> = idx.iter().map(|&i| &runs[i]).collect();
            for tol in Tolerance::all() {
                let row = equal_quality(&label, &curve, base, &base_label, tol);
                out.push(confirm(row, &curve, base, &bounds(base, tol), floor, &mut renders)?);
            }
        }
    }
    Ok(out)
}

/// The probe with the renders made so far (rows of one curve share their brackets' renders).
struct Renders<'p, 'a> {
    probe: &'p mut Probe<'a>,
    done: Vec<(bool, RunResult)>,
}

impl Renders<'_, '_> {
    fn get(&mut self, spec: &RunSpec, timed: bool) -> Result<RunResult> {
        if let Some((_, r)) = self.done.iter().find(|(t, r)| (*t || !timed) && r.spec == *spec) {
            return Ok(r.clone());
        }
        let r = (self.probe)(spec, timed)?;
        self.done.push((timed, r.clone()));
        Ok(r)
    }
}

fn confirm(
    mut row: EqualQuality,
    curve: &[&RunResult],
    base: &RunResult,
    bounds: &[Bound],
    floor: Option<&ReferenceFloor>,
    renders: &mut Renders,
) -> Result<EqualQuality> {
    let holds = |r: &RunResult| holds_all(bounds, r);
    let first_out = first_failing(curve, bounds);
    if !row.met {
        row.within_reference_floor = floor.is_some_and(|f| undecided(f, bounds, base, curve, false));
        return Ok(row);
    }
    row.decided = floor.and_then(|f| cheapest_clearing(f, bounds, base, curve));
    let inside = curve[first_out - 1];
    // Reuse across frames needs a sequence: one frame would have no history (the temporal
    // bench compares sequences, not crossings); its interpolated row stays an estimate.
    if !row.confirmed && inside.spec.temporal {
        return Ok(row);
    }
    let mut point = inside.clone();
    if !row.confirmed {
        row.estimate = Some(Estimate {
            threshold: row.threshold,
            rays_per_pixel: row.rays_per_pixel.unwrap_or(f64::NAN),
            flip_mean: row.flip_mean.unwrap_or(f64::NAN),
            psnr: row.psnr.unwrap_or(f64::NAN),
            fps: row.fps.unwrap_or(f64::NAN),
        });
        let (mut t_in, mut t_out) = (inside.spec.threshold(), curve[first_out].spec.threshold());
        for _ in 0..MAX_RENDERS {
            let Some(mid) = midpoint(t_in, t_out) else { break };
            let spec = inside.spec.at_threshold(mid);
            let run = renders.get(&spec, false)?;
            if holds(&run) {
                (t_in, point) = (mid, run);
            } else {
                t_out = mid;
            }
        }
        row.bracket = Some([f64::from(t_in), f64::from(t_out)]);
        if point.spec != inside.spec {
            // Timed like a sweep point; the same image (deterministic), so the bound still holds —
            // checked all the same, the sweep point inside it is the fallback.
            let timed = renders.get(&point.spec, true)?;
            point = if holds(&timed) { timed } else { inside.clone() };
        }
    } else if let Some(out) = curve.get(first_out).filter(|o| o.spec.threshold().is_finite()) {
        row.bracket = Some([f64::from(inside.spec.threshold()), f64::from(out.spec.threshold())]);
    }
    fill(&mut row, &point, base);
    row.within_reference_floor = floor.is_some_and(|f| undecided(f, bounds, base, curve, true));
    Ok(row)
}

/// The next τ to render between the last one within the bound and the first beyond it, or None
/// when the bracket is narrow enough (or f32 has nothing between them).
fn midpoint(t_in: f32, t_out: f32) -> Option<f32> {
    let (a, b) = (f64::from(t_in), f64::from(t_out));
    if !(a.is_finite() && b.is_finite()) || b - a <= BRACKET_WIDTH || (a > 0.0 && b <= BRACKET_RATIO * a) {
        return None;
    }
    let mid = if a > 0.0 { (a * b).sqrt() } else { b / 2.0 } as f32;
    (mid > t_in && mid < t_out).then_some(mid)
}

/// A run's τ as a row reports it: none for a fixed method.
fn threshold_of(p: &RunResult) -> Option<f64> {
    p.spec.method().sweeps_threshold().then_some(f64::from(p.spec.threshold()))
}

/// The row's figures from a render.
fn fill(row: &mut EqualQuality, p: &RunResult, base: &RunResult) {
    row.threshold = threshold_of(p);
    row.fps = Some(p.fps);
    row.speedup = Some(p.fps / base.fps);
    row.ray_saving = Some(1.0 - p.rays_per_pixel / base.rays_per_pixel);
    row.ray_ratio = Some(p.rays_per_pixel / base.rays_per_pixel);
    row.rays_per_pixel = Some(p.rays_per_pixel);
    row.flip_mean = Some(p.flip_mean);
    row.psnr = Some(p.psnr);
    row.missed_features = p.missed_features;
    row.confirmed = true;
}

/// Whether `p` holds every bound whatever the reference's error: by more than twice the floor
/// (`side` +1; −1: within it, it may hold), or as the baseline's very image (the same FLIP and
/// PSNR: ssaa against itself, quad's rotated grid at τ = 0 against rgss), whose true error is
/// the baseline's.
fn clears(f: &ReferenceFloor, bounds: &[Bound], base: &RunResult, p: &RunResult, side: f64) -> bool {
    let same_image = p.flip_mean == base.flip_mean && p.psnr == base.psnr;
    (side > 0.0 && same_image)
        || bounds.iter().all(|b| match b.metric {
            Metric::Flip => f.flip_holds(b.error(p), b.target, side),
            Metric::Psnr => f.psnr_holds(b.error(p), b.target, side),
        })
}

/// The cheapest (fewest rays) point of the curve that clears every bound.
fn cheapest_clearing(f: &ReferenceFloor, bounds: &[Bound], base: &RunResult, curve: &[&RunResult]) -> Option<Decided> {
    let p = curve
        .iter()
        .filter(|p| clears(f, bounds, base, p, 1.0))
        .min_by(|a, b| a.rays_per_pixel.total_cmp(&b.rays_per_pixel))?;
    Some(Decided {
        threshold: threshold_of(p),
        rays_per_pixel: p.rays_per_pixel,
        ray_ratio: p.rays_per_pixel / base.rays_per_pixel,
    })
}

/// Whether the row's verdict rests on a gap the reference's floor cannot resolve (the bound and
/// the point are both measured, so the gap must exceed twice the floor). Met: no rendered point
/// of the curve holds every bound by that much (the curve may not reach the baseline at all).
/// Not met: some point holds every bound within it (it may).
/// The τ of a met crossing is uncertain by construction (there the error equals the bound); the
/// flag says whether reaching the baseline is ([`Decided`] gives a point that surely does).
fn undecided(f: &ReferenceFloor, bounds: &[Bound], base: &RunResult, curve: &[&RunResult], met: bool) -> bool {
    let side = if met { 1.0 } else { -1.0 };
    curve.iter().any(|p| clears(f, bounds, base, p, side)) != met
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::bench::quality::tests::run;
    use crate::bench::quality::Criterion;
    use crate::sampling::Method;

    /// A model of a tri curve: FLIP = 0.004 + 0.02·τ, rays = 25 − 80·τ (τ ≤ 0.2).
    fn model(spec: &RunSpec) -> RunResult {
        let t = f64::from(spec.threshold()).min(0.3);
        run(spec.method(), spec.threshold(), 1.0 + 10.0 * t, 25.0 - 80.0 * t, 0.004 + 0.02 * t, 40.0)
    }

    #[test]
    fn a_crossing_between_sweep_points_is_rendered_and_holds() {
        // ssaa FLIP 0.0050: tri crosses at τ = 0.05 exactly; the sweep has 0.02 and 0.1.
        let mut runs = vec![run(Method::Ssaa, 0.0, 1.0, 16.0, 0.0050, 40.0)];
        runs.extend([0.0f32, 0.02, 0.1, 0.2].map(|t| model(&run(Method::Tri, t, 0.0, 0.0, 0.0, 0.0).spec)));
        let mut calls = Vec::new();
        let mut probe = |s: &RunSpec, timed: bool| {
            calls.push((s.threshold(), timed));
            Ok(model(s))
        };
        let rows = confirmed_rows(&runs, None, &mut probe).unwrap();
        let row = rows
            .iter()
            .find(|r| r.curve.starts_with("tri") && r.metric == Criterion::Flip && r.tolerance == 0.0)
            .unwrap();
        assert!(row.met && row.confirmed, "{row:?}");
        let t = row.threshold.unwrap();
        // The rendered point holds the bound, and is the model's render at that τ.
        assert!(row.flip_mean.unwrap() <= 0.0050 && (0.02..=0.05 + 1e-7).contains(&t), "{row:?}");
        let at_t = model(&runs[1].spec.at_threshold(t as f32));
        assert_eq!(row.rays_per_pixel, Some(at_t.rays_per_pixel));
        // The bracket is narrow or the renders ran out; the estimate (interpolated) is beside it.
        let [a, b] = row.bracket.unwrap();
        assert!(b <= BRACKET_RATIO * a + 1e-9 || calls.iter().filter(|c| !c.1).count() >= MAX_RENDERS);
        assert!((row.estimate.unwrap().threshold.unwrap() - 0.05).abs() < 1e-6);
        // The point reported was timed; the bisection's steps were single frames.
        assert!(calls.contains(&(t as f32, true)), "{calls:?}");
        // Sweep points and fixed methods are renders already: confirmed without new renders.
        let fixed = rows.iter().find(|r| r.curve == "ssaa S=2" && r.metric == Criterion::Flip).unwrap();
        assert!(fixed.confirmed && fixed.estimate.is_none());
    }

    #[test]
    fn a_method_equal_to_the_reference_is_within_the_floor() {
        // ssaa at FLIP 0.0015 and 58 dB (RMSE 0.32), a curve that equals the reference and one
        // point 0.0010 / 52 dB: the baseline is within a floor of FLIP 0.002 and RMSE 0.5, so
        // no point can be shown to reach it, nor shown not to.
        let runs = vec![
            run(Method::Ssaa, 0.0, 1.0, 16.0, 0.0015, 58.0),
            run(Method::Tri, 0.0, 1.0, 16.0, 0.0, f64::INFINITY),
            run(Method::Tri, 0.05, 4.0, 4.0, 0.0010, 52.0),
        ];
        let floor = ReferenceFloor::from_parts(8, 0.002, 0.25, 0.0);
        let mut probe = |s: &RunSpec, _: bool| Ok(model(s));
        let rows = confirmed_rows(&runs, Some(&floor), &mut probe).unwrap();
        let tri: Vec<_> = rows.iter().filter(|r| r.curve.starts_with("tri")).collect();
        assert!(!tri.is_empty() && tri.iter().all(|r| r.met && r.within_reference_floor), "{tri:?}");
        // ssaa against itself is the same image: it reaches itself whatever the floor.
        let own: Vec<_> = rows.iter().filter(|r| r.curve == "ssaa S=2").collect();
        assert!(own.len() == 9 && own.iter().all(|r| r.met && !r.within_reference_floor), "{own:?}");
        // With no floor (a perfect reference) the same rows are decided.
        let rows = confirmed_rows(&runs, None, &mut probe).unwrap();
        assert!(rows.iter().all(|r| !r.within_reference_floor));
    }

    #[test]
    fn a_crossing_is_decided_when_the_curve_clears_the_bound_by_more_than_the_floor() {
        // ssaa FLIP 0.010; tri from 0.004 (τ = 0) to 0.0124 (τ = 0.2) on the model; a floor of
        // 0.001. The crossing itself sits on the bound, but τ = 0 clears it by 0.006, more than
        // twice the floor: decided.
        let mut runs = vec![run(Method::Ssaa, 0.0, 1.0, 16.0, 0.010, 40.0)];
        runs.extend([0.0f32, 0.1, 0.2].map(|t| model(&run(Method::Tri, t, 0.0, 0.0, 0.0, 0.0).spec)));
        let tight = ReferenceFloor::from_parts(8, 0.001, 0.0, 0.0);
        let mut probe = |s: &RunSpec, _: bool| Ok(model(s));
        let rows = confirmed_rows(&runs, Some(&tight), &mut probe).unwrap();
        let flip = |rows: &[EqualQuality]| {
            rows.iter()
                .find(|r| r.curve.starts_with("tri") && r.metric == Criterion::Flip && r.tolerance == 0.0)
                .cloned()
                .unwrap()
        };
        let row = flip(&rows);
        assert!(row.met && !row.within_reference_floor, "{row:?}");
        // The cheapest sweep point clearing FLIP ≤ 0.010 − 0.002: τ = 0.1 (0.006), not 0.2 (0.0084).
        let d = row.decided.unwrap();
        assert_eq!(d.threshold, Some(f64::from(0.1f32)));
        assert!((d.ray_ratio - (25.0 - 80.0 * f64::from(0.1f32)) / 16.0).abs() < 1e-9, "{d:?}");
        // A floor of 0.0035 (twice: 0.007) is wider than the whole margin: undecided.
        let wide = ReferenceFloor::from_parts(8, 0.0035, 0.0, 0.0);
        let row = flip(&confirmed_rows(&runs, Some(&wide), &mut probe).unwrap());
        assert!(row.met && row.within_reference_floor, "{row:?}");
    }
}
