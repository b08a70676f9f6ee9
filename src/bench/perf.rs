//! `trisample perf`: side-by-side measurements of implementation choices, each ratio taken in
//! one process run (these machines are shared and noisy): the two trace back-ends, scaling with
//! triangle count, what pipeline specialisation saves, and list vs flag tracing of refined levels.

use super::timing::{time_frames, Timing};
use crate::gpu::GpuDesc;
use crate::render::{BackendChoice, RenderSettings, Renderer};
use crate::sampling::{Method, SamplingParams, TraceMode};
use crate::scene::{cornell_box, heavy_scene, Scene, ShadingFeatures};
use crate::shaders::Backend;
use anyhow::Result;
use std::fmt::Write as _;

/// One measured configuration.
#[derive(Clone, Debug, serde::Serialize)]
pub struct PerfRow {
    pub what: String,
    pub backend: String,
    pub backend_reason: String,
    pub triangles: usize,
    pub build_ms: f64,
    pub frame_ms: f64,
    pub gpu_ms: f64,
    pub trace_ms: f64,
    pub rays: u64,
    /// Rays per second of trace-pass GPU time.
    pub mrays_per_s: f64,
    pub timing: Timing,
    /// The BVH's SAH cost (null on the ray-query back-end).
    pub sah_cost: Option<f64>,
    /// The 4-wide tree's, a visit per wide node (null on the ray-query back-end).
    pub wide_sah_cost: Option<f64>,
    /// Per ray of one more frame from a renderer that counts them (never a timed one);
    /// `perf backends` and `perf scaling` only, null on the ray-query back-end.
    pub node_visits_per_ray: Option<f64>,
    pub triangle_tests_per_ray: Option<f64>,
    /// `build_ms` in parts (`AccelStats`): null on the ray-query back-end.
    pub tree_ms: Option<f64>,
    pub collapse_ms: Option<f64>,
    pub upload_ms: Option<f64>,
}

fn row(what: &str, r: &mut Renderer, s: &RenderSettings, warmup: usize, frames: usize) -> Result<PerfRow> {
    let (timing, frame) = time_frames(r, s, warmup, frames)?;
    let trace_ms = timing.trace_ms.median;
    Ok(PerfRow {
        what: what.to_string(),
        backend: r.backend.name().to_string(),
        backend_reason: r.backend_reason.name().to_string(),
        triangles: r.accel_stats.triangles,
        build_ms: r.accel_stats.build_ms,
        frame_ms: timing.frame_ms.median,
        gpu_ms: timing.gpu_ms.median,
        trace_ms,
        rays: frame.stats.rays,
        mrays_per_s: if trace_ms > 0.0 { frame.stats.rays as f64 / trace_ms / 1e3 } else { 0.0 },
        timing,
        sah_cost: r.accel_stats.sah_cost,
        wide_sah_cost: r.accel_stats.wide_sah_cost,
        node_visits_per_ray: None,
        triangle_tests_per_ray: None,
        tree_ms: r.accel_stats.tree_ms,
        collapse_ms: r.accel_stats.collapse_ms,
        upload_ms: r.accel_stats.upload_ms,
    })
}

/// A timed row, with the traversal counted in a separate, untimed frame of a counting renderer
/// on the compute BVH (the counting adds work to every traversal step).
fn counted_row(what: &str, desc: &GpuDesc, choice: BackendChoice, scene: &Scene, p: &RowParams) -> Result<PerfRow> {
    let mut row = {
        let mut r = Renderer::new(desc, choice, scene.clone())?;
        row(what, &mut r, p.settings, p.warmup, p.frames)?
    };
    if row.backend == Backend::Bvh.name() {
        let mut r = Renderer::counting_traversal(desc, choice, scene.clone())?;
        let f = r.render(p.settings)?;
        if let Some(t) = f.stats.traversal {
            let (visits, tests) = t.per_ray(f.stats.rays);
            (row.node_visits_per_ray, row.triangle_tests_per_ray) = (Some(visits), Some(tests));
        }
    }
    Ok(row)
}

/// What every timed row of a table shares.
struct RowParams<'a> {
    settings: &'a RenderSettings,
    warmup: usize,
    frames: usize,
}

/// Classic frames on each back-end of `scene` (what the rows call it, and the scene), else of the
/// Cornell box.
pub fn backends(
    desc: &GpuDesc,
    s: &RenderSettings,
    scene: Option<(String, Scene)>,
    warmup: usize,
    frames: usize,
) -> Result<Vec<PerfRow>> {
    let p = RowParams { settings: s, warmup, frames };
    let (what, scene) = scene.unwrap_or_else(|| ("cornell classic".to_string(), cornell_box()));
    [BackendChoice::RayQuery, BackendChoice::Bvh].map(|b| counted_row(&what, desc, b, &scene, &p)).into_iter().collect()
}

/// Build time and trace rate against triangle count, both back-ends.
pub fn scaling(
    desc: &GpuDesc,
    s: &RenderSettings,
    counts: &[usize],
    warmup: usize,
    frames: usize,
) -> Result<Vec<PerfRow>> {
    let p = RowParams { settings: s, warmup, frames };
    let mut rows = Vec::new();
    for &n in counts {
        let scene = heavy_scene(n);
        for b in [BackendChoice::RayQuery, BackendChoice::Bvh] {
            rows.push(counted_row(&format!("heavy {n}"), desc, b, &scene, &p)?);
        }
    }
    Ok(rows)
}

/// The Cornell box with pipelines specialised to its (diffuse) materials vs the generic ones.
pub fn specialise(desc: &GpuDesc, s: &RenderSettings, warmup: usize, frames: usize) -> Result<Vec<PerfRow>> {
    let mut rows = Vec::new();
    for b in [BackendChoice::RayQuery, BackendChoice::Bvh] {
        let mut special = Renderer::new(desc, b, cornell_box())?;
        let mut generic = Renderer::with_features(desc, b, cornell_box(), ShadingFeatures::ALL)?;
        rows.push(row("specialised", &mut special, s, warmup, frames)?);
        rows.push(row("generic", &mut generic, s, warmup, frames)?);
    }
    Ok(rows)
}

/// Refined levels traced from a compacted list (indirect dispatch) vs a thread per sample.
pub fn compaction(
    desc: &GpuDesc,
    s: &RenderSettings,
    p: &SamplingParams,
    thresholds: &[f32],
    warmup: usize,
    frames: usize,
) -> Result<Vec<PerfRow>> {
    let mut rows = Vec::new();
    let mut r = Renderer::new(desc, BackendChoice::Auto, cornell_box())?;
    for method in [Method::Quad, Method::Tri] {
        for &tau in thresholds {
            for mode in [TraceMode::List, TraceMode::Flags] {
                // The lattice without coverage: the configuration frame-cost.md's figures measure.
                let params = SamplingParams { method, threshold: tau, trace_mode: mode, ..p.clone() }.plain();
                let params = params.fit_levels(s.width, s.height);
                let settings = RenderSettings { sampling: params.settings()?, ..s.clone() };
                rows.push(row(&format!("{} τ={tau} {mode:?}", method.name()), &mut r, &settings, warmup, frames)?);
            }
        }
    }
    Ok(rows)
}

pub fn table(rows: &[PerfRow]) -> String {
    let mut out = String::new();
    let _ = writeln!(
        out,
        "{:<26} {:>9} {:>9} {:>10} {:>9} {:>9} {:>10} {:>9} {:>8} {:>8} {:>8} {:>8}",
        "what",
        "backend",
        "tris",
        "build ms",
        "frame ms",
        "gpu ms",
        "trace ms",
        "Mrays/s",
        "SAH",
        "SAH 4w",
        "nodes/r",
        "tris/r"
    );
    let opt = |v: Option<f64>| v.map_or_else(|| "-".to_string(), |v| format!("{v:.1}"));
    for r in rows {
        let _ = writeln!(
            out,
            "{:<26} {:>9} {:>9} {:>10.1} {:>9.2} {:>9.2} {:>10.2} {:>9.2} {:>8} {:>8} {:>8} {:>8}",
            r.what,
            r.backend,
            r.triangles,
            r.build_ms,
            r.frame_ms,
            r.gpu_ms,
            r.trace_ms,
            r.mrays_per_s,
            opt(r.sah_cost),
            opt(r.wide_sah_cost),
            opt(r.node_visits_per_ray),
            opt(r.triangle_tests_per_ray)
        );
    }
    out
}
