//! Recording a frame: its uniforms and counters reset, then each step of the plan as one timed
//! pass (`pass.rs` names it) followed by a barrier. Each kind of pass has its module here, which
//! owns everything of it but its shader and its place in the plan: its pipelines, the descriptor
//! sets it binds for a frame's shape, its push constants and its dispatch. The modules are
//! trace, decide (with the remembered flags), cover, refine, resolve, temporal, and the
//! baselines' passes (post); `MODULES` lists them, and a step is recorded by the module that
//! claims its kind.

mod cover;
mod decide;
mod post;
mod refine;
mod resolve;
mod temporal;
mod trace;
mod view;

pub(crate) use decide::metric_code;
pub(crate) use trace::shading_constants;

use super::pass::{PassId, PassKind};
use super::pipelines::{PipelineContext, PipelineEntry, Pipelines};
use super::sets::{SetKey, Sets};
use super::targets::{Shared, Targets};
use super::RenderSettings;
use crate::gpu::{Buffer, Recorder};
use crate::layout::{FrameUniforms, GpuSupportClass, TemporalPush};
use crate::sampling::lattice::{reach, support_table, SUPPORT_CLASSES};
use crate::sampling::{bits, FramePlan, Step};
use anyhow::{Context, Result};

/// A kind of pass as its module provides it: the kinds of pass it records, the pipelines it
/// records with (made once per renderer), the descriptor sets it binds for a frame's shape (made
/// with the frame's targets) and the recording of a step of one of its kinds.
pub(super) struct PassModule {
    pub kinds: &'static [PassKind],
    pub pipelines: fn(&PipelineContext) -> Vec<PipelineEntry>,
    pub sets: fn(&Shared, &Targets, &mut Sets) -> Result<()>,
    pub record: fn(&mut Recorder, &FrameContext, Step) -> Result<()>,
}

/// Every pass module. Each kind of pass is claimed by exactly one (a test checks it).
const MODULES: &[PassModule] = &[
    trace::MODULE,
    decide::MODULE,
    cover::MODULE,
    refine::MODULE,
    resolve::MODULE,
    temporal::MODULE,
    post::MODULE,
    view::MODULE,
];

/// Every module's pipelines.
pub(super) fn pipelines(ctx: &PipelineContext) -> Result<Pipelines> {
    let entries: Result<Vec<_>> = MODULES.iter().flat_map(|m| (m.pipelines)(ctx)).collect();
    Pipelines::new(entries?)
}

/// Every module's descriptor sets for the frame shape of `targets` (whose resources all exist).
pub(super) fn sets(shared: &Shared, targets: &Targets) -> Result<Sets> {
    let mut sets = Sets::default();
    for m in MODULES {
        (m.sets)(shared, targets, &mut sets)?;
    }
    Ok(sets)
}

fn module_of(kind: PassKind) -> Result<&'static PassModule> {
    let found = MODULES.iter().find(|m| m.kinds.contains(&kind));
    found.with_context(|| format!("no pass module records the {kind:?} pass"))
}

/// What recording a frame reads.
pub(super) struct FrameContext<'a> {
    pub pipelines: &'a Pipelines,
    pub targets: &'a Targets,
    pub settings: &'a RenderSettings,
    /// The display image is copied to a BGRA swapchain.
    pub bgra: bool,
    /// The linear radiance is read back (or blended with history): the passes that make the
    /// screen write it.
    pub radiance: bool,
    /// Temporal frames: the temporal pass's push constants.
    pub temporal: Option<TemporalPush>,
    /// World triangles (the coverage pass's invocations).
    pub triangle_count: u32,
    /// The decisions' hysteresis this frame (0 when there is no previous decision to keep).
    pub hysteresis: f32,
    /// This frame's support tables, computed once for the refinements, the resolve and the
    /// block maps.
    pub supports: Supports,
}

/// The frame's commands: uniforms and counters reset, the plan's steps with a barrier after each.
pub(super) fn record_frame(
    rec: &mut Recorder,
    f: &FrameContext,
    uniforms: &FrameUniforms,
    frame_ubo: &Buffer,
    counters: &Buffer,
) -> Result<()> {
    rec.barrier(); // after the frame before it on the queue, which used the same images
    rec.update(frame_ubo, 0, bytemuck::bytes_of(uniforms));
    rec.fill(counters, 0);
    if let Some(table) = &f.targets.support {
        rec.update(table, 0, bytemuck::cast_slice(&f.supports.table));
    }
    // Decisions and refinements set their bits with atomic ORs.
    for lt in &f.targets.levels {
        for bits in [&lt.traced, &lt.flags, &lt.block_bits].into_iter().flatten() {
            rec.fill(bits, 0);
        }
    }
    rec.barrier();
    for step in &f.targets.plan.steps {
        record_step(rec, f, *step)?;
        rec.end_pass();
        rec.barrier();
    }
    Ok(())
}

/// One step's pass, opened (after any commands the pass needs before its timing starts) by the
/// module that records it.
fn record_step(rec: &mut Recorder, f: &FrameContext, step: Step) -> Result<()> {
    (module_of(PassId::of(step).kind)?.record)(rec, f, step)
}

/// The workgroups a pass dispatches: a grid, or the arguments a pass before it wrote (buffer,
/// byte offset).
enum Groups<'b> {
    Grid([u32; 3]),
    Indirect(&'b Buffer, u64),
}

impl FrameContext<'_> {
    /// What DecidePush and CoverPush call `history`: 0 but on temporal frames with a previous
    /// frame's history (what the decisions and coverage read), there the frames that complete a
    /// still pixel's.
    fn history_push(&self) -> u32 {
        self.temporal.as_ref().filter(|t| t.history_valid != 0).map_or(0, |t| t.history_frames)
    }

    /// Opens `step`'s pass and dispatches the pipeline of `kind` with its set for `level`.
    fn dispatch(
        &self,
        rec: &mut Recorder,
        step: Step,
        (kind, level): (PassKind, usize),
        push: &[u8],
        groups: Groups,
    ) -> Result<()> {
        let (pipeline, set) = (self.pipelines.get(kind)?, self.targets.sets.get(SetKey::at(kind, level))?);
        begin(rec, step)?;
        match groups {
            Groups::Grid(g) => rec.dispatch(pipeline, set, push, g),
            Groups::Indirect(args, offset) => rec.dispatch_indirect(pipeline, set, push, args, offset),
        }
        Ok(())
    }
}

/// Opens `step`'s timed pass.
fn begin(rec: &mut Recorder, step: Step) -> Result<()> {
    rec.begin_pass(&PassId::of(step).name())
}

/// The reach of the supports of the level after `level` into it, and that finer level's 8×8
/// blocks: what a flag of `level` marks in its block map (shaders/flags.glsl).
fn block_map_of(f: &FrameContext, level: usize) -> (i32, [u32; 2]) {
    let fine = &f.targets.plan.levels[level + 1];
    (f.supports.reach[level], [bits::blocks(fine.width), bits::blocks(fine.height)])
}

/// A frame's support tables: every refined level's classes, at SUPPORT_CLASSES a level (level
/// 0's are unused), and `reach[l]`, how far level l + 1's supports reach into level l.
pub(super) struct Supports {
    table: Vec<GpuSupportClass>,
    reach: Vec<i32>,
}

pub(super) fn supports(plan: &FramePlan) -> Supports {
    let mut table = vec![GpuSupportClass::default(); SUPPORT_CLASSES];
    let mut reaches = Vec::with_capacity(plan.levels.len().saturating_sub(1));
    for w in plan.levels.windows(2) {
        let classes = support_table(&w[1], &w[0]);
        table.extend(classes.iter().map(|c| c.gpu()));
        reaches.push(reach(&classes));
    }
    Supports { table, reach: reaches }
}

/// The device's limit on workgroups along x (the trace list's indirect dispatch stays within it).
fn max_groups_x(rec: &Recorder) -> u32 {
    rec.gpu().limits.max_compute_work_group_count[0].clamp(1, 65535)
}

/// Workgroups of 8×8 over a w×h grid.
pub(crate) fn groups(w: u32, h: u32) -> [u32; 3] {
    [w.div_ceil(8), h.div_ceil(8), 1]
}

/// A step a module was given that is not one of its kinds (a bug in `MODULES` or `PassId::of`).
fn not_mine(module: &str, step: Step) -> Result<()> {
    anyhow::bail!("{step:?} is not a {module} pass")
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Each kind of pass is recorded by exactly one module, so no step is recorded twice or
    /// falls through.
    #[test]
    fn every_pass_kind_has_exactly_one_module() {
        for &kind in PassKind::ALL {
            let claims = MODULES.iter().filter(|m| m.kinds.contains(&kind)).count();
            assert_eq!(claims, 1, "{kind:?} is claimed by {claims} modules");
        }
        let claimed: usize = MODULES.iter().map(|m| m.kinds.len()).sum();
        assert_eq!(claimed, PassKind::ALL.len(), "a module claims a kind twice");
    }
}
