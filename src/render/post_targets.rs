//! What the baselines keep besides the screen: fxaa and upscale trace into `pre` images and their pass writes the screen; the edge upscaler's EASU
//! writes `easu` for the sharpening; selective supersampling lists pixels (in the frame's trace
//! list) and stores their supersamples.

use crate::gpu::{Buffer, Format, Image};
use crate::sampling::{memory, FramePlan, Post};
use anyhow::Result;

pub(crate) struct PostTargets {
    /// fxaa, upscale: the traced frame before the pass (radiance, display), at level 0's size.
    pub pre: Option<(Image, Image)>,
    /// upscale, edge: EASU's output, the sharpening's input.
    pub easu: Option<Image>,
    /// selective: the supersamples of the listed pixels, in list order.
    pub samples: Option<Buffer>,
}

type MakeImage<'a> = &'a dyn Fn(&str, u32, u32, Format) -> Result<Image>;
type MakeBuffer<'a> = &'a dyn Fn(&str, u64) -> Result<Buffer>;

impl PostTargets {
    /// The images and buffers (their sets are `passes/post.rs`').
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
        Ok(PostTargets { pre, easu, samples })
    }

    /// The radiance and display images the level-0 trace writes (its `screen_*` bindings).
    pub fn trace_outputs<'a>(&'a self, radiance: &'a Image, display: &'a Image) -> (&'a Image, &'a Image) {
        match &self.pre {
            Some((r, d)) => (r, d),
            None => (radiance, display),
        }
    }

    pub fn bytes(&self) -> u64 {
        let image = |i: &Image| u64::from(i.width) * u64::from(i.height) * i.format.texel_bytes();
        self.pre.as_ref().map_or(0, |(r, d)| image(r) + image(d))
            + self.easu.as_ref().map_or(0, image)
            + self.samples.as_ref().map_or(0, |b| b.size)
    }
}
