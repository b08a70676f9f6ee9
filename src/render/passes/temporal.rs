//! The temporal passes (`temporal.comp`; images and history in `render/temporal.rs`): where the
//! reprojected history still holds, and the blend with it, after which this frame's pixel hits
//! and history become the next frame's. One pipeline and one set, in temporal frames.

use super::{groups, not_mine, FrameContext, Groups, PassModule};
use crate::gpu::{Binding, Recorder};
use crate::layout::{TemporalPush, TEMPORAL_BLEND, TEMPORAL_CHECK};
use crate::render::pass::PassKind;
use crate::render::pipelines::{PipelineContext, PipelineEntry};
use crate::render::sets::{SetKey, Sets};
use crate::render::targets::{Shared, Targets};
use crate::sampling::Step;
use crate::shaders;
use anyhow::{Context, Result};

pub(super) const MODULE: PassModule =
    PassModule { kinds: &[PassKind::HistoryCheck, PassKind::Temporal], pipelines, sets, record };

fn pipelines(ctx: &PipelineContext) -> Vec<PipelineEntry> {
    vec![ctx.create::<TemporalPush>(PassKind::Temporal, "temporal", shaders::TEMPORAL, &[])]
}

fn sets(sh: &Shared, t: &Targets, sets: &mut Sets) -> Result<()> {
    let Some(images) = t.temporal.as_ref() else { return Ok(()) };
    let set = sh.gpu.create_descriptor_set(
        "temporal",
        sh.pipelines.get(PassKind::Temporal)?,
        &[
            ("FrameBlock", Binding::Uniform(sh.frame_ubo)),
            ("screen_radiance", Binding::Image(&t.radiance)),
            ("screen_display", Binding::Image(&t.display)),
            ("hits_now", Binding::Image(&images.hits_now)),
            ("hits_before", Binding::Image(&images.hits_before)),
            ("history_before", Binding::Image(&images.history_before)),
            ("history_now", Binding::Image(&images.history_now)),
            ("history_frames", Binding::Image(&images.frames)),
        ],
    )?;
    sets.add(SetKey::whole(PassKind::Temporal), set)
}

fn record(rec: &mut Recorder, f: &FrameContext, step: Step) -> Result<()> {
    let images = f.targets.temporal.as_ref().context("a temporal frame without its images")?;
    let push = f.temporal.as_ref().context("a temporal frame without its history")?;
    let mode = match step {
        Step::HistoryCheck => TEMPORAL_CHECK,
        Step::Temporal => TEMPORAL_BLEND,
        _ => return not_mine("temporal", step),
    };
    let push = TemporalPush { mode, ..*push };
    let groups = Groups::Grid(groups(push.screen[0], push.screen[1]));
    f.dispatch(rec, step, (PassKind::Temporal, 0), bytemuck::bytes_of(&push), groups)?;
    rec.barrier();
    if step == Step::Temporal {
        images.keep(rec);
    }
    Ok(())
}
