//! `trisample perf overhead`: where a frame's GPU time goes besides tracing, and what its sample
//! stores cost — per-pass GPU ms, the non-trace share, level memory, and a model of the bytes the
//! passes read and write in those stores — for classic, ssaa S = 2, and quad and tri at
//! τ ∈ {0, 0.05, 0.2}, all in one run.

use super::timing::{time_frames, Timing};
use crate::gpu::GpuDesc;
use crate::render::{BackendChoice, FrameStats, RenderSettings, Renderer};
use crate::sampling::memory::COLOR_BYTES;
use crate::sampling::{plan_frame, FramePlan, Method, SamplingParams, SamplingSettings, Step};
use crate::scene::cornell_box;
use anyhow::Result;
use std::fmt::Write as _;

/// Bytes the passes read and write in the sample stores (level images, strip, traced bits,
/// trace list, screen), per screen pixel: a model from the plan and the frame's counters, not a
/// measurement (scene and BVH reads by the trace are not counted).
#[derive(Clone, Copy, Debug, Default, serde::Serialize)]
pub struct Traffic {
    pub read_per_pixel: f64,
    pub written_per_pixel: f64,
}

/// The model, with C = 8 B a stored colour (three half floats, `memory::COLOR_BYTES`): a trace
/// writes C a traced sample (20 B when classic writes the screen: RGBA32F radiance + RGBA8
/// display) and reads a 4 B list entry when it follows a list; a refinement workgroup reads its
/// 10×10 coarse tile (C a cell) for 64 fine samples (an upper bound: a block no flag reaches reads
/// none), writes a 4 B list entry for each sample it traces, 8 B of traced bits, and C for each it
/// does not — except on the finest level, which is lazy: the resolve reads, for each finest sample
/// it visits (S² a pixel, S/2 more for tri's odd rows), C where it was traced and else its taps
/// (C each, 4 for quad, 3 for tri; a reused one reads 1, counted as the full support), plus 4 B
/// of traced bits a pixel, and writes 20 B. (Before 2026-12-24 colours were RGB9E5, C = 4 B.)
pub fn traffic(plan: &FramePlan, stats: &FrameStats, width: u32, height: u32) -> Traffic {
    let px = f64::from(width) * f64::from(height);
    let (mut read, mut written) = (0.0f64, 0.0f64);
    let finest = stats.levels.len().saturating_sub(1);
    let lazy = plan.lazy_finest();
    let c = COLOR_BYTES as f64;
    for (l, ls) in stats.levels.iter().enumerate() {
        let traced = ls.traced as f64;
        written += traced * if plan.direct { 20.0 } else { c };
        if l > 0 {
            let samples = ls.samples as f64;
            let stored = if lazy && l == finest { 0.0 } else { samples - traced };
            read += traced * 4.0 + samples / 64.0 * 100.0 * c;
            written += stored * c + traced * 4.0 + samples / 64.0 * 8.0;
        }
    }
    if plan.steps.iter().any(|s| matches!(s, Step::Resolve { .. })) {
        let ss = f64::from(plan.ss);
        // An offset-row finest level fetches one more sample on odd rows; a tri frame's supports
        // (the coarse lattice's, whatever the finest pattern) have 3 taps.
        let tri = plan.levels[0].is_tri();
        // The resolve reads each finest sample of the pattern (S² a pixel, an N-rooks 8 pixel's 8).
        let visited = plan.finest().held_samples() as f64 + if plan.finest().is_tri() { px * ss / 2.0 } else { 0.0 };
        read += if lazy {
            let f = &stats.levels[finest];
            let traced_share = f.traced as f64 / (f.samples as f64).max(1.0);
            let taps = if tri { 3.0 } else { 4.0 };
            visited * (traced_share * c + (1.0 - traced_share) * taps * c) + px * 4.0
        } else {
            visited * c
        };
        written += px * 20.0;
    }
    Traffic { read_per_pixel: read / px, written_per_pixel: written / px }
}

/// One configuration of the overhead table.
#[derive(Clone, Debug, serde::Serialize)]
pub struct OverheadRow {
    pub config: String,
    pub method: Method,
    pub ss: u32,
    pub levels: u32,
    pub threshold: f32,
    pub frame_ms: f64,
    pub gpu_ms: f64,
    pub trace_ms: f64,
    pub non_trace_share: f64,
    pub rays_per_pixel: f64,
    pub level_bytes: u64,
    pub traffic: Traffic,
    pub timing: Timing,
}

/// The configurations: classic, ssaa at `p`'s S, then quad and tri (L, rule, lattice from `p`)
/// at τ = 0, 0.05, 0.2.
pub fn configs(p: &SamplingParams) -> Result<Vec<(String, SamplingSettings)>> {
    // The lattice without coverage (the traffic model below has no cover pass): the
    // configuration frame-cost.md's figures measure, whatever the CLI's defaults.
    let with = |method, threshold| SamplingParams { method, threshold, ..p.clone() }.plain().settings();
    let mut out = vec![
        ("classic".to_string(), with(Method::Classic, p.threshold)?),
        (format!("ssaa S={}", p.ss), with(Method::Ssaa, p.threshold)?),
    ];
    for method in [Method::Quad, Method::Tri] {
        for threshold in [0.0, 0.05, 0.2] {
            out.push((format!("{} L={} τ={threshold}", method.name(), p.levels.at(p.ss)), with(method, threshold)?));
        }
    }
    Ok(out)
}

/// Each configuration of `configs(p)` rendered with the frame settings `s`.
pub fn overhead(
    desc: &GpuDesc,
    s: &RenderSettings,
    p: &SamplingParams,
    warmup: usize,
    frames: usize,
) -> Result<Vec<OverheadRow>> {
    let mut r = Renderer::new(desc, BackendChoice::Auto, cornell_box())?;
    let mut rows = Vec::new();
    for (config, sampling) in configs(p)? {
        let settings = RenderSettings { sampling: sampling.clone(), ..s.clone() };
        let (timing, frame) = time_frames(&mut r, &settings, warmup, frames)?;
        let plan = plan_frame(s.width, s.height, &sampling)?;
        let px = f64::from(s.width) * f64::from(s.height);
        rows.push(OverheadRow {
            config,
            method: sampling.method(),
            ss: sampling.effective_ss(),
            levels: plan.levels.len() as u32,
            threshold: SamplingParams::from(&sampling).threshold,
            frame_ms: timing.frame_ms.median,
            gpu_ms: timing.gpu_ms.median,
            trace_ms: timing.trace_ms.median,
            non_trace_share: timing.non_trace_share(),
            rays_per_pixel: frame.stats.rays as f64 / px,
            level_bytes: frame.stats.level_bytes,
            traffic: traffic(&plan, &frame.stats, s.width, s.height),
            timing,
        });
    }
    Ok(rows)
}

pub fn table(rows: &[OverheadRow]) -> String {
    let mut out = String::new();
    let _ = writeln!(
        out,
        "{:<18} {:>9} {:>8} {:>9} {:>9} {:>8} {:>10} {:>8} {:>8}  passes (GPU ms)",
        "config", "frame ms", "gpu ms", "trace ms", "non-trace", "rays/px", "level MB", "B read", "B wrtn"
    );
    for r in rows {
        let passes: Vec<String> = r.timing.passes.iter().map(|(k, v)| format!("{k} {v:.2}")).collect();
        let _ = writeln!(
            out,
            "{:<18} {:>9.2} {:>8.2} {:>9.2} {:>8.1}% {:>8.2} {:>10.2} {:>8.1} {:>8.1}  {}",
            r.config,
            r.frame_ms,
            r.gpu_ms,
            r.trace_ms,
            100.0 * r.non_trace_share,
            r.rays_per_pixel,
            r.level_bytes as f64 / 1e6,
            r.traffic.read_per_pixel,
            r.traffic.written_per_pixel,
            passes.join(", ")
        );
    }
    out
}
