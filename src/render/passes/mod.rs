//! Recording a frame: its uniforms and counters reset, then each step of the plan as one timed
//! pass (`pass.rs` names it) followed by a barrier. Each kind of pass has its module here, which
//! assembles its push constants from the plan and the settings and records its dispatch:
//! trace, decide (with the remembered flags), cover, refine, resolve, temporal, and the
//! baselines' passes (post).

mod cover;
mod decide;
mod post;
mod refine;
mod resolve;
mod temporal;
mod trace;

pub(crate) use decide::metric_code;

use super::pass::PassId;
use super::pipelines::Pipelines;
use super::targets::Targets;
use super::RenderSettings;
use crate::gpu::{Buffer, Recorder};
use crate::layout::{FrameUniforms, GpuSupportClass, TemporalPush};
use crate::sampling::lattice::{reach, support_table, SUPPORT_CLASSES};
use crate::sampling::{bits, FramePlan, Step};
use anyhow::Result;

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
    match step {
        Step::TraceAll { level, rows } => trace::all(rec, f, step, level, rows),
        Step::TraceMarked { level, rows } => trace::marked(rec, f, step, level, rows),
        Step::PixelHits => trace::pixel_hits(rec, f, step),
        Step::Decide { level } => decide::decide(rec, f, step, level),
        Step::Remember { level } => decide::remember(rec, f, step, level),
        Step::Cover { level } => cover::record(rec, f, step, level),
        Step::Refine { level, rows } => refine::record(rec, f, step, level, rows),
        Step::Resolve { rows } => resolve::record(rec, f, step, rows),
        Step::HistoryCheck | Step::Temporal => temporal::record(rec, f, step),
        Step::Fxaa
        | Step::Upscale
        | Step::Sharpen
        | Step::TraceCheckerboard
        | Step::Reconstruct
        | Step::Mask
        | Step::TraceSamples
        | Step::Combine => post::record(rec, f, step),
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
