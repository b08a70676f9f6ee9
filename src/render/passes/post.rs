//! Recording the passes of the baselines: fxaa, upscale (+ sharpen), checkerboard,
//! selective supersampling. Each is compute in the same frame as the paper's methods, timed per
//! pass, its rays counted like any trace.

use super::trace::push as trace_push;
use super::{begin, groups, max_groups_x, FrameContext};
use crate::gpu::Recorder;
use crate::layout::{DispatchArgs, PostPush, OUTPUT_SCREEN, TRACE_CHECKER, TRACE_SAMPLES};
use crate::sampling::{Post, Rows, Scheme, Step, Upscale};
use anyhow::{Context, Result};

/// How the level-0 trace of a baseline writes its outputs: (BGRA display bytes, radiance too).
/// fxaa and upscale trace into images their own pass reads (R, G, B order, radiance always);
/// the others write the screen.
pub(in crate::render) fn trace_output_flags(f: &FrameContext) -> (bool, bool) {
    match f.targets.plan.post {
        Post::Fxaa | Post::Upscale { .. } => (false, true),
        Post::Checkerboard => (f.bgra, true),
        Post::None | Post::Selective { .. } => (f.bgra, f.radiance),
    }
}

pub(super) fn record(rec: &mut Recorder, f: &FrameContext, step: Step) -> Result<()> {
    let (p, t, s) = (f.pipelines, f.targets, f.settings);
    let level = t.plan.levels[0];
    let samples = match t.plan.post {
        Post::Selective { samples } => samples,
        _ => 1,
    };
    // The upscaler's factor and sharpness (unused by the other post passes).
    let upscale = match s.sampling.scheme {
        Scheme::Upscale(u) => u,
        _ => Upscale::DEFAULT,
    };
    let push = PostPush {
        screen: [s.width, s.height],
        source: [level.width, level.height],
        scale: upscale.scale,
        exposure: s.exposure,
        param: 0.0,
        mode: 0,
        sample_count: samples,
        write_radiance: f.radiance as u32,
        max_groups_x: max_groups_x(rec),
        bgra: f.bgra as u32,
    };
    let first = || t.post.first.as_ref().context("the baseline's descriptor set");
    let second = || t.post.second.as_ref().context("the baseline's second descriptor set");
    let screen = groups(s.width, s.height);
    match step {
        Step::Fxaa => {
            begin(rec, step)?;
            rec.dispatch(&p.fxaa, first()?, bytemuck::bytes_of(&push), screen);
        }
        Step::Upscale => {
            let edge = matches!(t.plan.post, Post::Upscale { edge: true });
            begin(rec, step)?;
            rec.dispatch(&p.upscale, first()?, bytemuck::bytes_of(&PostPush { mode: edge as u32, ..push }), screen);
        }
        Step::Sharpen => {
            begin(rec, step)?;
            rec.dispatch(
                &p.sharpen,
                second()?,
                bytemuck::bytes_of(&PostPush { param: upscale.sharpness, ..push }),
                screen,
            );
        }
        Step::TraceCheckerboard => {
            let mut tp = trace_push(&level, 0, TRACE_CHECKER, Rows::all(level.height), 0);
            tp.output_kind = OUTPUT_SCREEN;
            (tp.bgra, tp.write_radiance) = {
                let (b, r) = trace_output_flags(f);
                (b as u32, r as u32)
            };
            begin(rec, step)?;
            rec.dispatch(&p.trace, &t.levels[0].trace_set, bytemuck::bytes_of(&tp), groups(level.width, level.height));
        }
        Step::Reconstruct => {
            begin(rec, step)?;
            // It reads the traced radiance whether or not the frame reads it back.
            rec.dispatch(&p.reconstruct, first()?, bytemuck::bytes_of(&PostPush { write_radiance: 1, ..push }), screen);
        }
        Step::Mask => {
            let args = t.args.as_ref().context("selective without dispatch arguments")?;
            let empty = DispatchArgs { x: 0, y: 0, z: 1, count: 0 };
            rec.update(args, 0, bytemuck::cast_slice(&[empty, empty]));
            rec.barrier();
            begin(rec, step)?;
            rec.dispatch(
                &p.mask,
                first()?,
                bytemuck::bytes_of(&PostPush { param: s.sampling.threshold().unwrap_or(0.0), ..push }),
                screen,
            );
        }
        Step::TraceSamples => {
            let mut tp = trace_push(&level, 1, TRACE_SAMPLES, Rows::all(level.height), 0);
            tp.sample_count = samples;
            let args = t.args.as_ref().context("selective without dispatch arguments")?;
            begin(rec, step)?;
            rec.dispatch_indirect(&p.trace, &t.levels[0].trace_set, bytemuck::bytes_of(&tp), args, 0);
        }
        Step::Combine => {
            let args = t.args.as_ref().context("selective without dispatch arguments")?;
            begin(rec, step)?;
            rec.dispatch_indirect(&p.combine, second()?, bytemuck::bytes_of(&push), args, 16);
        }
        _ => anyhow::bail!("{step:?} is not a baseline's pass"),
    }
    Ok(())
}
