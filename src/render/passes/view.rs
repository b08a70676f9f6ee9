//! The traced-samples view (`traced_view.comp`, `View::Traced`), a debug pass after the frame:
//! each pixel in grey, tinted red by the share of its S×S finest-level samples (an N-rooks 8
//! pixel's 8) that were traced
//! this frame (the others reused from the coarser level or interpolated). It reads the finest
//! level's traced bits, which every refining frame keeps whole (strips only add to them), so it
//! works on timed frames, unlike the sample map's capture.

use super::{groups, not_mine, FrameContext, Groups, PassModule};
use crate::gpu::{Binding, Recorder};
use crate::layout::PostPush;
use crate::render::pass::PassKind;
use crate::render::pipelines::{PipelineContext, PipelineEntry};
use crate::render::sets::{SetKey, Sets};
use crate::render::targets::{Shared, Targets};
use crate::sampling::Step;
use crate::shaders;
use anyhow::Result;

pub(super) const MODULE: PassModule = PassModule { kinds: &[PassKind::ShowTraced], pipelines, sets, record };

fn pipelines(ctx: &PipelineContext) -> Vec<PipelineEntry> {
    vec![ctx.create::<PostPush>(PassKind::ShowTraced, "view.traced", shaders::TRACED_VIEW, &[])]
}

/// Made for every refining frame (a descriptor set, no memory), so the view changes no shape.
fn sets(sh: &Shared, t: &Targets, sets: &mut Sets) -> Result<()> {
    let Some(traced) = t.levels.last().and_then(|l| l.traced.as_ref()) else { return Ok(()) };
    let set = sh.gpu.create_descriptor_set(
        "view.traced",
        sh.pipelines.get(PassKind::ShowTraced)?,
        &[("screen_display", Binding::Image(&t.display)), ("Traced", Binding::Storage(traced))],
    )?;
    sets.add(SetKey::whole(PassKind::ShowTraced), set)
}

fn record(rec: &mut Recorder, f: &FrameContext, step: Step) -> Result<()> {
    if step != Step::ShowTraced {
        return not_mine("view", step);
    }
    let (s, fine) = (f.settings, f.targets.plan.finest());
    let push = PostPush {
        screen: [s.width, s.height],
        source: [fine.width, fine.height],
        sample_count: f.targets.plan.ss,
        // The finest pattern: an N-rooks 8 pixel's share is of its 8 samples, not its 16 cells.
        mode: super::trace::pattern_code(fine.pattern),
        bgra: f.bgra as u32,
        ..Default::default()
    };
    let groups = Groups::Grid(groups(s.width, s.height));
    f.dispatch(rec, step, (PassKind::ShowTraced, 0), bytemuck::bytes_of(&push), groups)
}
