//! The trace pass (`level_trace.comp`): a whole level, the samples a refinement marked (from its
//! compacted list or by checking every sample's flag), or every pixel's first hit for temporal
//! reuse.

use super::{begin, groups, FrameContext};
use crate::gpu::Recorder;
use crate::layout::*;
use crate::sampling::{Lattice, Level, Pattern, Rows, Step, TraceMode};
use anyhow::{Context, Result};

/// The push constants of a trace of `level` (index `index`, counted in its counters) over `rows`.
pub(super) fn push(level: &Level, index: usize, mode: u32, rows: Rows, store_row0: u32) -> TracePush {
    let pattern = match level.pattern {
        Pattern::Quad => PATTERN_QUAD,
        Pattern::Tri => PATTERN_TRI,
        Pattern::Rgss => PATTERN_RGSS,
    };
    TracePush {
        dims: [level.width, level.height],
        spacing: level.spacing,
        pattern,
        origin: level.origin,
        counter: index as u32,
        mode,
        row0: rows.first,
        rows: rows.count,
        store_row0,
        output_kind: OUTPUT_LEVEL,
        cone_spacing: level.spacing,
        ..Default::default()
    }
}

/// A level's trace as this frame's targets want it: hits and first-hit geometry recorded where
/// the level keeps them, the finest level's strip stored from its first row.
fn level_push(f: &FrameContext, level: usize, mode: u32, rows: Rows) -> TracePush {
    let (t, plan) = (f.targets, &f.targets.plan);
    let finest = plan.levels.len() - 1;
    // The finest level's image is its strip: it holds rows from the strip's first on.
    let store_row0 = if level == finest { rows.first } else { 0 };
    let mut p = push(&plan.levels[level], level, mode, rows, store_row0);
    p.record_hits = t.levels[level].hits.is_some() as u32;
    p.write_geo = t.levels[level].geo.is_some() as u32;
    if f.settings.sampling.lattice() == Lattice::Nested {
        // Nested samples may be reused at the finest level: its footprint for textures.
        p.cone_spacing = plan.finest().spacing;
    }
    p
}

/// Every sample of `rows` of `level`; a direct frame's level 0 writes the screen.
pub(super) fn all(rec: &mut Recorder, f: &FrameContext, step: Step, level: usize, rows: Rows) -> Result<()> {
    let (p, t) = (f.pipelines, f.targets);
    let lv = &t.plan.levels[level];
    let mut push = level_push(f, level, TRACE_ALL, rows);
    if t.plan.direct {
        push.output_kind = OUTPUT_SCREEN;
        let (bgra, radiance) = super::post::trace_output_flags(f);
        push.bgra = bgra as u32;
        push.write_radiance = radiance as u32;
    }
    begin(rec, step)?;
    rec.dispatch(&p.trace, &t.levels[level].trace_set, bytemuck::bytes_of(&push), groups(lv.width, rows.count));
    Ok(())
}

/// The samples of `rows` of `level` its refinement marked.
pub(super) fn marked(rec: &mut Recorder, f: &FrameContext, step: Step, level: usize, rows: Rows) -> Result<()> {
    let (p, t) = (f.pipelines, f.targets);
    let (lv, lt) = (&t.plan.levels[level], &t.levels[level]);
    begin(rec, step)?;
    match f.settings.sampling.trace_mode {
        TraceMode::List => {
            let push = level_push(f, level, TRACE_LIST, rows);
            let args = t.args.as_ref().context("args")?;
            rec.dispatch_indirect(&p.trace, &lt.trace_set, bytemuck::bytes_of(&push), args, 0);
        }
        TraceMode::Flags => {
            let push = level_push(f, level, TRACE_FLAGS, rows);
            rec.dispatch(&p.trace, &lt.trace_set, bytemuck::bytes_of(&push), groups(lv.width, rows.count));
        }
    }
    Ok(())
}

/// Temporal reuse: every pixel's first hit (counted after the levels).
pub(super) fn pixel_hits(rec: &mut Recorder, f: &FrameContext, step: Step) -> Result<()> {
    let (p, t, s) = (f.pipelines, f.targets, f.settings);
    let mut push = level_push(f, 0, TRACE_PIXEL_HITS, Rows::all(s.height));
    push.dims = [s.width, s.height];
    push.counter = t.plan.levels.len() as u32;
    push.record_hits = 0;
    push.write_geo = 0;
    begin(rec, step)?;
    rec.dispatch(&p.trace, &t.levels[0].trace_set, bytemuck::bytes_of(&push), groups(s.width, s.height));
    Ok(())
}
