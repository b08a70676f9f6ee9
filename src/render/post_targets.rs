//! What the baselines keep besides the screen, and their descriptor sets: fxaa and
//! upscale trace into `pre` images and their pass writes the screen; the edge upscaler's EASU
//! writes `easu` for the sharpening; selective supersampling lists pixels (in the frame's trace
//! list) and stores their supersamples.

use super::pipelines::Pipelines;
use crate::gpu::{Binding, Buffer, DescriptorSet, Format, Gpu, Image};
use crate::sampling::{memory, FramePlan, Post};
use anyhow::{Context, Result};

pub(crate) struct PostTargets {
    /// fxaa, upscale: the traced frame before the pass (radiance, display), at level 0's size.
    pub pre: Option<(Image, Image)>,
    /// upscale, edge: EASU's output, the sharpening's input.
    pub easu: Option<Image>,
    /// selective: the supersamples of the listed pixels, in list order.
    pub samples: Option<Buffer>,
    /// fxaa, upscale, reconstruct or mask.
    pub first: Option<DescriptorSet>,
    /// sharpen or combine.
    pub second: Option<DescriptorSet>,
}

/// The images and buffers the frame's screen and list already are (the sets bind them too).
pub(crate) struct Screen<'a> {
    pub radiance: &'a Image,
    pub display: &'a Image,
    pub list: Option<&'a Buffer>,
    pub args: Option<&'a Buffer>,
}

type MakeImage<'a> = &'a dyn Fn(&str, u32, u32, Format) -> Result<Image>;
type MakeBuffer<'a> = &'a dyn Fn(&str, u64) -> Result<Buffer>;

impl PostTargets {
    /// Nothing (a placeholder while the sets are made).
    pub fn empty() -> PostTargets {
        PostTargets { pre: None, easu: None, samples: None, first: None, second: None }
    }

    /// The images and buffers (sets come later, once the screen exists: `make_sets`).
    pub fn new(plan: &FramePlan, width: u32, height: u32, image: MakeImage, buffer: MakeBuffer) -> Result<PostTargets> {
        let l = &plan.levels[0];
        let pre = match plan.post {
            Post::Fxaa | Post::Upscale { .. } => Some((
                image("post.pre_radiance", l.width, l.height, Format::Rgba32Float)?,
                image("post.pre_display", l.width, l.height, Format::R32Uint)?,
            )),
            _ => None,
        };
        let easu = match plan.post {
            Post::Upscale { edge: true } => Some(image("post.easu", width, height, Format::R32Uint)?),
            _ => None,
        };
        let samples = match plan.post {
            Post::Selective { .. } => Some(buffer("post.supersamples", memory::supersample_bytes(plan))?),
            _ => None,
        };
        Ok(PostTargets { pre, easu, samples, ..PostTargets::empty() })
    }

    /// The radiance and display images the level-0 trace writes (its `screen_*` bindings).
    pub fn trace_outputs<'a>(&'a self, screen: &Screen<'a>) -> (&'a Image, &'a Image) {
        match &self.pre {
            Some((r, d)) => (r, d),
            None => (screen.radiance, screen.display),
        }
    }

    pub fn bytes(&self) -> u64 {
        let image = |i: &Image| u64::from(i.width) * u64::from(i.height) * i.format.texel_bytes();
        self.pre.as_ref().map_or(0, |(r, d)| image(r) + image(d))
            + self.easu.as_ref().map_or(0, image)
            + self.samples.as_ref().map_or(0, |b| b.size)
    }

    pub fn make_sets(&mut self, gpu: &Gpu, p: &Pipelines, plan: &FramePlan, screen: &Screen) -> Result<()> {
        let img = Binding::Image;
        let pre = || self.pre.as_ref().context("fxaa/upscale without its traced frame");
        match plan.post {
            Post::None => {}
            Post::Fxaa => {
                let (r, d) = pre()?;
                self.first = Some(gpu.create_descriptor_set(
                    "fxaa",
                    &p.fxaa,
                    &[
                        ("pre_radiance", img(r)),
                        ("pre_display", img(d)),
                        ("screen_radiance", img(screen.radiance)),
                        ("screen_display", img(screen.display)),
                    ],
                )?);
            }
            Post::Upscale { edge } => {
                let (r, d) = pre()?;
                let out = if edge {
                    self.easu.as_ref().context("the edge upscaler without EASU's image")?
                } else {
                    screen.display
                };
                self.first = Some(gpu.create_descriptor_set(
                    "upscale",
                    &p.upscale,
                    &[
                        ("pre_radiance", img(r)),
                        ("pre_display", img(d)),
                        ("screen_radiance", img(screen.radiance)),
                        ("out_display", img(out)),
                    ],
                )?);
                if edge {
                    self.second = Some(gpu.create_descriptor_set(
                        "sharpen",
                        &p.sharpen,
                        &[("in_display", img(out)), ("screen_display", img(screen.display))],
                    )?);
                }
            }
            Post::Checkerboard => {
                self.first = Some(gpu.create_descriptor_set(
                    "reconstruct",
                    &p.reconstruct,
                    &[("screen_radiance", img(screen.radiance)), ("screen_display", img(screen.display))],
                )?);
            }
            Post::Selective { .. } => {
                let list = screen.list.context("selective without its list")?;
                let args = screen.args.context("selective without its dispatch arguments")?;
                let samples = self.samples.as_ref().context("selective without its supersamples")?;
                self.first = Some(gpu.create_descriptor_set(
                    "mask",
                    &p.mask,
                    &[
                        ("screen_display", img(screen.display)),
                        ("List", Binding::Storage(list)),
                        ("Args", Binding::Storage(args)),
                    ],
                )?);
                self.second = Some(gpu.create_descriptor_set(
                    "combine",
                    &p.combine,
                    &[
                        ("screen_radiance", img(screen.radiance)),
                        ("screen_display", img(screen.display)),
                        ("List", Binding::Storage(list)),
                        ("Args", Binding::Storage(args)),
                        ("Samples", Binding::Storage(samples)),
                    ],
                )?);
            }
        }
        Ok(())
    }
}
