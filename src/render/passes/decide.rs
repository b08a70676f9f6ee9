//! The decision pass (`decide.comp`): each coarse sample's contrast against τ (docs/ALGORITHM.md
//! §2), with the geometric metrics and the hysteresis of the previous frame's flags; and the
//! copy that remembers a level's flags for the next frame's decision. One set for each level a
//! finer one is decided from.

use super::{begin, block_map_of, groups, not_mine, FrameContext, Groups, PassModule};
use crate::gpu::{Binding, Recorder};
use crate::layout::{DecidePush, METRIC_BOTH, METRIC_COLOUR, METRIC_GEOMETRY, METRIC_TEXTURE};
use crate::render::pass::PassKind;
use crate::render::pipelines::{PipelineContext, PipelineEntry};
use crate::render::sets::{SetKey, Sets};
use crate::render::targets::{Shared, Targets};
use crate::sampling::{Metric, Step};
use crate::shaders;
use anyhow::{Context, Result};

pub(super) const MODULE: PassModule =
    PassModule { kinds: &[PassKind::Decide, PassKind::Remember], pipelines, sets, record };

fn pipelines(ctx: &PipelineContext) -> Vec<PipelineEntry> {
    vec![ctx.create::<DecidePush>(PassKind::Decide, "decide", shaders::DECIDE, &[])]
}

fn sets(sh: &Shared, t: &Targets, sets: &mut Sets) -> Result<()> {
    let (unused, pipeline) = (&t.unused, sh.pipelines.get(PassKind::Decide)?);
    let decided = t.levels.len() - 1;
    for (l, lt) in t.levels[..decided].iter().enumerate() {
        let set = sh.gpu.create_descriptor_set(
            &format!("level{l}.decide"),
            pipeline,
            &[
                ("coarse_color", Binding::Image(lt.color.as_ref().context("a decided level without its colour")?)),
                ("Flags", Binding::Storage(lt.flags.as_ref().context("a decided level without its flags")?)),
                ("Decisions", Binding::Storage(lt.decisions.as_ref().unwrap_or(&unused.buffer))),
                ("coarse_geo", Binding::Image(lt.geo.as_ref().unwrap_or(&unused.geo))),
                ("history_frames", Binding::Image(t.temporal.as_ref().map_or(&unused.image, |t| &t.frames))),
                ("FlagsBefore", Binding::Storage(lt.flags_before.as_ref().unwrap_or(&unused.buffer))),
                (
                    "BlockBits",
                    Binding::Storage(lt.block_bits.as_ref().context("a decided level without its block map")?),
                ),
            ],
        )?;
        sets.add(SetKey::at(PassKind::Decide, l), set)?;
    }
    Ok(())
}

fn record(rec: &mut Recorder, f: &FrameContext, step: Step) -> Result<()> {
    match step {
        Step::Decide { level } => decide(rec, f, step, level),
        Step::Remember { level } => remember(rec, f, step, level),
        _ => not_mine("decision", step),
    }
}

/// The shader's code for a metric.
pub(crate) fn metric_code(m: Metric) -> u32 {
    match m {
        Metric::Colour => METRIC_COLOUR,
        Metric::Geometry => METRIC_GEOMETRY,
        Metric::Both => METRIC_BOTH,
        Metric::Texture => METRIC_TEXTURE,
    }
}

/// The decision on `level`'s samples, for the level after it.
fn decide(rec: &mut Recorder, f: &FrameContext, step: Step, level: usize) -> Result<()> {
    let (t, s) = (f.targets, f.settings);
    let lv = &t.plan.levels[level];
    let (reach, fine_blocks) = block_map_of(f, level);
    let push = DecidePush {
        dims: [lv.width, lv.height],
        tri: lv.is_tri() as u32,
        threshold: s.sampling.threshold().unwrap_or(0.0),
        record_decisions: t.levels[level].decisions.is_some() as u32,
        metric: metric_code(s.sampling.metric()),
        spacing: lv.spacing,
        history: f.history_push(),
        origin: lv.origin,
        hysteresis: f.hysteresis,
        reach,
        fine_blocks,
    };
    let groups = Groups::Grid(groups(lv.width, lv.height));
    f.dispatch(rec, step, (PassKind::Decide, level), bytemuck::bytes_of(&push), groups)
}

/// `level`'s flags kept for the next frame's decision (hysteresis).
fn remember(rec: &mut Recorder, f: &FrameContext, step: Step, level: usize) -> Result<()> {
    let lt = &f.targets.levels[level];
    let (flags, before) = (lt.flags.as_ref(), lt.flags_before.as_ref());
    let (flags, before) = flags.zip(before).context("a remembered level without its flags")?;
    begin(rec, step)?;
    // The decision flags, not the forced plane after them: hysteresis reads only the first.
    rec.copy_buffer(flags, before, before.size);
    Ok(())
}
