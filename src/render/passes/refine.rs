//! The refinement pass (`refine.comp`): each fine sample of a strip is reused from the coarser
//! level, marked for tracing (appended to the compacted list), or interpolated from its support,
//! by the decision rule.

use super::{begin, groups, max_groups_x, FrameContext};
use crate::gpu::Recorder;
use crate::layout::{DispatchArgs, RefinePush, RULE_PARENT, RULE_SUPPORT};
use crate::sampling::lattice::SUPPORT_CLASSES;
use crate::sampling::{Lattice, Rows, Rule, Step};
use anyhow::{Context, Result};

pub(super) fn record(rec: &mut Recorder, f: &FrameContext, step: Step, level: usize, rows: Rows) -> Result<()> {
    let (p, t, s) = (f.pipelines, f.targets, f.settings);
    let plan = &t.plan;
    let finest = plan.levels.len() - 1;
    // The list starts empty; the clear is not part of the pass's time.
    let args = t.args.as_ref().context("a refined frame without dispatch arguments")?;
    rec.update(args, 0, bytemuck::bytes_of(&DispatchArgs { x: 0, y: 0, z: 1, count: 0 }));
    rec.barrier();
    let (fine, coarse) = (&plan.levels[level], &plan.levels[level - 1]);
    let push = RefinePush {
        fine_dims: [fine.width, fine.height],
        coarse_dims: [coarse.width, coarse.height],
        fine_origin: fine.origin,
        coarse_origin: coarse.origin,
        fine_spacing: fine.spacing,
        coarse_spacing: coarse.spacing,
        tri: fine.is_tri() as u32,
        rule: match s.sampling.adaptive().map_or(Rule::Support, |a| a.rule) {
            Rule::Parent => RULE_PARENT,
            Rule::Support => RULE_SUPPORT,
        },
        nested: (s.sampling.lattice() == Lattice::Nested) as u32,
        row0: rows.first,
        rows: rows.count,
        // The finest level's image is its strip: it holds rows from the strip's first on.
        store_row0: if level == finest { rows.first } else { 0 },
        max_groups_x: max_groups_x(rec),
        table_base: (level * SUPPORT_CLASSES) as u32,
        fine_geo: t.levels[level].geo.is_some() as u32,
        lazy: (t.lazy_finest && level == finest) as u32,
    };
    let set = t.levels[level].refine_set.as_ref().context("refine set")?;
    begin(rec, step)?;
    rec.dispatch(&p.refine, set, bytemuck::bytes_of(&push), groups(fine.width, rows.count));
    Ok(())
}
