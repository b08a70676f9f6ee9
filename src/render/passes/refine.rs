//! The refinement pass (`refine.comp`): each fine sample of a strip is reused from the coarser
//! level, marked for tracing (appended to the compacted list), or interpolated from its support,
//! by the decision rule. One set for each refined level, binding it and the level above it.

use super::{groups, max_groups_x, not_mine, FrameContext, Groups, PassModule};
use crate::gpu::{Binding, DescriptorSet, Image, Recorder};
use crate::layout::{DispatchArgs, RefinePush, RULE_PARENT, RULE_STRADDLE, RULE_SUPPORT};
use crate::render::pass::PassKind;
use crate::render::pipelines::{PipelineContext, PipelineEntry};
use crate::render::sets::{SetKey, Sets};
use crate::render::targets::{LevelTargets, Shared, Targets};
use crate::sampling::lattice::SUPPORT_CLASSES;
use crate::sampling::{Lattice, Rule, Step};
use crate::shaders;
use anyhow::{Context, Result};

pub(super) const MODULE: PassModule = PassModule { kinds: &[PassKind::Refine], pipelines, sets, record };

fn pipelines(ctx: &PipelineContext) -> Vec<PipelineEntry> {
    vec![ctx.create::<RefinePush>(PassKind::Refine, "refine", shaders::REFINE, &[])]
}

fn sets(sh: &Shared, t: &Targets, sets: &mut Sets) -> Result<()> {
    for l in 1..t.levels.len() {
        let set = refine_set(sh, t, &t.levels[l - 1], &t.levels[l], l)?;
        sets.add(SetKey::at(PassKind::Refine, l), set)?;
    }
    Ok(())
}

fn refine_set(sh: &Shared, t: &Targets, coarse: &LevelTargets, fine: &LevelTargets, l: usize) -> Result<DescriptorSet> {
    fn need<'b, T>(b: Option<&'b T>, l: usize, what: &str) -> Result<&'b T> {
        b.with_context(|| format!("level {l}: a refined level without its {what}"))
    }
    let unused_geo = &t.unused.geo;
    let storage = Binding::Storage;
    sh.gpu.create_descriptor_set(
        &format!("level{l}.refine"),
        sh.pipelines.get(PassKind::Refine)?,
        &[
            ("coarse_color", Binding::Image(need(coarse.color.as_ref(), l, "coarse level's colour")?)),
            ("fine_color", Binding::Image(need(fine.color.as_ref(), l, "colour")?)),
            ("Flags", storage(need(coarse.flags.as_ref(), l, "coarse level's flags")?)),
            ("Traced", storage(need(fine.traced.as_ref(), l, "traced bits")?)),
            ("List", storage(need(t.list.as_ref(), l, "trace list")?)),
            ("Args", storage(need(t.args.as_ref(), l, "dispatch arguments")?)),
            ("SupportTable", storage(need(t.support.as_ref(), l, "support table")?)),
            ("coarse_geo", Binding::Image(coarse.geo.as_ref().unwrap_or(unused_geo))),
            ("fine_geo", Binding::Image(fine.geo.as_ref().unwrap_or(unused_geo))),
            ("BlockBits", storage(need(coarse.block_bits.as_ref(), l, "coarse level's block map")?)),
            ("coarse_prefiltered", Binding::Image(prefiltered_or_colour(coarse, l)?)),
            ("fine_prefiltered", Binding::Image(fine.prefiltered.as_ref().unwrap_or(unused_geo))),
        ],
    )
}

/// What a finer level interpolates from a coarse one: its colours at its own texture footprint
/// where it keeps them (texture detail, nested), else its colours.
pub(super) fn prefiltered_or_colour(coarse: &LevelTargets, l: usize) -> Result<&Image> {
    coarse
        .prefiltered
        .as_ref()
        .or(coarse.color.as_ref())
        .with_context(|| format!("level {l}: a refined level without its coarse level's colour"))
}

fn record(rec: &mut Recorder, f: &FrameContext, step: Step) -> Result<()> {
    let Step::Refine { level, rows } = step else { return not_mine("refinement", step) };
    let (t, s) = (f.targets, f.settings);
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
        // The coarse level's lattice: the supports' (a finest pattern is never offset-row).
        tri: coarse.is_tri() as u32,
        rule: match s.sampling.adaptive().map_or(Rule::Support, |a| a.rule) {
            Rule::Parent => RULE_PARENT,
            Rule::Support => RULE_SUPPORT,
            Rule::Straddle => RULE_STRADDLE,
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
        fine_prefiltered: t.levels[level].prefiltered.is_some() as u32,
        threshold: s.sampling.adaptive().map_or(0.0, |a| a.threshold),
    };
    let groups = Groups::Grid(groups(fine.width, rows.count));
    f.dispatch(rec, step, (PassKind::Refine, level), bytemuck::bytes_of(&push), groups)
}
