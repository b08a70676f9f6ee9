//! What a finished frame returns: its images and what it cost (counters per level, GPU time per
//! pass).

use super::pass::{pass_times, PassId, PassKind, PassTime};
use crate::gpu::PassTiming;
use crate::image_io::Rgba8Image;
use crate::layout::Counters;
use crate::sampling::CountedLevel;

/// Counters and timing of one level.
#[derive(Clone, Debug, serde::Serialize)]
pub struct LevelStats {
    pub level: u32,
    pub width: u32,
    pub height: u32,
    pub samples: u64,
    /// Samples whose rays were shot at this level (level 0: all).
    pub traced: u64,
    pub rays: u64,
    /// GPU time of this level's passes (refinement with its decision, trace).
    pub gpu_ms: f64,
}

/// What a frame cost.
#[derive(Clone, Debug, serde::Serialize)]
pub struct FrameStats {
    /// The screen's size.
    pub width: u32,
    pub height: u32,
    /// Total rays traced (primary, shadow, secondary), from GPU counters.
    pub rays: u64,
    /// Ray paths started (samples traced), from GPU counters.
    pub samples_traced: u64,
    /// Host time from recording the frame to having its results (with other frames in flight,
    /// the latency of this one, not the loop's frame interval).
    pub frame_ms: f64,
    /// GPU time of each pass (strips of the same pass summed), from timestamps; empty when the
    /// device has no timestamps (`gpu_timing` false).
    pub passes: Vec<PassTime>,
    pub gpu_timing: bool,
    /// Coarsest first.
    pub levels: Vec<LevelStats>,
    /// GPU memory of the frame's sample stores (`sampling::memory`).
    pub level_bytes: u64,
    /// Node visits and triangle tests, from a renderer that counts them
    /// (`Renderer::counting_traversal`) on the compute BVH; absent otherwise.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub traversal: Option<TraversalCounts>,
}

/// What the compute BVH's traversal did over a frame's rays (primary, shadow and secondary).
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize)]
pub struct TraversalCounts {
    /// Nodes fetched, interior and leaf.
    pub node_visits: u64,
    /// Ray/triangle tests in the leaves.
    pub triangle_tests: u64,
}

impl TraversalCounts {
    /// The sums over every level's counters.
    pub(super) fn of(counters: &[Counters]) -> TraversalCounts {
        TraversalCounts {
            node_visits: counters.iter().map(Counters::node_visits).sum(),
            triangle_tests: counters.iter().map(Counters::triangle_tests).sum(),
        }
    }

    /// Per ray of `rays` (0 when there were none).
    pub fn per_ray(&self, rays: u64) -> (f64, f64) {
        let n = rays.max(1) as f64;
        (self.node_visits as f64 / n, self.triangle_tests as f64 / n)
    }
}

impl FrameStats {
    /// Sum of every pass's GPU time.
    pub fn gpu_ms(&self) -> f64 {
        self.passes.iter().map(|p| p.gpu_ms).sum()
    }

    /// Sum of the trace passes' GPU time.
    pub fn trace_ms(&self) -> f64 {
        self.passes.iter().filter(|p| p.id.kind == PassKind::Trace).map(|p| p.gpu_ms).sum()
    }
}

/// A rendered frame: the tone-mapped image, the linear radiance behind it, and its cost.
pub struct Frame {
    pub image: Rgba8Image,
    /// Linear radiance per screen pixel (RGBA32F, A = 1).
    pub hdr: Vec<[f32; 4]>,
    /// With temporal reuse, the frames each pixel's history holds after this frame (1: this
    /// frame alone, its history rejected or none yet); empty without reuse.
    pub history_frames: Vec<u32>,
    pub stats: FrameStats,
}

/// What a submitted frame copies back to the host when it finishes.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Readback {
    /// The tone-mapped image.
    pub display: bool,
    /// The linear radiance.
    pub radiance: bool,
}

impl Readback {
    pub const NONE: Readback = Readback { display: false, radiance: false };
    pub const DISPLAY: Readback = Readback { display: true, radiance: false };
    pub const ALL: Readback = Readback { display: true, radiance: true };
}

/// A finished frame: its statistics and whatever it was asked to copy back.
pub struct Finished {
    pub stats: FrameStats,
    pub image: Option<Rgba8Image>,
    pub hdr: Option<Vec<[f32; 4]>>,
    /// `Frame::history_frames`, read with the radiance.
    pub history_frames: Vec<u32>,
}

impl Finished {
    /// The frame of a finished submission that read back everything (`Readback::ALL`).
    pub fn into_frame(self) -> anyhow::Result<Frame> {
        use anyhow::Context;
        Ok(Frame {
            image: self.image.context("display read-back")?,
            hdr: self.hdr.context("radiance read-back")?,
            history_frames: self.history_frames,
            stats: self.stats,
        })
    }
}

/// A frame's statistics from its levels' counters and its passes' timestamps (`timings`, one
/// per pass of `passes` in order; empty without timestamps).
pub(super) fn frame_stats(
    levels: &[CountedLevel],
    counters: &[Counters],
    passes: &[PassId],
    timings: &[PassTiming],
    gpu_timing: bool,
    frame_ms: f64,
    level_bytes: u64,
) -> FrameStats {
    let ms: Vec<f64> = timings.iter().map(|t| t.gpu_ms).collect();
    let passes = pass_times(passes, &ms);
    let level_stats: Vec<LevelStats> = levels
        .iter()
        .enumerate()
        .map(|(l, level)| LevelStats {
            level: level.index,
            width: level.width,
            height: level.height,
            samples: level.samples,
            traced: u64::from(counters[l].samples),
            rays: counters[l].rays(),
            gpu_ms: passes.iter().filter(|p| p.id.level == Some(l as u32)).map(|p| p.gpu_ms).sum(),
        })
        .collect();
    FrameStats {
        width: 0,
        height: 0,
        rays: level_stats.iter().map(|l| l.rays).sum(),
        samples_traced: level_stats.iter().map(|l| l.traced).sum(),
        frame_ms,
        passes,
        gpu_timing,
        levels: level_stats,
        level_bytes,
        traversal: None,
    }
}
