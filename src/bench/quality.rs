//! Equal-quality comparison and the Pareto fronts of the sweep.
//!
//! "Equal quality" to a baseline (ssaa at the bench's S, rgss) is asked three ways: on FLIP
//! alone (a relative tolerance: 5 % more FLIP), on PSNR alone (a tolerance in dB: 0.1 dB less),
//! and on both at once (`joint`). Only the joint rows say "this is as good as the baseline": a
//! point that matches one metric can be far off on the other (τ = ∞ on the Cornell box has
//! ssaa's PSNR within 5 % of its decibels but twice its FLIP).

use super::RunResult;
use crate::sampling::Method;

/// Which error a plot or a target is about.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Metric {
    Flip,
    Psnr,
}

/// What an equal-quality row asks for (its `metric` field): FLIP alone, PSNR alone, or both.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Criterion {
    Flip,
    Psnr,
    Joint,
}

/// How far from the baseline a point may be and still count as equal: FLIP at most
/// (1 + `flip`) × the baseline's, PSNR at least the baseline's − `psnr_db` dB. `None`: that metric
/// is not checked.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Tolerance {
    pub flip: Option<f64>,
    pub psnr_db: Option<f64>,
}

/// Relative FLIP tolerances of the bench: exact, +5 %, +10 %.
pub const FLIP_TOLERANCES: [f64; 3] = [0.0, 0.05, 0.10];
/// PSNR tolerances of the bench, in dB: exact, −0.1 dB, −0.5 dB.
pub const PSNR_DB_TOLERANCES: [f64; 3] = [0.0, 0.1, 0.5];

impl Tolerance {
    pub fn flip(relative: f64) -> Tolerance {
        Tolerance { flip: Some(relative), psnr_db: None }
    }

    pub fn psnr_db(db: f64) -> Tolerance {
        Tolerance { flip: None, psnr_db: Some(db) }
    }

    pub fn joint(relative: f64, db: f64) -> Tolerance {
        Tolerance { flip: Some(relative), psnr_db: Some(db) }
    }

    pub fn criterion(&self) -> Criterion {
        match (self.flip, self.psnr_db) {
            (Some(_), Some(_)) => Criterion::Joint,
            (None, Some(_)) => Criterion::Psnr,
            _ => Criterion::Flip,
        }
    }

    /// The bench's nine: FLIP 0/5/10 %, PSNR 0/0.1/0.5 dB, and joint (0 %, 0 dB), (5 %, 0.1 dB),
    /// (10 %, 0.5 dB).
    pub fn all() -> Vec<Tolerance> {
        let flip = FLIP_TOLERANCES.map(Tolerance::flip);
        let psnr = PSNR_DB_TOLERANCES.map(Tolerance::psnr_db);
        let joint = std::array::from_fn::<_, 3, _>(|k| Tolerance::joint(FLIP_TOLERANCES[k], PSNR_DB_TOLERANCES[k]));
        flip.into_iter().chain(psnr).chain(joint).collect()
    }
}

/// The cheapest point of one curve whose error is within a tolerance of a baseline's (an entry of
/// `equal_quality` in results.json; the summary's rows hold the same fields).
#[derive(Clone, Debug, serde::Serialize)]
pub struct EqualQuality {
    pub curve: String,
    /// `flip`, `psnr`, or `joint` (both within their tolerances at once).
    pub metric: Criterion,
    /// `flip` and `joint` rows: the allowed relative FLIP increase (0, 0.05, 0.10); `psnr` rows:
    /// the allowed PSNR loss in dB (0, 0.1, 0.5). The unit is `tolerance_unit`.
    pub tolerance: f64,
    /// `relative` (FLIP, and the FLIP half of joint rows) or `db` (PSNR rows).
    pub tolerance_unit: &'static str,
    /// The PSNR loss allowed, in dB (`psnr` and `joint` rows; null on `flip` rows).
    pub psnr_db_tolerance: Option<f64>,
    /// True on `joint` rows.
    pub joint: bool,
    /// The run label compared against: `ssaa S=<S>` or `rgss`.
    pub baseline: String,
    pub baseline_flip_mean: f64,
    #[serde(serialize_with = "super::output::finite_or_string")]
    pub baseline_psnr: f64,
    /// True where a point of the curve is within the tolerance.
    pub met: bool,
    /// τ where the curve's error crosses the target: in the bench's rows, the τ of the last render
    /// within the bound (`confirm.rs`); as [`equal_quality`] alone computes it, linearly
    /// interpolated between the two sweep points that bracket it (then `confirmed` is false).
    /// None: no point of the sweep is good enough (or a fixed method, which has no τ). JSON: a
    /// number, "inf", or null.
    #[serde(serialize_with = "optional_threshold")]
    pub threshold: Option<f64>,
    /// True when even the largest τ of the sweep is within the target.
    pub at_sweep_end: bool,
    pub fps: Option<f64>,
    /// fps at that point / the baseline's fps.
    pub speedup: Option<f64>,
    /// 1 − rays / the baseline's rays.
    pub ray_saving: Option<f64>,
    /// rays / the baseline's rays (= 1 − ray_saving).
    pub ray_ratio: Option<f64>,
    /// The curve at that point (a render's, or interpolated like fps where not confirmed): rays
    /// per pixel, FLIP mean, PSNR, missed features.
    pub rays_per_pixel: Option<f64>,
    pub flip_mean: Option<f64>,
    #[serde(serialize_with = "optional_number")]
    pub psnr: Option<f64>,
    pub missed_features: Option<f64>,
    /// True when the figures above (τ, rays, FLIP, PSNR, fps) are those of a render at that τ
    /// (`confirm.rs`: a sweep point, a fixed method, or a render found by bisection); false when
    /// the row is not met (no point) or was not confirmed (`estimate` only).
    pub confirmed: bool,
    /// The figures linearly interpolated between the two sweep points that bracket the crossing:
    /// an estimate of a render that never ran (null where the point is a sweep point).
    pub estimate: Option<super::confirm::Estimate>,
    /// Confirmed crossings: the τ of the last render within the bound and of the first render
    /// beyond it (null at the sweep's end or for fixed methods).
    pub bracket: Option<[f64; 2]>,
    /// Whether the baseline is reached rests on a gap smaller than twice the reference's own error
    /// (`reference_floor`): met, but no rendered point of the curve clears every bound by that
    /// much; or not met, but some point is within it of holding them (`confirm.rs`). Such a row is
    /// no evidence either way and never counts as a win.
    pub within_reference_floor: bool,
    /// The cheapest rendered sweep point that holds every bound by more than twice the
    /// reference's floor (or is the baseline's very image): a reach that holds whatever the
    /// reference's own error. Null when none does, or without a floor.
    pub decided: Option<super::confirm::Decided>,
}

/// PSNR as a comparable number: ∞ (identical images) stands as a very high finite PSNR.
fn psnr_of(r: &RunResult) -> f64 {
    r.psnr.min(1e3)
}

/// One bound a point must meet.
#[derive(Clone, Copy)]
pub(crate) struct Bound {
    pub metric: Metric,
    pub target: f64,
}

impl Bound {
    pub(crate) fn error(&self, r: &RunResult) -> f64 {
        match self.metric {
            Metric::Flip => r.flip_mean,
            Metric::Psnr => psnr_of(r),
        }
    }

    pub(crate) fn holds(&self, r: &RunResult) -> bool {
        match self.metric {
            Metric::Flip => r.flip_mean <= self.target,
            Metric::Psnr => psnr_of(r) >= self.target,
        }
    }

    /// Where between `good` (holds) and `bad` the error crosses the target, in [0, 1]; 1 when
    /// `bad` holds too.
    fn crossing(&self, good: &RunResult, bad: &RunResult) -> f64 {
        if self.holds(bad) {
            return 1.0;
        }
        let (eg, eb) = (self.error(good), self.error(bad));
        if (eb - eg).abs() > 0.0 {
            ((self.target - eg) / (eb - eg)).clamp(0.0, 1.0)
        } else {
            0.0
        }
    }
}

pub(crate) fn bounds(baseline: &RunResult, tol: Tolerance) -> Vec<Bound> {
    let mut out = Vec::new();
    if let Some(t) = tol.flip {
        out.push(Bound { metric: Metric::Flip, target: baseline.flip_mean * (1.0 + t) });
    }
    if let Some(db) = tol.psnr_db {
        out.push(Bound { metric: Metric::Psnr, target: psnr_of(baseline) - db });
    }
    out
}

/// Equal-quality point of `curve` (one configuration's runs sorted by τ ascending, or a fixed
/// method's single run) against `baseline`, named `baseline_label`.
pub fn equal_quality(
    name: &str,
    curve: &[&RunResult],
    baseline: &RunResult,
    baseline_label: &str,
    tol: Tolerance,
) -> EqualQuality {
    let criterion = tol.criterion();
    let (tolerance, unit) = match criterion {
        Criterion::Psnr => (tol.psnr_db.unwrap_or(0.0), "db"),
        _ => (tol.flip.unwrap_or(0.0), "relative"),
    };
    let none = EqualQuality {
        curve: name.to_string(),
        metric: criterion,
        tolerance,
        tolerance_unit: unit,
        psnr_db_tolerance: tol.psnr_db,
        joint: criterion == Criterion::Joint,
        baseline: baseline_label.to_string(),
        baseline_flip_mean: baseline.flip_mean,
        baseline_psnr: baseline.psnr,
        met: false,
        threshold: None,
        at_sweep_end: false,
        fps: None,
        speedup: None,
        ray_saving: None,
        ray_ratio: None,
        rays_per_pixel: None,
        flip_mean: None,
        psnr: None,
        missed_features: None,
        confirmed: false,
        estimate: None,
        bracket: None,
        within_reference_floor: false,
        decided: None,
    };
    let bounds = bounds(baseline, tol);
    let lo = first_failing(curve, &bounds);
    if lo == 0 {
        return none;
    }
    let good = curve[lo - 1];
    // Between the last good point and the first bad one, the first bound to fail decides.
    let (w, bad, at_end) = match curve.get(lo) {
        Some(bad) if bad.spec.threshold().is_finite() && good.spec.threshold().is_finite() => {
            (bounds.iter().map(|b| b.crossing(good, bad)).fold(1.0, f64::min), *bad, false)
        }
        Some(_) => (0.0, good, false),
        None => (0.0, good, true),
    };
    let lerp = |a: f64, b: f64| a + w * (b - a);
    let rays = lerp(good.rays_per_pixel, bad.rays_per_pixel);
    let fps = lerp(good.fps, bad.fps);
    let fixed = !good.spec.method().sweeps_threshold();
    EqualQuality {
        met: true,
        threshold: (!fixed).then(|| lerp(f64::from(good.spec.threshold()), f64::from(bad.spec.threshold()))),
        at_sweep_end: at_end && !fixed,
        fps: Some(fps),
        speedup: Some(fps / baseline.fps),
        ray_saving: Some(1.0 - rays / baseline.rays_per_pixel),
        ray_ratio: Some(rays / baseline.rays_per_pixel),
        rays_per_pixel: Some(rays),
        flip_mean: Some(lerp(good.flip_mean, bad.flip_mean)),
        psnr: Some(if w == 0.0 { good.psnr } else { lerp(psnr_of(good), psnr_of(bad)) }),
        missed_features: match (good.missed_features, bad.missed_features) {
            (Some(a), Some(b)) => Some(lerp(a, b)),
            _ => None,
        },
        // A sweep point (or a fixed method) is a render; between two points it is an estimate.
        confirmed: w == 0.0,
        ..none
    }
}

/// Whether `r` holds every bound.
pub(crate) fn holds_all(bounds: &[Bound], r: &RunResult) -> bool {
    bounds.iter().all(|b| b.holds(r))
}

/// Index of the first point of a τ-sorted curve that breaks a bound (bisection, assuming error
/// grows with τ); `curve.len()` when none does.
pub(crate) fn first_failing(curve: &[&RunResult], bounds: &[Bound]) -> usize {
    let (mut lo, mut hi) = (0usize, curve.len());
    while lo < hi {
        let mid = (lo + hi) / 2;
        if holds_all(bounds, curve[mid]) {
            lo = mid + 1;
        } else {
            hi = mid;
        }
    }
    lo
}

/// The baselines of a sweep: (label, run) of ssaa (the bench's S) and rgss, where present.
pub fn baselines(runs: &[RunResult]) -> Vec<(String, &RunResult)> {
    [Method::Ssaa, Method::Rgss]
        .into_iter()
        .filter_map(|m| runs.iter().find(|r| r.spec.method() == m))
        .map(|r| (r.spec.label(), r))
        .collect()
}

/// The interpolated rows of every adaptive curve, for each baseline (ssaa at the bench's S
/// first, then rgss) and each of [`Tolerance::all`]: results.json's `equal_quality` before
/// confirmation (tests build reports from it).
#[cfg(test)]
pub fn equal_quality_rows(runs: &[RunResult]) -> Vec<EqualQuality> {
    let mut rows = Vec::new();
    for (base_label, base) in baselines(runs) {
        for (label, curve) in curves(runs) {
            for tol in Tolerance::all() {
                rows.push(equal_quality(&label, &curve, base, &base_label, tol));
            }
        }
    }
    rows
}

/// results.json's `equal_quality` out of every configuration's rows: those of the adaptive
/// curves, in their order (baseline, curve, tolerance).
pub fn adaptive_rows(runs: &[RunResult], all: &[EqualQuality]) -> Vec<EqualQuality> {
    let labels: Vec<String> = curves(runs).into_iter().map(|(l, _)| l).collect();
    all.iter().filter(|e| labels.contains(&e.curve)).cloned().collect()
}

/// Indices of the runs that no other run beats on both `cost` and FLIP (lower is better on
/// both; a run equal on both is not beaten).
pub fn pareto_front_by(runs: &[RunResult], cost: impl Fn(&RunResult) -> f64) -> Vec<usize> {
    (0..runs.len())
        .filter(|&i| {
            let a = &runs[i];
            !runs.iter().any(|b| {
                cost(b) <= cost(a) && b.flip_mean <= a.flip_mean && (cost(b) < cost(a) || b.flip_mean < a.flip_mean)
            })
        })
        .collect()
}

/// Indices of the runs no other run beats on both frame time and FLIP.
pub fn pareto_front(runs: &[RunResult]) -> Vec<usize> {
    pareto_front_by(runs, |r| r.frame_ms)
}

/// Indices of the runs no other run beats on both rays per pixel and FLIP (rays are stable
/// where time is noisy).
pub fn pareto_front_rays(runs: &[RunResult]) -> Vec<usize> {
    pareto_front_by(runs, |r| r.rays_per_pixel)
}

/// Every configuration of a sweep by label, in order of first appearance: a fixed method's
/// single run, or an adaptive curve's runs sorted by τ (indices into `runs`).
pub fn groups(runs: &[RunResult]) -> Vec<(String, Vec<usize>)> {
    let mut out: Vec<(String, Vec<usize>)> = Vec::new();
    for (i, r) in runs.iter().enumerate() {
        let label = r.spec.label();
        match out.iter_mut().find(|(l, _)| *l == label) {
            Some((_, v)) => v.push(i),
            None => out.push((label, vec![i])),
        }
    }
    for (_, v) in &mut out {
        v.sort_by(|&a, &b| runs[a].spec.threshold().total_cmp(&runs[b].spec.threshold()));
    }
    out
}

/// The adaptive curves of a sweep: (label, runs sorted by τ).
pub fn curves(runs: &[RunResult]) -> Vec<(String, Vec<&RunResult>)> {
    groups(runs)
        .into_iter()
        .filter(|(_, v)| runs[v[0]].spec.method().sweeps_threshold())
        .map(|(label, v)| (label, v.into_iter().map(|i| &runs[i]).collect()))
        .collect()
}

/// τ may be ∞ (the sweep's last point): JSON has no infinity, so it is written as "inf".
pub(crate) fn optional_threshold<S: serde::Serializer>(v: &Option<f64>, s: S) -> Result<S::Ok, S::Error> {
    optional_number(v, s)
}

fn optional_number<S: serde::Serializer>(v: &Option<f64>, s: S) -> Result<S::Ok, S::Error> {
    match v {
        Some(t) => super::output::finite_or_string(t, s),
        None => s.serialize_none(),
    }
}

#[cfg(test)]
pub(crate) mod tests {
    use super::*;
    use crate::bench::timing::{Spread, Timing};
    use crate::bench::RunSpec;
    use crate::sampling::SamplingParams;

    /// `method` at S = 2, L = 3, `threshold` its τ or mask threshold, the rest the defaults.
    pub(crate) fn spec(method: Method, threshold: f32) -> RunSpec {
        let p = SamplingParams { method, threshold, mask_threshold: threshold, ..SamplingParams::default() };
        RunSpec(p.settings().expect("a valid test configuration"))
    }

    /// A run with the given measurements (frame time from fps).
    pub(crate) fn run(method: Method, threshold: f32, fps: f64, rays: f64, flip: f64, psnr: f64) -> RunResult {
        let ms = 1000.0 / fps;
        let spread = Spread { median: ms, min: ms, max: ms };
        RunResult {
            spec: spec(method, threshold),
            fps,
            frame_ms: ms,
            frame_ms_min: ms,
            frame_ms_max: ms,
            gpu_ms: ms,
            trace_ms: ms,
            non_trace_share: 0.0,
            rays_per_pixel: rays,
            samples_per_pixel: rays,
            flip_mean: flip,
            psnr,
            flip_over_0_1: 0.0,
            missed_features: None,
            level_bytes: 0,
            timing: Timing {
                frames: 1,
                frame_ms: spread,
                gpu_ms: spread,
                trace_ms: spread,
                passes: Default::default(),
            },
            within_reference_floor: false,
        }
    }

    /// The Cornell box sweep of the default bench (docs/PERFORMANCE.md, 2026-12-13): ssaa S = 2,
    /// rgss, and tri support L = 3 over τ (measured on the lattice; built with today's defaults,
    /// so labelled rgss and cover).
    pub(crate) fn cornell_sweep() -> Vec<RunResult> {
        vec![
            run(Method::Classic, 0.0, 3.10, 6.281, 0.0086, 33.91),
            run(Method::Ssaa, 0.0, 0.89, 25.08, 0.0051, 34.96),
            run(Method::Rgss, 0.0, 1.00, 25.09, 0.0030, 45.60),
            run(Method::Tri, 0.0, 1.05, 25.09, 0.0041, 35.18),
            run(Method::Tri, 0.005, 3.85, 3.88, 0.0045, 35.18),
            run(Method::Tri, 0.02, 4.82, 3.33, 0.0048, 35.18),
            run(Method::Tri, 0.05, 5.42, 2.65, 0.0054, 35.16),
            run(Method::Tri, 0.2, 5.71, 1.91, 0.0077, 34.95),
            run(Method::Tri, f32::INFINITY, 4.68, 1.57, 0.0114, 33.22),
        ]
    }

    fn row<'a>(rows: &'a [EqualQuality], base: &str, metric: Criterion, tol: f64) -> &'a EqualQuality {
        rows.iter()
            .find(|r| r.baseline == base && r.metric == metric && r.tolerance == tol)
            .unwrap_or_else(|| panic!("no row {base} {metric:?} {tol}"))
    }

    #[test]
    fn tau_inf_with_twice_the_flip_and_1_75_db_less_is_not_equal_quality() {
        // The case the baselines were added for: level 0 interpolated up, twice the baseline's FLIP and 1.75 dB
        // less PSNR (35 dB baseline). "PSNR within 5 %" used to accept it (1.75 dB = 5 % of 35).
        let ssaa = run(Method::Ssaa, 0.0, 1.0, 25.0, 0.005, 35.0);
        let inf = run(Method::Tri, f32::INFINITY, 5.0, 1.6, 0.010, 33.25);
        let curve = [&inf];
        for tol in Tolerance::all() {
            let e = equal_quality("tri", &curve, &ssaa, "ssaa S=2", tol);
            assert!(!e.met && e.threshold.is_none() && e.speedup.is_none(), "{tol:?} counted τ=∞ as equal: {e:?}");
        }
        // On FLIP it fails however it is asked; on PSNR the old relative 5 % would have held.
        assert!(inf.psnr >= ssaa.psnr * (1.0 - 0.05));
        // Even the loosest joint tolerance wants 0.5 dB, not 1.75.
        let loose = equal_quality("tri", &curve, &ssaa, "ssaa S=2", Tolerance::joint(1.5, 0.5));
        assert!(!loose.met, "FLIP within 150 % but PSNR 1.75 dB down is not equal: {loose:?}");
    }

    #[test]
    fn joint_point_is_the_first_bound_to_fail() {
        // FLIP alone allows τ up to 0.1; PSNR alone (0.1 dB) only to 0.05: joint = PSNR's.
        let ssaa = run(Method::Ssaa, 0.0, 1.0, 20.0, 0.010, 30.0);
        let a = run(Method::Tri, 0.0, 1.0, 20.0, 0.008, 30.2);
        let b = run(Method::Tri, 0.05, 4.0, 4.0, 0.009, 29.9);
        let c = run(Method::Tri, 0.2, 6.0, 2.0, 0.011, 29.0);
        let curve = [&a, &b, &c];
        let flip = equal_quality("tri", &curve, &ssaa, "ssaa S=2", Tolerance::flip(0.0));
        let psnr = equal_quality("tri", &curve, &ssaa, "ssaa S=2", Tolerance::psnr_db(0.1));
        let joint = equal_quality("tri", &curve, &ssaa, "ssaa S=2", Tolerance::joint(0.0, 0.1));
        // FLIP crosses 0.010 halfway from b (0.009) to c (0.011): τ = 0.125.
        // (τ is f32 in the sweep: 1e-7.)
        assert!((flip.threshold.unwrap() - 0.125).abs() < 1e-7, "{flip:?}");
        // ... where PSNR is 29.45 dB, 0.55 dB below the baseline: equal FLIP is not equal quality.
        assert!((flip.psnr.unwrap() - 29.45).abs() < 1e-9, "{flip:?}");
        // PSNR crosses 29.9 exactly at b.
        assert!((psnr.threshold.unwrap() - 0.05).abs() < 1e-7, "{psnr:?}");
        assert!((joint.threshold.unwrap() - 0.05).abs() < 1e-7, "{joint:?}");
        assert_eq!(
            (joint.metric, joint.tolerance_unit, joint.psnr_db_tolerance),
            (Criterion::Joint, "relative", Some(0.1))
        );
        assert!(joint.joint && !flip.joint);
        assert!((joint.speedup.unwrap() - 4.0).abs() < 1e-9);
        assert!((joint.ray_ratio.unwrap() - 0.2).abs() < 1e-9 && (joint.ray_saving.unwrap() - 0.8).abs() < 1e-9);
        // At the joint point both metrics hold.
        assert!(joint.flip_mean.unwrap() <= 0.010 && joint.psnr.unwrap() >= 29.9 - 1e-9);
        assert_eq!(psnr.tolerance_unit, "db");
        assert_eq!(psnr.tolerance, 0.1);
    }

    #[test]
    fn cornell_sweep_rows_against_ssaa_and_rgss() {
        let runs = cornell_sweep();
        let rows = equal_quality_rows(&runs);
        // 2 baselines × 1 curve × 9 tolerances.
        assert_eq!(rows.len(), 2 * 9);
        assert!(rows[..9].iter().all(|r| r.baseline == "ssaa S=2") && rows[9..].iter().all(|r| r.baseline == "rgss"));
        // Against ssaa, FLIP exact: between τ 0.02 (0.0048) and 0.05 (0.0054): τ 0.035.
        let f = row(&rows, "ssaa S=2", Criterion::Flip, 0.0);
        assert!((f.threshold.unwrap() - 0.035).abs() < 1e-6, "{f:?}");
        // PSNR in dB: 0.5 dB below 34.96 is 34.46: τ = 0.2 holds (34.95), τ = ∞ (33.22) does
        // not, and τ = ∞ is not interpolated towards.
        let p = row(&rows, "ssaa S=2", Criterion::Psnr, 0.5);
        assert_eq!(p.threshold, Some(f64::from(0.2f32)));
        assert!(!p.at_sweep_end);
        // Joint exact = FLIP exact here (PSNR holds to τ = 0.2).
        let j = row(&rows, "ssaa S=2", Criterion::Joint, 0.0);
        assert_eq!(j.threshold, f.threshold);
        // rgss is far better on both: FLIP 0.0030 and 45.6 dB: tri never gets there.
        for r in rows.iter().filter(|r| r.baseline == "rgss") {
            assert!(!r.met, "{r:?}");
        }
    }

    #[test]
    fn fixed_methods_have_no_threshold() {
        let runs = cornell_sweep();
        let rgss = &runs[2];
        let e = equal_quality("rgss", &[rgss], &runs[1], "ssaa S=2", Tolerance::joint(0.0, 0.0));
        assert!(e.met && e.threshold.is_none() && !e.at_sweep_end);
        assert!((e.speedup.unwrap() - 1.0 / 0.89).abs() < 1e-9);
        let classic = &runs[0];
        let e = equal_quality("classic", &[classic], &runs[1], "ssaa S=2", Tolerance::flip(0.10));
        assert!(!e.met);
    }

    #[test]
    fn json_fields_are_the_contract() {
        let runs = cornell_sweep();
        let v = serde_json::to_value(&equal_quality_rows(&runs)[0]).unwrap();
        for key in [
            "curve",
            "metric",
            "tolerance",
            "threshold",
            "at_sweep_end",
            "fps",
            "speedup",
            "ray_saving",
            "tolerance_unit",
            "psnr_db_tolerance",
            "joint",
            "baseline",
            "met",
            "ray_ratio",
            "rays_per_pixel",
            "flip_mean",
            "psnr",
            "missed_features",
        ] {
            assert!(v.get(key).is_some(), "equal_quality row lacks '{key}': {v}");
        }
        assert_eq!(v["metric"], "flip");
    }

    #[test]
    fn fronts_on_time_and_on_rays() {
        let runs = cornell_sweep();
        let time = pareto_front(&runs);
        let rays = pareto_front_rays(&runs);
        // rgss has the lowest FLIP: on both fronts. τ = ∞ has the fewest rays: on the rays front.
        assert!(time.contains(&2) && rays.contains(&2));
        assert!(rays.contains(&8));
        // τ = 0.2 is the fastest: on the time front; ssaa is beaten by tri τ = 0 on both.
        assert!(time.contains(&7));
        assert!(!time.contains(&1) && !rays.contains(&1));
    }

    #[test]
    fn groups_keep_fixed_methods_and_sort_curves_by_tau() {
        let mut runs = cornell_sweep();
        runs.swap(4, 8);
        let g = groups(&runs);
        assert_eq!(
            g.iter().map(|(l, _)| l.as_str()).collect::<Vec<_>>(),
            ["classic", "ssaa S=2", "rgss", "tri rgss texture cover straddle L=3"]
        );
        let taus: Vec<f32> = g[3].1.iter().map(|&i| runs[i].spec.threshold()).collect();
        assert!(taus.windows(2).all(|w| w[0] <= w[1]), "{taus:?}");
        assert_eq!(curves(&runs).len(), 1);
    }
}
