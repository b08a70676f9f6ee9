//! The resolve pass (`resolve.comp`): a strip of the finest level to the screen's rows (tri rows
//! mapped back to the square grid), tone-mapped, with the lazy finest level interpolated as it
//! is read.

use super::{begin, groups, FrameContext};
use crate::gpu::Recorder;
use crate::layout::ResolvePush;
use crate::sampling::lattice::SUPPORT_CLASSES;
use crate::sampling::{Lattice, Rows, Step};
use anyhow::{Context, Result};

pub(super) fn record(rec: &mut Recorder, f: &FrameContext, step: Step, rows: Rows) -> Result<()> {
    let (p, t, s) = (f.pipelines, f.targets, f.settings);
    let plan = &t.plan;
    let finest = plan.levels.len() - 1;
    let fine = plan.finest();
    let push = ResolvePush {
        screen: [s.width, s.height],
        fine: [fine.width, fine.height],
        ss: plan.ss,
        tri: fine.is_tri() as u32,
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
        pad0: 0,
    };
    let set = t.resolve_set.as_ref().context("resolve set")?;
    begin(rec, step)?;
    rec.dispatch(&p.resolve, set, bytemuck::bytes_of(&push), groups(s.width, rows.count));
    Ok(())
}
