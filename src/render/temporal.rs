//! Reuse across frames (`--temporal`): what the renderer keeps between frames (the
//! previous camera, how many frames history holds), the per-frame lattice jitter, and the images
//! of the temporal pass (shaders/temporal.comp): this frame's and the previous frame's pixel
//! hits, and history before and after this frame's blend. The previous frame's images are copies
//! made at the end of each frame, so every frame binds the same sets.

use crate::gpu::{Format, Image, Recorder};
use crate::layout::{FrameUniforms, TemporalPush};
use anyhow::Result;

/// A still camera's history is a running mean over at most this many frames, the unjittered
/// first frame and the first 8 jitters (a balanced half of the 4×4 cycle); it is then complete
/// and frozen (shaders/common.glsl `HISTORY_FRAMES`). A finest pattern denser than 4 samples a
/// pixel completes with fewer: [`complete_frames`].
pub const MAX_FRAMES: u32 = crate::layout::HISTORY_FRAMES;

/// Finest-pattern samples a pixel's complete history holds at least: [`MAX_FRAMES`] frames of the
/// 4 samples of rgss and of the S = 2 lattice, the configuration the 9 frames were measured on.
pub const COMPLETE_SAMPLES: u32 = 4 * MAX_FRAMES;

/// The frames that complete a still pixel's history for a finest pattern of `samples` a pixel:
/// the fewest odd count (the unjittered frame, then mirrored pairs of jitters, which average to
/// the unshifted lattice) holding [`COMPLETE_SAMPLES`], at most [`MAX_FRAMES`] and more than a
/// moving pixel holds (`MOVING_FRAMES`: a moving pixel must never count as complete, or the
/// decision would stop refining in motion). N-rooks 8 takes 5 (40 samples), N-rooks 16 and the
/// lattice at S ≥ 4 take 3. Measured (still camera, 256², Cornell box and thin features):
/// N-rooks 8's frame 16 FLIP 1–4 % above nine frames', its rays a frame over frames 9–16 from
/// 0.38–0.67× classic's to 0.25× (docs/performance/motion.md).
pub fn complete_frames(samples: u32) -> u32 {
    let frames = COMPLETE_SAMPLES.div_ceil(samples.max(1));
    (frames | 1).clamp(crate::layout::MOVING_FRAMES + 1, MAX_FRAMES)
}

/// [`complete_frames`] for a frame's sampling: quad and tri by their finest pattern; classic,
/// ssaa and rgss keep [`MAX_FRAMES`], as they trace in full every frame (a shorter history would
/// only average fewer jitters).
pub fn complete_frames_of(sampling: &crate::sampling::SamplingSettings) -> u32 {
    sampling.adaptive().map_or(MAX_FRAMES, |_| complete_frames(sampling.finest_samples()))
}

/// What a renderer remembers between temporal frames.
#[derive(Clone, Copy, Debug, Default)]
pub struct History {
    /// Frames in a row whose camera was the frame before's (0 on the first frame after a reset
    /// and after a move).
    pub still: u64,
    /// The previous frame's camera, None before the first frame after a reset.
    pub previous: Option<FrameUniforms>,
}

impl History {
    /// The lattice shift of the frame this history is `after`: none on the first frame after a
    /// reset and wherever the camera moved, else `jitter` of the frames it has held still. In motion a
    /// jitter only costs: history there is short (variance-clipped, `MOVING_FRAMES` deep), so the
    /// shift never averages out and moves every edge by up to 3h/8 from frame to frame, which a
    /// frame without reuse does not do (orbit, 128², Cornell box, quad rgss τ 0.02: reuse's tPSNR
    /// 33.5 dB jittered, 34.8 dB not; docs/performance/motion.md).
    pub fn jitter(&self, spacing: f32) -> [f32; 2] {
        match self.still {
            0 => [0.0, 0.0],
            k => jitter(k - 1, spacing),
        }
    }

    /// The history after a frame with camera `now`.
    pub fn after(&self, now: FrameUniforms) -> History {
        let still = if self.previous.is_some_and(|p| same_view(&p, &now)) { self.still + 1 } else { 0 };
        History { still, previous: Some(now) }
    }
}

fn same_view(a: &FrameUniforms, b: &FrameUniforms) -> bool {
    (a.cam_eye, a.cam_right, a.cam_up, a.cam_forward) == (b.cam_eye, b.cam_right, b.cam_up, b.cam_forward)
}

/// The 4×4 grid points (a, b) of the jitter cycle in order: point pairs mirrored through the
/// centre, (a, b) then (3 − a, 3 − b), so every two consecutive frames average to the unshifted
/// lattice (a moving camera's short effective history stays centred); the four points nearest the
/// centre first, then the corners, then the rest.
const JITTER_ORDER: [[u8; 2]; 8] = [[1, 1], [2, 1], [0, 0], [3, 0], [2, 0], [3, 1], [1, 0], [0, 1]];

/// Frame k's lattice shift, in screen pixels: a point of the 4×4 grid across one finest spacing
/// h (offsets ±h/8, ±3h/8 a side) in `JITTER_ORDER`. Dyadic, so a nested lattice stays exact;
/// with S = 2 the 16 frames' finest samples are together the regular 8×8 grid of SSAA 8×8, of
/// which a still camera's history uses the first 8 with the rotated grid (then it is complete).
pub fn jitter(k: u64, spacing: f32) -> [f32; 2] {
    let k = k % 16;
    let [a, b] = JITTER_ORDER[(k / 2) as usize];
    let (a, b) = if k % 2 == 1 { (3 - a, 3 - b) } else { (a, b) };
    [a, b].map(|v| ((f32::from(v) + 0.5) / 4.0 - 0.5) * spacing)
}

/// The temporal pass's push constants for the frame that takes history `before` to `after`.
pub fn push(before: &History, after: &History, exposure: f32, bgra: bool, history_frames: u32) -> TemporalPush {
    let prev = before.previous.unwrap_or_default();
    TemporalPush {
        prev_eye: prev.cam_eye,
        prev_right: prev.cam_right,
        prev_up: prev.cam_up,
        prev_forward: prev.cam_forward,
        screen: after.previous.unwrap_or_default().screen,
        history_valid: before.previous.is_some() as u32,
        history_frames,
        exposure,
        bgra: bgra as u32,
        still: u32::try_from(after.still).unwrap_or(u32::MAX),
        ..Default::default()
    }
}

/// The temporal pass's images (its set is `passes/temporal.rs`').
pub(crate) struct TemporalTargets {
    pub hits_now: Image,
    pub hits_before: Image,
    pub history_now: Image,
    /// After the frame: its result (what a radiance read-back copies, count in alpha).
    pub history_before: Image,
    /// Frames of history each pixel keeps this frame, 0 where rejected (the decisions read it).
    pub frames: Image,
}

impl TemporalTargets {
    pub fn new(width: u32, height: u32, image: impl Fn(&str, u32, u32, Format) -> Result<Image>) -> Result<Self> {
        Ok(TemporalTargets {
            hits_now: image("temporal.hits_now", width, height, Format::Rgba32Uint)?,
            hits_before: image("temporal.hits_before", width, height, Format::Rgba32Uint)?,
            history_now: image("temporal.history_now", width, height, Format::Rgba32Float)?,
            history_before: image("temporal.history_before", width, height, Format::Rgba32Float)?,
            frames: image("temporal.history_frames", width, height, Format::R32Uint)?,
        })
    }

    /// Bytes of the five images (`sampling::memory`: W·H·68).
    pub fn bytes(&self) -> u64 {
        [&self.hits_now, &self.hits_before, &self.history_now, &self.history_before, &self.frames]
            .iter()
            .map(|i| u64::from(i.width) * u64::from(i.height) * i.format.texel_bytes())
            .sum()
    }

    /// This frame's pixel hits and history become the next frame's (after the blend).
    pub fn keep(&self, rec: &mut Recorder) {
        rec.copy_image(&self.hits_now, &self.hits_before);
        rec.copy_image(&self.history_now, &self.history_before);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn denser_finest_patterns_complete_history_in_fewer_odd_frames() {
        // 1, 4, 8, 16, 64 samples: classic, rgss and the S = 2 lattice, N-rooks 8, N-rooks 16 and the
        // S = 4 lattice, the S = 8 lattice (no fewer frames than a moving pixel holds, plus one).
        let frames: Vec<u32> = [1, 4, 8, 16, 64].map(complete_frames).to_vec();
        assert_eq!(frames, [MAX_FRAMES, MAX_FRAMES, 5, 3, 3]);
        for samples in 1..=256 {
            let f = complete_frames(samples);
            assert!(f % 2 == 1 && f <= MAX_FRAMES, "{samples} samples: {f} frames");
            assert!(f > crate::layout::MOVING_FRAMES, "{samples} samples: {f} frames, a moving pixel's count");
            assert!(f == MAX_FRAMES || f * samples >= COMPLETE_SAMPLES, "{samples} samples: {f} frames hold too few");
        }
    }

    #[test]
    fn only_the_adaptive_methods_complete_history_sooner() {
        use crate::sampling::{Finest, SamplingSettings, Scheme};
        let ssaa4 = SamplingSettings::new(Scheme::Ssaa { ss: 4 });
        assert_eq!(complete_frames_of(&ssaa4), MAX_FRAMES, "ssaa traces in full: fewer frames only lose jitters");
        assert_eq!(complete_frames_of(&SamplingSettings::new(Scheme::Rgss)), MAX_FRAMES);
        let mut quad = SamplingSettings::new(Scheme::quad());
        let a = quad.adaptive_mut().unwrap();
        (a.ss, a.levels, a.finest) = (4, 4, Finest::NRooks8);
        assert_eq!(complete_frames_of(&quad), 5);
        quad.adaptive_mut().unwrap().finest = Finest::Lattice;
        assert_eq!(complete_frames_of(&quad), 3, "the S = 4 lattice: 16 samples a pixel");
    }

    #[test]
    fn sixteen_jitters_fill_the_4x4_grid_in_mirrored_pairs() {
        let grid = |k: u64| jitter(k, 4.0).map(|v| (v + 1.5) as i32);
        let mut seen: Vec<[i32; 2]> = (0..16).map(grid).collect();
        for k in (0..16).step_by(2) {
            let (a, b) = (jitter(k, 1.0), jitter(k + 1, 1.0));
            assert_eq!([a[0] + b[0], a[1] + b[1]], [0.0, 0.0], "frames {k} and {} are not mirrored", k + 1);
        }
        // The first four are the points nearest the centre (±h/8 each way).
        assert!((0..4).all(|k| jitter(k, 8.0).iter().all(|v| v.abs() == 1.0)), "{seen:?}");
        seen.sort();
        seen.dedup();
        assert_eq!(seen.len(), 16);
        assert_eq!(jitter(16, 1.0), jitter(0, 1.0));
        assert_eq!(jitter(0, 0.5), [-0.0625, -0.0625]);
    }
}
