//! Recording the passes of the baselines: fxaa, upscale (+ sharpen), checkerboard,
//! selective supersampling. Each is compute in the same frame as the paper's methods, timed per
//! pass, its rays counted like any trace.

use super::trace::push as trace_push;
use super::{begin, groups, max_groups_x, FrameContext};
use crate::gpu::{Buffer, DescriptorSet, Recorder};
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
    let push = base_push(rec, f);
    match step {
        Step::Fxaa => fxaa(rec, f, &push),
        Step::Upscale => upscale(rec, f, &push),
        Step::Sharpen => sharpen(rec, f, &push),
        Step::TraceCheckerboard => trace_checkerboard(rec, f),
        Step::Reconstruct => reconstruct(rec, f, &push),
        Step::Mask => mask(rec, f, &push),
        Step::TraceSamples => trace_samples(rec, f),
        Step::Combine => combine(rec, f, &push),
        _ => anyhow::bail!("{step:?} is not a baseline's pass"),
    }
}

/// Selective supersampling's samples a flagged pixel (1 for the other baselines).
fn selective_samples(f: &FrameContext) -> u32 {
    match f.targets.plan.post {
        Post::Selective { samples } => samples,
        _ => 1,
    }
}

/// The upscaler's factor and sharpness (unused by the other post passes).
fn upscale_params(f: &FrameContext) -> Upscale {
    match f.settings.sampling.scheme {
        Scheme::Upscale(u) => u,
        _ => Upscale::DEFAULT,
    }
}

/// The push constants every post pass starts from; each step overrides what is its own.
fn base_push(rec: &Recorder, f: &FrameContext) -> PostPush {
    let s = f.settings;
    let level = f.targets.plan.levels[0];
    PostPush {
        screen: [s.width, s.height],
        source: [level.width, level.height],
        scale: upscale_params(f).scale,
        exposure: s.exposure,
        param: 0.0,
        mode: 0,
        sample_count: selective_samples(f),
        write_radiance: f.radiance as u32,
        max_groups_x: max_groups_x(rec),
        bgra: f.bgra as u32,
    }
}

fn first_set<'a>(f: &FrameContext<'a>) -> Result<&'a DescriptorSet> {
    f.targets.post.first.as_ref().context("the baseline's descriptor set")
}

fn second_set<'a>(f: &FrameContext<'a>) -> Result<&'a DescriptorSet> {
    f.targets.post.second.as_ref().context("the baseline's second descriptor set")
}

/// The post passes that run per screen pixel.
fn screen_groups(f: &FrameContext) -> [u32; 3] {
    groups(f.settings.width, f.settings.height)
}

/// Selective's dispatch arguments: the mask's pixel list sizes the trace and the combine.
fn selective_args<'a>(f: &FrameContext<'a>) -> Result<&'a Buffer> {
    f.targets.args.as_ref().context("selective without dispatch arguments")
}

fn fxaa(rec: &mut Recorder, f: &FrameContext, push: &PostPush) -> Result<()> {
    begin(rec, Step::Fxaa)?;
    rec.dispatch(&f.pipelines.fxaa, first_set(f)?, bytemuck::bytes_of(push), screen_groups(f));
    Ok(())
}

fn upscale(rec: &mut Recorder, f: &FrameContext, push: &PostPush) -> Result<()> {
    let edge = matches!(f.targets.plan.post, Post::Upscale { edge: true });
    begin(rec, Step::Upscale)?;
    let push = PostPush { mode: edge as u32, ..*push };
    rec.dispatch(&f.pipelines.upscale, first_set(f)?, bytemuck::bytes_of(&push), screen_groups(f));
    Ok(())
}

fn sharpen(rec: &mut Recorder, f: &FrameContext, push: &PostPush) -> Result<()> {
    begin(rec, Step::Sharpen)?;
    let push = PostPush { param: upscale_params(f).sharpness, ..*push };
    rec.dispatch(&f.pipelines.sharpen, second_set(f)?, bytemuck::bytes_of(&push), screen_groups(f));
    Ok(())
}

fn trace_checkerboard(rec: &mut Recorder, f: &FrameContext) -> Result<()> {
    let level = f.targets.plan.levels[0];
    let mut tp = trace_push(&level, 0, TRACE_CHECKER, Rows::all(level.height), 0);
    tp.output_kind = OUTPUT_SCREEN;
    (tp.bgra, tp.write_radiance) = {
        let (b, r) = trace_output_flags(f);
        (b as u32, r as u32)
    };
    begin(rec, Step::TraceCheckerboard)?;
    let set = &f.targets.levels[0].trace_set;
    rec.dispatch(&f.pipelines.trace, set, bytemuck::bytes_of(&tp), groups(level.width, level.height));
    Ok(())
}

fn reconstruct(rec: &mut Recorder, f: &FrameContext, push: &PostPush) -> Result<()> {
    begin(rec, Step::Reconstruct)?;
    // It reads the traced radiance whether or not the frame reads it back.
    let push = PostPush { write_radiance: 1, ..*push };
    rec.dispatch(&f.pipelines.reconstruct, first_set(f)?, bytemuck::bytes_of(&push), screen_groups(f));
    Ok(())
}

fn mask(rec: &mut Recorder, f: &FrameContext, push: &PostPush) -> Result<()> {
    let args = selective_args(f)?;
    let empty = DispatchArgs { x: 0, y: 0, z: 1, count: 0 };
    rec.update(args, 0, bytemuck::cast_slice(&[empty, empty]));
    rec.barrier();
    begin(rec, Step::Mask)?;
    let push = PostPush { param: f.settings.sampling.threshold().unwrap_or(0.0), ..*push };
    rec.dispatch(&f.pipelines.mask, first_set(f)?, bytemuck::bytes_of(&push), screen_groups(f));
    Ok(())
}

fn trace_samples(rec: &mut Recorder, f: &FrameContext) -> Result<()> {
    let level = f.targets.plan.levels[0];
    let mut tp = trace_push(&level, 1, TRACE_SAMPLES, Rows::all(level.height), 0);
    tp.sample_count = selective_samples(f);
    let args = selective_args(f)?;
    begin(rec, Step::TraceSamples)?;
    rec.dispatch_indirect(&f.pipelines.trace, &f.targets.levels[0].trace_set, bytemuck::bytes_of(&tp), args, 0);
    Ok(())
}

fn combine(rec: &mut Recorder, f: &FrameContext, push: &PostPush) -> Result<()> {
    let args = selective_args(f)?;
    begin(rec, Step::Combine)?;
    rec.dispatch_indirect(&f.pipelines.combine, second_set(f)?, bytemuck::bytes_of(push), args, 16);
    Ok(())
}
