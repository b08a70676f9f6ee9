//! The resolve pass (`resolve.comp`): a strip of the finest level to the screen's rows (tri rows
//! mapped back to the square grid), tone-mapped, with the lazy finest level interpolated as it
//! is read. One set, in frames with a strip.

use super::{groups, not_mine, FrameContext, Groups, PassModule};
use crate::gpu::{Binding, Recorder};
use crate::layout::ResolvePush;
use crate::render::pass::PassKind;
use crate::render::pipelines::{PipelineContext, PipelineEntry};
use crate::render::sets::{SetKey, Sets};
use crate::render::targets::{Shared, Targets};
use crate::sampling::lattice::SUPPORT_CLASSES;
use crate::sampling::{Lattice, Step};
use crate::shaders;
use anyhow::{Context, Result};

pub(super) const MODULE: PassModule = PassModule { kinds: &[PassKind::Resolve], pipelines, sets, record };

fn pipelines(ctx: &PipelineContext) -> Vec<PipelineEntry> {
    vec![ctx.create::<ResolvePush>(PassKind::Resolve, "resolve", shaders::RESOLVE, &[])]
}

/// The finest level's strip onto the screen.
fn sets(sh: &Shared, t: &Targets, sets: &mut Sets) -> Result<()> {
    if t.plan.direct {
        return Ok(());
    }
    let (n, unused) = (t.levels.len(), &t.unused);
    let strip = t.levels[n - 1].color.as_ref().context("the finest level without its strip")?;
    // A lazy finest level's untraced samples come from the coarser level.
    let coarse = (n > 1).then(|| t.levels[n - 2].color.as_ref()).flatten();
    let coarse_prefiltered =
        (n > 1).then(|| super::refine::prefiltered_or_colour(&t.levels[n - 2], n - 1)).transpose()?;
    let traced = t.levels[n - 1].traced.as_ref();
    let set = sh.gpu.create_descriptor_set(
        "resolve",
        sh.pipelines.get(PassKind::Resolve)?,
        &[
            ("fine_color", Binding::Image(strip)),
            ("screen_radiance", Binding::Image(&t.radiance)),
            ("screen_display", Binding::Image(&t.display)),
            ("coarse_color", Binding::Image(coarse.unwrap_or(&unused.image))),
            ("coarse_prefiltered", Binding::Image(coarse_prefiltered.unwrap_or(&unused.geo))),
            ("Traced", Binding::Storage(traced.unwrap_or(&unused.buffer))),
            ("SupportTable", Binding::Storage(t.support.as_ref().unwrap_or(&unused.buffer))),
        ],
    )?;
    sets.add(SetKey::whole(PassKind::Resolve), set)
}

fn record(rec: &mut Recorder, f: &FrameContext, step: Step) -> Result<()> {
    let Step::Resolve { rows } = step else { return not_mine("resolve", step) };
    let (t, s) = (f.targets, f.settings);
    let plan = &t.plan;
    let finest = plan.levels.len() - 1;
    let fine = plan.finest();
    let push = ResolvePush {
        screen: [s.width, s.height],
        fine: [fine.width, fine.height],
        ss: plan.ss,
        tri: plan.levels[0].is_tri() as u32,
        row0: rows.first,
        rows: rows.count,
        store_row0: rows.first * plan.ss,
        exposure: s.exposure,
        bgra: f.bgra as u32,
        write_radiance: f.radiance as u32,
        coarse: plan.levels.len().checked_sub(2).map_or([0, 0], |c| [plan.levels[c].width, plan.levels[c].height]),
        lazy: t.lazy_finest as u32,
        nested: (s.sampling.lattice() == Lattice::Nested) as u32,
        table_base: (finest * SUPPORT_CLASSES) as u32,
        pattern: super::trace::pattern_code(fine.pattern),
    };
    let groups = Groups::Grid(groups(s.width, rows.count));
    f.dispatch(rec, step, (PassKind::Resolve, 0), bytemuck::bytes_of(&push), groups)
}
