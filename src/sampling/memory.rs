//! What a frame holds on the GPU (`level_bytes` in the JSON), from its plan alone. The formula,
//! in bytes, for a W×H screen:
//!
//! - the screen: W·H·(16 + 4) — linear radiance (RGBA32F) and display colour (packed RGBA8);
//! - each level above the finest: w_l·h_l·8 (colour: three half floats, `pack.rs`);
//! - the finest level's strip: w_f·strip_rows·8 (none when the trace writes the screen directly);
//! - each refined level (l ≥ 1): its traced bits, 8 bytes an 8×8 block; each level a finer one is
//!   decided from (l < L − 1): its decision flags, two planes of the same (the flags, and those
//!   no colour contrast set), and a map of the blocks of the finer level those flags reach, one
//!   bit an 8×8 block of it (4-byte words);
//! - the trace list, shared by every refinement: 4 bytes an entry, as many entries as the largest
//!   refinement dispatch has samples (a whole level above the finest, or a strip), plus its
//!   16-byte dispatch arguments;
//! - geometry-aware decisions (`--metric geometry|both`): each level a finer one is decided from
//!   (l < L − 1) keeps its first hits, w_l·h_l·8 (object key, packed normal and inverse depth);
//! - prefiltered interpolation (texture detail on the nested lattice; the renderer drops it from
//!   the plan of a scene without base-colour textures): each level a finer one is refined from
//!   keeps its colours at its own footprint, w_l·h_l·8;
//! - temporal reuse (`--temporal`): W·H·68 — this frame's and the previous frame's pixel hits
//!   (16 bytes each), history before and after the blend (RGBA32F each) and the frames of
//!   history each pixel keeps (4 bytes, read by the decisions);
//! - a temporally stable decision (`--hysteresis`): each decided level's flags of the frame
//!   before, their first plane again;
//! - every buffer is at least 16 bytes (a one-block level's traced bits take 16, not 8);
//! - the baselines: fxaa and upscale keep the traced frame before their pass (its
//!   pixels × 20), the edge upscaler EASU's output (W·H·4) for the sharpening; selective a list
//!   of W·H pixels (4 bytes each), 32 bytes of dispatch arguments and the supersamples
//!   (W·H·N·8, packed as a level).
//!
//! Fixed-size buffers (per-level counters, the frame's uniforms, 16-byte placeholders bound where
//! a pass has nothing to bind) do not grow with the frame and are not counted.

use super::bits;
use super::plan::{FramePlan, Post};

/// A stored sample's colour: three half floats in two words (shaders/pack.glsl).
pub const COLOR_BYTES: u64 = 8;

/// A buffer of `bytes` as allocated (never below 16 bytes).
pub fn buffer_bytes(bytes: u64) -> u64 {
    bytes.max(16)
}

/// Bytes of every sample store of a frame, per the formula above.
pub fn level_bytes(plan: &FramePlan, width: u32, height: u32) -> u64 {
    let px = u64::from(width) * u64::from(height);
    let samples = |w: u32, h: u32| u64::from(w) * u64::from(h);
    let n = plan.levels.len();
    let mut bytes = px * (16 + 4);
    if n > 1 {
        bytes += plan.levels[..n - 1].iter().map(|l| samples(l.width, l.height) * COLOR_BYTES).sum::<u64>();
    }
    let strip = samples(plan.finest().width, plan.strip_rows);
    bytes += strip * COLOR_BYTES;
    let bit_bytes = |l: &super::Level| buffer_bytes(bits::words(l.width, l.height) * 4);
    bytes += plan.levels[1..].iter().map(bit_bytes).sum::<u64>();
    if n > 1 {
        let flag_bytes = |l: &super::Level| buffer_bytes(bits::flag_words(l.width, l.height) * 4);
        bytes += plan.levels[..n - 1].iter().map(flag_bytes).sum::<u64>();
        let map_bytes = |l: &super::Level| buffer_bytes(bits::block_words(l.width, l.height) * 4);
        bytes += plan.levels[1..].iter().map(map_bytes).sum::<u64>();
    }
    // Hysteresis: each remembered level's flags from the frame before.
    bytes += plan.remembered_levels().map(|l| bit_bytes(&plan.levels[l])).sum::<u64>();
    if plan.geometry {
        bytes += plan.levels[..n - 1].iter().map(|l| samples(l.width, l.height) * 8).sum::<u64>();
    }
    if plan.prefiltered {
        bytes += plan.levels[..n - 1].iter().map(|l| samples(l.width, l.height) * COLOR_BYTES).sum::<u64>();
    }
    if list_entries(plan) > 0 {
        bytes += buffer_bytes(4 * list_entries(plan)) + args_bytes(plan);
    }
    let traced = samples(plan.levels[0].width, plan.levels[0].height);
    bytes += match plan.post {
        Post::None | Post::Checkerboard | Post::Selective { .. } => 0,
        Post::Fxaa | Post::Upscale { edge: false } => traced * 20,
        Post::Upscale { edge: true } => traced * 20 + px * 4,
    };
    if plan.temporal {
        bytes += px * 68;
    }
    bytes + supersample_bytes(plan)
}

/// Bytes of selective supersampling's samples: W·H·N·8 (0 for every other method).
pub fn supersample_bytes(plan: &FramePlan) -> u64 {
    match plan.post {
        Post::Selective { samples } => {
            let l = &plan.levels[0];
            buffer_bytes(COLOR_BYTES * u64::from(l.width) * u64::from(l.height) * u64::from(samples))
        }
        _ => 0,
    }
}

/// Bytes of the indirect dispatch arguments: one set for refinement, two for selective (its
/// supersamples and its combine).
pub fn args_bytes(plan: &FramePlan) -> u64 {
    match plan.post {
        Post::Selective { .. } => 32,
        _ if plan.levels.len() > 1 => 16,
        _ => 0,
    }
}

/// Entries of the trace list a plan needs: the largest refinement dispatch, or selective's pixels
/// (0 without either).
pub fn list_entries(plan: &FramePlan) -> u64 {
    let n = plan.levels.len();
    let samples = |w: u32, h: u32| u64::from(w) * u64::from(h);
    if let Post::Selective { .. } = plan.post {
        return samples(plan.levels[0].width, plan.levels[0].height);
    }
    if n < 2 {
        return 0;
    }
    let coarse = plan.levels[1..n - 1].iter().map(|l| samples(l.width, l.height)).max().unwrap_or(0);
    coarse.max(samples(plan.finest().width, plan.strip_rows))
}
