//! The decision pass (`decide.comp`): each coarse sample's contrast against τ (docs/ALGORITHM.md
//! §2), with the geometric metrics and the hysteresis of the previous frame's flags; and the
//! copy that remembers a level's flags for the next frame's decision.

use super::{begin, block_map_of, groups, FrameContext};
use crate::gpu::Recorder;
use crate::layout::{DecidePush, METRIC_BOTH, METRIC_COLOUR, METRIC_GEOMETRY};
use crate::sampling::{Metric, Step};
use anyhow::{Context, Result};

/// The shader's code for a metric.
pub(crate) fn metric_code(m: Metric) -> u32 {
    match m {
        Metric::Colour => METRIC_COLOUR,
        Metric::Geometry => METRIC_GEOMETRY,
        Metric::Both => METRIC_BOTH,
    }
}

/// The decision on `level`'s samples, for the level after it.
pub(super) fn decide(rec: &mut Recorder, f: &FrameContext, step: Step, level: usize) -> Result<()> {
    let (p, t, s) = (f.pipelines, f.targets, f.settings);
    let lv = &t.plan.levels[level];
    let (reach, fine_blocks) = block_map_of(f, level);
    let push = DecidePush {
        dims: [lv.width, lv.height],
        tri: lv.is_tri() as u32,
        threshold: s.sampling.threshold().unwrap_or(0.0),
        record_decisions: t.levels[level].decisions.is_some() as u32,
        metric: metric_code(s.sampling.metric()),
        spacing: lv.spacing,
        history: f.temporal.as_ref().is_some_and(|t| t.history_valid != 0) as u32,
        origin: lv.origin,
        hysteresis: f.hysteresis,
        reach,
        fine_blocks,
    };
    let set = t.levels[level].decide_set.as_ref().context("decide set")?;
    begin(rec, step)?;
    rec.dispatch(&p.decide, set, bytemuck::bytes_of(&push), groups(lv.width, lv.height));
    Ok(())
}

/// `level`'s flags kept for the next frame's decision (hysteresis).
pub(super) fn remember(rec: &mut Recorder, f: &FrameContext, step: Step, level: usize) -> Result<()> {
    let lt = &f.targets.levels[level];
    let (flags, before) = (lt.flags.as_ref(), lt.flags_before.as_ref());
    let (flags, before) = flags.zip(before).context("a remembered level without its flags")?;
    begin(rec, step)?;
    rec.copy_buffer(flags, before, flags.size);
    Ok(())
}
