//! The passes of the baselines: fxaa, upscale (+ sharpen), checkerboard's reconstruction,
//! selective supersampling's mask and combine (their traces are the trace module's). Each is
//! compute in the same frame as the paper's methods, timed per pass, its rays counted like any
//! trace. Their images are `render/post_targets.rs`'; their pipelines and sets are here.

use super::{groups, max_groups_x, not_mine, FrameContext, Groups, PassModule};
use crate::gpu::{Binding, Buffer, Recorder};
use crate::layout::{DispatchArgs, PostPush};
use crate::render::pass::PassKind;
use crate::render::pipelines::{PipelineContext, PipelineEntry};
use crate::render::sets::{SetKey, Sets};
use crate::render::targets::{Shared, Targets};
use crate::sampling::{Post, Scheme, Step, Upscale};
use crate::shaders;
use anyhow::{Context, Result};

use PassKind as K;

pub(super) const MODULE: PassModule = PassModule {
    kinds: &[K::Fxaa, K::Upscale, K::Sharpen, K::Reconstruct, K::Mask, K::Combine],
    pipelines,
    sets,
    record,
};

fn pipelines(ctx: &PipelineContext) -> Vec<PipelineEntry> {
    [
        (K::Fxaa, "fxaa", shaders::FXAA),
        (K::Upscale, "upscale", shaders::UPSCALE),
        (K::Sharpen, "sharpen", shaders::SHARPEN),
        (K::Reconstruct, "reconstruct", shaders::RECONSTRUCT),
        (K::Mask, "mask", shaders::MASK),
        (K::Combine, "combine", shaders::COMBINE),
    ]
    .into_iter()
    .map(|(kind, name, spirv)| ctx.create::<PostPush>(kind, name, spirv, &[]))
    .collect()
}

/// The sets of the frame's baseline, if it is one.
fn sets(sh: &Shared, t: &Targets, sets: &mut Sets) -> Result<()> {
    let img = Binding::Image;
    let (radiance, display) = (img(&t.radiance), img(&t.display));
    let mut add = |kind: PassKind, bindings: &[(&str, Binding)]| -> Result<()> {
        let set = sh.gpu.create_descriptor_set(kind.name(), sh.pipelines.get(kind)?, bindings)?;
        sets.add(SetKey::whole(kind), set)
    };
    let pre = || t.post.pre.as_ref().context("fxaa/upscale without its traced frame");
    match t.plan.post {
        Post::None => {}
        Post::Fxaa => {
            let (r, d) = pre()?;
            add(
                K::Fxaa,
                &[
                    ("pre_radiance", img(r)),
                    ("pre_display", img(d)),
                    ("screen_radiance", radiance),
                    ("screen_display", display),
                ],
            )?;
        }
        Post::Upscale { edge } => {
            let (r, d) = pre()?;
            let easu = || t.post.easu.as_ref().context("the edge upscaler without EASU's image");
            let out = if edge { easu()? } else { &t.display };
            add(
                K::Upscale,
                &[
                    ("pre_radiance", img(r)),
                    ("pre_display", img(d)),
                    ("screen_radiance", radiance),
                    ("out_display", img(out)),
                ],
            )?;
            if edge {
                add(K::Sharpen, &[("in_display", img(out)), ("screen_display", display)])?;
            }
        }
        Post::Checkerboard => add(K::Reconstruct, &[("screen_radiance", radiance), ("screen_display", display)])?,
        Post::Selective { .. } => {
            let list = Binding::Storage(t.list.as_ref().context("selective without its list")?);
            let args = Binding::Storage(t.args.as_ref().context("selective without its dispatch arguments")?);
            let samples = t.post.samples.as_ref().context("selective without its supersamples")?;
            add(K::Mask, &[("screen_display", display), ("List", list), ("Args", args)])?;
            let samples = Binding::Storage(samples);
            add(
                K::Combine,
                &[
                    ("screen_radiance", radiance),
                    ("screen_display", display),
                    ("List", list),
                    ("Args", args),
                    ("Samples", samples),
                ],
            )?;
        }
    }
    Ok(())
}

fn record(rec: &mut Recorder, f: &FrameContext, step: Step) -> Result<()> {
    let push = base_push(rec, f);
    match step {
        Step::Fxaa => screen_pass(rec, f, step, K::Fxaa, &push),
        Step::Upscale => {
            let edge = matches!(f.targets.plan.post, Post::Upscale { edge: true });
            screen_pass(rec, f, step, K::Upscale, &PostPush { mode: edge as u32, ..push })
        }
        Step::Sharpen => {
            let push = PostPush { param: upscale_params(f).sharpness, ..push };
            screen_pass(rec, f, step, K::Sharpen, &push)
        }
        // It reads the traced radiance whether or not the frame reads it back.
        Step::Reconstruct => screen_pass(rec, f, step, K::Reconstruct, &PostPush { write_radiance: 1, ..push }),
        Step::Mask => mask(rec, f, &push),
        Step::Combine => combine(rec, f, &push),
        _ => not_mine("baseline", step),
    }
}

/// The number of supersamples a selective pixel takes (1 for the other baselines).
pub(super) fn selective_samples(f: &FrameContext) -> u32 {
    match f.targets.plan.post {
        Post::Selective { samples } => samples,
        _ => 1,
    }
}

fn upscale_params(f: &FrameContext) -> Upscale {
    match f.settings.sampling.scheme {
        Scheme::Upscale(u) => u,
        _ => Upscale::DEFAULT,
    }
}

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

/// A pass with one invocation a screen pixel.
fn screen_pass(rec: &mut Recorder, f: &FrameContext, step: Step, kind: PassKind, push: &PostPush) -> Result<()> {
    let groups = Groups::Grid(groups(f.settings.width, f.settings.height));
    f.dispatch(rec, step, (kind, 0), bytemuck::bytes_of(push), groups)
}

pub(super) fn selective_args<'a>(f: &FrameContext<'a>) -> Result<&'a Buffer> {
    f.targets.args.as_ref().context("selective without dispatch arguments")
}

/// selective: the list starts empty (the clear is not part of the pass's time).
fn mask(rec: &mut Recorder, f: &FrameContext, push: &PostPush) -> Result<()> {
    let args = selective_args(f)?;
    let empty = DispatchArgs { x: 0, y: 0, z: 1, count: 0 };
    rec.update(args, 0, bytemuck::cast_slice(&[empty, empty]));
    rec.barrier();
    let push = PostPush { param: f.settings.sampling.threshold().unwrap_or(0.0), ..*push };
    screen_pass(rec, f, Step::Mask, K::Mask, &push)
}

fn combine(rec: &mut Recorder, f: &FrameContext, push: &PostPush) -> Result<()> {
    let args = selective_args(f)?;
    f.dispatch(rec, Step::Combine, (K::Combine, 0), bytemuck::bytes_of(push), Groups::Indirect(args, 16))
}
