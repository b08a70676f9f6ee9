//! The bench's printed tables and JSON number conventions (the CSVs: `csv.rs`).

use super::quality::{Criterion, EqualQuality};
use super::RunResult;
use crate::sampling::names::threshold_name;
use anyhow::{Context, Result};
use std::fmt::Write as _;
use std::path::Path;

pub use super::csv::{num, opt_num};
pub use crate::json_number::{f32_finite_or_string, f32s_finite_or_string, finite_or_string};

pub fn table(runs: &[RunResult]) -> String {
    let mut out = String::new();
    let _ = writeln!(
        out,
        "{:<22} {:>7} {:>8} {:>9} {:>8} {:>8} {:>8} {:>8} {:>9}",
        "method", "τ", "fps", "frame ms", "rays/px", "spp", "FLIP", "PSNR", "non-trace"
    );
    for r in runs {
        let tau = if r.spec.method().sweeps_threshold() { threshold_name(r.spec.threshold()) } else { "-".into() };
        let _ = writeln!(
            out,
            "{:<22} {:>7} {:>8.2} {:>9.2} {:>8.2} {:>8.2} {:>8.4} {:>8.2} {:>8.1}%{}",
            r.spec.label(),
            tau,
            r.fps,
            r.frame_ms,
            r.rays_per_pixel,
            r.samples_per_pixel,
            r.flip_mean,
            r.psnr.min(999.0),
            100.0 * r.non_trace_share,
            if r.within_reference_floor { "  ≈ reference (within floor)" } else { "" }
        );
    }
    out
}

/// The printed equal-quality rows. A row's τ, speedup and ray saving are a render's (the
/// bench confirms every crossing); "within floor" marks a verdict the reference cannot decide,
/// "estimate" one that was interpolated.
pub fn equal_quality_table(rows: &[EqualQuality]) -> String {
    let mut out = String::new();
    let _ = writeln!(
        out,
        "{:<22} {:<9} {:>6} {:>13} {:>8} {:>8} {:>9}",
        "curve", "baseline", "metric", "tolerance", "τ", "speedup", "ray save"
    );
    for e in rows {
        let opt = |v: Option<f64>, f: &dyn Fn(f64) -> String| v.map(f).unwrap_or_else(|| "-".into());
        let _ = writeln!(
            out,
            "{:<22} {:<9} {:>6} {:>13} {:>8} {:>8} {:>9}{}",
            e.curve,
            e.baseline,
            serde_json::to_value(e.metric).ok().and_then(|v| v.as_str().map(String::from)).unwrap_or_default(),
            tolerance_text(e),
            if e.met { opt(e.threshold, &|t| format!("{t:.4}")) } else { "-".into() },
            opt(e.speedup, &|s| format!("{s:.2}x")),
            opt(e.ray_saving, &|s| format!("{:.0}%", 100.0 * s)),
            row_notes(e)
        );
    }
    out
}

/// What qualifies a printed row: the sweep's end, a verdict within the reference's floor, an
/// interpolated point.
pub fn row_notes(e: &EqualQuality) -> String {
    let mut notes = Vec::new();
    if e.at_sweep_end {
        notes.push("sweep end");
    }
    if e.within_reference_floor {
        notes.push("within reference floor: undecided");
    }
    if e.met && !e.confirmed {
        notes.push("estimate");
    }
    if notes.is_empty() {
        String::new()
    } else {
        format!(" ({})", notes.join(", "))
    }
}

/// The reference line printed above the tables.
pub fn floor_line(f: &super::reference::ReferenceFloor) -> String {
    format!(
        "reference: {0}x{0} samples a pixel; its own error (floor, against its quarters): FLIP {1:.4}, PSNR {2:.2} dB, \
         {3:.2}% of pixels unconverged; gaps within it rank nothing\n",
        f.ss,
        f.flip_mean,
        f.psnr.min(999.0),
        100.0 * f.unconverged_share
    )
}

/// "+5%", "-0.1dB", "+5% -0.1dB" (joint).
pub fn tolerance_text(e: &EqualQuality) -> String {
    let flip = format!("+{:.0}%", 100.0 * e.tolerance);
    let db = |d: f64| format!("-{d}dB");
    match e.metric {
        Criterion::Flip => flip,
        Criterion::Psnr => db(e.tolerance),
        Criterion::Joint => format!("{flip} {}", db(e.psnr_db_tolerance.unwrap_or(0.0))),
    }
}

pub fn write(path: &Path, text: &str) -> Result<()> {
    std::fs::write(path, text).with_context(|| format!("writing {}", path.display()))
}
