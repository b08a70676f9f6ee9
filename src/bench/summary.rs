//! The suite's summary (`summary.json`, `summary.csv`, the printed table): for each scene and
//! configuration (a fixed method, or an adaptive curve over τ), equal quality against ssaa at the
//! bench's S and against rgss — on FLIP, on PSNR and on both at once — as fps and ray ratios;
//! whether it reaches the scene's Pareto fronts (frame time vs FLIP, rays per pixel vs FLIP);
//! and each run's measurements with its missed-features share.

use super::output::finite_or_string;
use super::quality::{self, groups, Criterion, EqualQuality, Tolerance};
use super::reference::ReferenceFloor;
use super::{BenchReport, ReferenceInfo};
use crate::sampling::{Lattice, Method, Rule};
use std::fmt::Write as _;

/// One scene of the suite.
#[derive(Clone, Debug, serde::Serialize)]
pub struct SceneEntry {
    /// The scene's folder under the suite's out dir (`<name>/results.json`, ...).
    pub name: String,
    /// `built-in` or the glTF file it was loaded from.
    pub source: String,
    /// Path of its results.json relative to the out dir.
    pub results: String,
    pub triangles: u64,
    pub reference: ReferenceInfo,
    /// The scene's reference's own error (the same as `reference.floor`).
    pub reference_floor: ReferenceFloor,
    /// Messages the validation layer reported while benchmarking it (0 without `--validate`).
    pub validation_messages: u64,
}

/// One run of one scene (the flat table a plot or a spreadsheet wants).
#[derive(Clone, Debug, serde::Serialize)]
pub struct SummaryRun {
    pub scene: String,
    /// Index into the scene's `runs` in its results.json.
    pub run: usize,
    /// The configuration's label (`classic`, `ssaa S=2`, `rgss`, `tri rgss texture cover straddle L=3`, ...).
    pub curve: String,
    pub method: Method,
    #[serde(serialize_with = "super::output::f32_finite_or_string")]
    pub threshold: f32,
    pub fps: f64,
    pub frame_ms: f64,
    pub rays_per_pixel: f64,
    pub flip_mean: f64,
    #[serde(serialize_with = "finite_or_string")]
    pub psnr: f64,
    pub flip_over_0_1: f64,
    /// Share of the reference's edge pixels whose FLIP exceeds 0.1 (null until the edge mask
    /// exists).
    pub missed_features: Option<f64>,
    /// On the scene's frame-time vs FLIP front.
    pub pareto: bool,
    /// On the scene's rays-per-pixel vs FLIP front.
    pub pareto_rays: bool,
    /// Its FLIP or PSNR is within the scene's reference floor.
    pub within_reference_floor: bool,
}

/// One configuration on one scene.
#[derive(Clone, Debug, serde::Serialize)]
pub struct SummaryMethod {
    pub scene: String,
    pub curve: String,
    pub method: Method,
    pub adaptive: bool,
    /// Indices into the scene's runs, τ ascending.
    pub runs: Vec<usize>,
    /// Some run of it is on the scene's frame-time vs FLIP front.
    pub pareto: bool,
    /// Some run of it is on the scene's rays-per-pixel vs FLIP front.
    pub pareto_rays: bool,
    pub best_flip_mean: f64,
    #[serde(serialize_with = "finite_or_string")]
    pub best_psnr: f64,
    /// Against each baseline (ssaa at the bench's S, then rgss) × the nine tolerances of
    /// [`Tolerance::all`]; the fields of results.json's `equal_quality` rows. Fixed methods have
    /// `threshold` null.
    pub equal_quality: Vec<EqualQuality>,
}

/// The sweep every scene ran.
#[derive(Clone, Debug, serde::Serialize)]
pub struct SuiteSettings {
    pub width: u32,
    pub height: u32,
    pub ss: u32,
    pub bounces: u32,
    pub light_samples: u32,
    pub exposure: f32,
    pub frames: usize,
    pub warmup: usize,
    pub reference_ss: u32,
    #[serde(serialize_with = "super::output::f32s_finite_or_string")]
    pub thresholds: Vec<f32>,
    pub levels: Vec<u32>,
    /// `--levels` held auto (each finest pattern also ran at auto's L for its S).
    pub levels_auto: bool,
    pub rules: Vec<Rule>,
    pub lattice: Lattice,
}

/// summary.json.
#[derive(Clone, Debug, serde::Serialize)]
pub struct Summary {
    #[serde(flatten)]
    pub provenance: super::Provenance,
    pub settings: SuiteSettings,
    pub scenes: Vec<SceneEntry>,
    pub methods: Vec<SummaryMethod>,
    pub runs: Vec<SummaryRun>,
}

/// Builds the summary from each scene's entry and bench report (in suite order; at least one).
pub fn build(scenes: Vec<SceneEntry>, reports: &[BenchReport]) -> Summary {
    let first = &reports[0];
    let b = &first.settings;
    let settings = SuiteSettings {
        width: b.frame.width,
        height: b.frame.height,
        ss: b.ss,
        bounces: b.frame.bounces,
        light_samples: b.frame.light_samples,
        exposure: b.frame.exposure,
        frames: b.frames,
        warmup: b.warmup,
        reference_ss: b.reference_ss,
        thresholds: b.thresholds.clone(),
        levels: b.levels.clone(),
        levels_auto: b.levels_auto,
        rules: b.rules.clone(),
        lattice: b.lattice,
    };
    let mut methods = Vec::new();
    let mut runs = Vec::new();
    for (entry, report) in scenes.iter().zip(reports) {
        let r = &report.runs;
        let (time_front, ray_front) = (quality::pareto_front(r), quality::pareto_front_rays(r));
        for (i, run) in r.iter().enumerate() {
            runs.push(SummaryRun {
                scene: entry.name.clone(),
                run: i,
                curve: run.spec.label(),
                method: run.spec.method(),
                threshold: run.spec.threshold(),
                fps: run.fps,
                frame_ms: run.frame_ms,
                rays_per_pixel: run.rays_per_pixel,
                flip_mean: run.flip_mean,
                psnr: run.psnr,
                flip_over_0_1: run.flip_over_0_1,
                missed_features: run.missed_features,
                pareto: time_front.contains(&i),
                pareto_rays: ray_front.contains(&i),
                within_reference_floor: run.within_reference_floor,
            });
        }
        for (label, idx) in groups(r) {
            let curve: Vec<_> = idx.iter().map(|&i| &r[i]).collect();
            // The bench's rows, confirmed by renders: the summary renders nothing of its own.
            let eq: Vec<EqualQuality> = report.all_quality.iter().filter(|e| e.curve == label).cloned().collect();
            methods.push(SummaryMethod {
                scene: entry.name.clone(),
                curve: label,
                method: curve[0].spec.method(),
                adaptive: curve[0].spec.method().sweeps_threshold(),
                pareto: idx.iter().any(|i| time_front.contains(i)),
                pareto_rays: idx.iter().any(|i| ray_front.contains(i)),
                best_flip_mean: curve.iter().map(|c| c.flip_mean).fold(f64::INFINITY, f64::min),
                best_psnr: curve.iter().map(|c| c.psnr).fold(f64::NEG_INFINITY, f64::max),
                runs: idx,
                equal_quality: eq,
            });
        }
    }
    Summary { provenance: first.provenance.clone(), settings, scenes, methods, runs }
}

/// summary.csv: one row per (scene, curve, baseline, metric, tolerance).
pub fn csv(summary: &Summary) -> String {
    super::csv::write(&super::csv::SummaryRow::all(&summary.methods))
}

/// The equal-quality row of `m` against the baseline labelled `base` for `tol`.
pub fn find<'a>(m: &'a SummaryMethod, base: &str, tol: Tolerance) -> Option<&'a EqualQuality> {
    let criterion = tol.criterion();
    m.equal_quality.iter().find(|e| {
        e.baseline == base
            && e.metric == criterion
            && match criterion {
                Criterion::Flip => Some(e.tolerance) == tol.flip,
                Criterion::Psnr => Some(e.tolerance) == tol.psnr_db,
                Criterion::Joint => Some(e.tolerance) == tol.flip && e.psnr_db_tolerance == tol.psnr_db,
            }
    })
}

/// "5.7× 0.12" (fps ratio, ray ratio), "τ=0.03 5.7× 0.12" with `tau`, or "-" where not met;
/// "≈floor" follows a verdict the reference's floor cannot decide (met or not), "est." one that
/// was interpolated rather than rendered.
fn cell(e: Option<&EqualQuality>, tau: bool) -> String {
    let text = verdict(e, tau);
    match e {
        Some(e) if e.within_reference_floor => format!("{text} ≈floor"),
        Some(e) if e.met && !e.confirmed => format!("{text} est."),
        _ => text,
    }
}

fn verdict(e: Option<&EqualQuality>, tau: bool) -> String {
    match e {
        Some(e) if e.met => {
            let t = match (tau, e.threshold) {
                (true, Some(t)) if t.is_finite() && t < 0.01 => format!("τ={t:.4} "),
                (true, Some(t)) if t.is_finite() => format!("τ={t:.3} "),
                (true, Some(_)) => "τ=inf ".to_string(),
                _ => String::new(),
            };
            format!("{t}{:.2}× {:.2}", e.speedup.unwrap_or(f64::NAN), e.ray_ratio.unwrap_or(f64::NAN))
        }
        _ => "-".to_string(),
    }
}

/// The printed (and README) table at one tolerance: for each scene and configuration, its Pareto
/// membership (T: time front, R: rays front), best FLIP, missed features, and against ssaa and
/// rgss the fps ratio and ray ratio at equal FLIP, at equal PSNR and at both at once.
pub fn table(summary: &Summary, flip_tol: f64, psnr_db_tol: f64, markdown: bool) -> String {
    let bases: Vec<String> = {
        let mut v: Vec<String> = Vec::new();
        for m in &summary.methods {
            for e in &m.equal_quality {
                if !v.contains(&e.baseline) {
                    v.push(e.baseline.clone());
                }
            }
        }
        v
    };
    let mut header = vec!["scene".to_string(), "method".into(), "front".into(), "best FLIP".into(), "missed".into()];
    for b in &bases {
        for what in ["=FLIP", "=PSNR", "both"] {
            header.push(format!("{what} {b}"));
        }
    }
    let mut rows = vec![header];
    for m in &summary.methods {
        let front = format!("{}{}", if m.pareto { "T" } else { "" }, if m.pareto_rays { "R" } else { "" });
        let missed: Vec<f64> = summary
            .runs
            .iter()
            .filter(|r| r.scene == m.scene && m.runs.contains(&r.run))
            .filter_map(|r| r.missed_features)
            .collect();
        let missed = if missed.is_empty() {
            "n/a".to_string()
        } else {
            let (lo, hi) = missed.iter().fold((f64::INFINITY, 0.0f64), |(a, b), &v| (a.min(v), b.max(v)));
            if (hi - lo).abs() < 5e-4 {
                format!("{:.1}%", 100.0 * lo)
            } else {
                format!("{:.1}–{:.1}%", 100.0 * lo, 100.0 * hi)
            }
        };
        let mut row = vec![m.scene.clone(), m.curve.clone(), front, format!("{:.4}", m.best_flip_mean), missed];
        for b in &bases {
            row.push(cell(find(m, b, Tolerance::flip(flip_tol)), m.adaptive));
            row.push(cell(find(m, b, Tolerance::psnr_db(psnr_db_tol)), m.adaptive));
            row.push(cell(find(m, b, Tolerance::joint(flip_tol, psnr_db_tol)), m.adaptive));
        }
        rows.push(row);
    }
    let mut out = String::new();
    if markdown {
        for (k, row) in rows.iter().enumerate() {
            let _ = writeln!(out, "| {} |", row.join(" | "));
            if k == 0 {
                let _ = writeln!(out, "|{}", "---|".repeat(row.len()));
            }
        }
    } else {
        let widths: Vec<usize> =
            (0..rows[0].len()).map(|c| rows.iter().map(|r| r[c].chars().count()).max().unwrap_or(0)).collect();
        for row in &rows {
            let cells: Vec<String> = row.iter().zip(&widths).map(|(c, w)| format!("{c:<w$}")).collect();
            let _ = writeln!(out, "{}", cells.join("  ").trim_end());
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::bench::quality::tests::cornell_sweep;
    use crate::bench::{BenchSettings, RunResult};
    use crate::render::RenderSettings;

    fn report(runs: Vec<RunResult>) -> BenchReport {
        BenchReport {
            provenance: crate::bench::Provenance {
                device: "dev".into(),
                driver: "drv".into(),
                vulkan_version: "1.3".into(),
                backend: "bvh".into(),
                backend_reason: "requested".into(),
                version: "0".into(),
                git_revision: "x".into(),
            },
            scene: "cornell".into(),
            settings: BenchSettings {
                frame: RenderSettings::default(),
                frames: 2,
                warmup: 1,
                reference_ss: 8,
                ss: 2,
                thresholds: vec![0.0, f32::INFINITY],
                levels: vec![3],
                levels_auto: false,
                rules: vec![Rule::Support],
                lattice: Lattice::Nested,
                finests: vec![crate::sampling::Finest::Lattice],
                metrics: vec![crate::sampling::Metric::Colour],
                coverages: vec![crate::sampling::Coverage::Off],
                baselines: crate::bench::Baselines::NONE,
                exposure_given: false,
                out_dir: "out".into(),
                cache_dir: "cache".into(),
            },
            reference: info(),
            reference_floor: floor(),
            pareto_front: quality::pareto_front(&runs),
            pareto_front_rays: quality::pareto_front_rays(&runs),
            equal_quality: quality::equal_quality_rows(&runs),
            all_quality: all_rows(&runs),
            runs,
        }
    }

    fn floor() -> ReferenceFloor {
        ReferenceFloor::from_parts(8, 0.0005, 0.01, 0.0)
    }

    fn info() -> ReferenceInfo {
        ReferenceInfo { method: "sheared".into(), ss: 8, cached: false, render_ms: 1.0, floor: floor() }
    }

    /// Every configuration's rows as the bench makes them; the probe renders the sweep's own
    /// points only (a linear model between them stands in for the renderer).
    fn all_rows(runs: &[RunResult]) -> Vec<EqualQuality> {
        let mut probe = |s: &crate::bench::RunSpec, _: bool| {
            let curve: Vec<&RunResult> = runs.iter().filter(|r| r.spec.label() == s.label()).collect();
            let i = curve.iter().position(|r| r.spec.threshold() > s.threshold()).unwrap_or(curve.len() - 1).max(1);
            let (a, b) = (curve[i - 1], curve[i]);
            let w = f64::from((s.threshold() - a.spec.threshold()) / (b.spec.threshold() - a.spec.threshold()));
            let mix = |x: f64, y: f64| x + w * (y - x);
            let mut r = a.clone();
            r.spec = s.clone();
            (r.rays_per_pixel, r.flip_mean, r.psnr) =
                (mix(a.rays_per_pixel, b.rays_per_pixel), mix(a.flip_mean, b.flip_mean), mix(a.psnr, b.psnr));
            Ok(r)
        };
        crate::bench::confirm::confirmed_rows(runs, Some(&floor()), &mut probe).unwrap()
    }

    fn entry(name: &str) -> SceneEntry {
        SceneEntry {
            name: name.into(),
            source: "built-in".into(),
            results: format!("{name}/results.json"),
            triangles: 32,
            reference: info(),
            reference_floor: floor(),
            validation_messages: 0,
        }
    }

    #[test]
    fn summary_has_every_method_of_every_scene() {
        let reports = [report(cornell_sweep()), report(cornell_sweep())];
        let s = build(vec![entry("a"), entry("b")], &reports);
        // classic, ssaa, rgss, tri: four configurations a scene.
        assert_eq!(s.methods.len(), 8);
        assert_eq!(s.runs.len(), 18);
        let tri =
            s.methods.iter().find(|m| m.scene == "b" && m.curve == "tri rgss texture cover straddle L=3").unwrap();
        assert!(tri.adaptive && tri.pareto && tri.pareto_rays);
        assert_eq!(tri.equal_quality.len(), 2 * 9);
        let ssaa = s.methods.iter().find(|m| m.curve == "ssaa S=2").unwrap();
        assert!(!ssaa.pareto && !ssaa.pareto_rays, "tri τ=0 beats ssaa on both");
        // ssaa against itself: equal, ratio 1, no τ.
        let own = find(ssaa, "ssaa S=2", Tolerance::joint(0.0, 0.0)).unwrap();
        assert!(own.met && own.threshold.is_none() && (own.speedup.unwrap() - 1.0).abs() < 1e-12);
        // rgss is better than ssaa on both metrics: met, at 1.12× the fps.
        let rgss = s.methods.iter().find(|m| m.curve == "rgss").unwrap();
        assert!(find(rgss, "ssaa S=2", Tolerance::joint(0.0, 0.0)).unwrap().met);
        assert!(s.runs.iter().all(|r| r.missed_features.is_none()));
    }

    #[test]
    fn csv_has_a_row_per_comparison_and_the_table_renders() {
        let reports = [report(cornell_sweep())];
        let s = build(vec![entry("cornell")], &reports);
        let csv = csv(&s);
        let lines: Vec<&str> = csv.lines().collect();
        let columns = crate::bench::csv::columns::<crate::bench::csv::SummaryRow>();
        assert_eq!(lines[0], columns.join(","));
        assert_eq!(lines.len(), 1 + 4 * 2 * 9);
        assert!(lines.iter().skip(1).all(|l| l.split(',').count() == columns.len()), "{csv}");
        let t = table(&s, 0.0, 0.0, true);
        assert!(t.contains("| cornell | tri rgss texture cover straddle L=3 | TR |"), "{t}");
        assert!(t.contains("=FLIP ssaa S=2") && t.contains("both rgss"), "{t}");
        // tri at ssaa's exact FLIP: interpolated at τ 0.035 on the sweep above; the bisection's
        // renders (a linear model here) hold the bound at τ = √(0.02·0.05) = 0.0316 and miss it
        // at 0.040 and 0.036, and the bracket [0.0316, 0.0355] is then narrower than 1.25×.
        assert!(t.contains("τ=0.032"), "{t}");
        let row = s.methods.iter().find(|m| m.curve == "tri rgss texture cover straddle L=3").unwrap();
        let flip = find(row, "ssaa S=2", Tolerance::flip(0.0)).unwrap();
        assert!(flip.confirmed && (flip.estimate.unwrap().threshold.unwrap() - 0.035).abs() < 1e-6, "{flip:?}");
        let v = serde_json::to_value(&s).unwrap();
        assert!(v["scenes"][0]["reference_floor"]["flip_mean"].is_number());
        for key in ["device", "settings", "scenes", "methods", "runs"] {
            assert!(v.get(key).is_some(), "summary lacks {key}");
        }
        assert_eq!(v["settings"]["thresholds"][1], "inf");
        assert_eq!(v["runs"][8]["threshold"], "inf");
    }

    #[test]
    fn find_picks_the_requested_tolerance() {
        let reports = [report(cornell_sweep())];
        let s = build(vec![entry("c")], &reports);
        let tri = s.methods.iter().find(|m| m.adaptive).unwrap();
        for tol in Tolerance::all() {
            let e = find(tri, "rgss", tol).unwrap();
            assert_eq!(e.metric, tol.criterion());
            assert_eq!(e.baseline, "rgss");
            match tol.criterion() {
                Criterion::Flip => assert_eq!(Some(e.tolerance), tol.flip),
                Criterion::Psnr => assert_eq!(Some(e.tolerance), tol.psnr_db),
                Criterion::Joint => assert_eq!((Some(e.tolerance), e.psnr_db_tolerance), (tol.flip, tol.psnr_db)),
            }
        }
    }
}
