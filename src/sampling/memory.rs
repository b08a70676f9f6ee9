//! What a frame holds on the GPU (`level_bytes` in the JSON), from its plan alone. The formula,
//! in bytes, for a W×H screen:
//!
//! - the screen: W·H·(16 + 4) — linear radiance (RGBA32F) and display colour (packed RGBA8);
//! - each level above the finest: w_l·h_l·4 (RGB9E5 colour);
//! - the finest level's strip: w_f·strip_rows·4 (none when the trace writes the screen directly);
//! - each refined level (l ≥ 1): its traced bits, 8 bytes an 8×8 block; each level a finer one is
//!   decided from (l < L − 1): its decision flags, the same;
//! - the trace list, shared by every refinement: 4 bytes an entry, as many entries as the largest
//!   refinement dispatch has samples (a whole level above the finest, or a strip), plus its
//!   16-byte dispatch arguments;
//! - every buffer is at least 16 bytes (a one-block level's traced bits take 16, not 8).
//!
//! Fixed-size buffers (per-level counters, the frame's uniforms, 16-byte placeholders bound where
//! a pass has nothing to bind) do not grow with the frame and are not counted.

use super::bits;
use super::plan::FramePlan;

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
        bytes += plan.levels[..n - 1].iter().map(|l| samples(l.width, l.height) * 4).sum::<u64>();
    }
    let strip = samples(plan.finest().width, plan.strip_rows);
    bytes += strip * 4;
    let bit_bytes = |l: &super::Level| buffer_bytes(bits::words(l.width, l.height) * 4);
    bytes += plan.levels[1..].iter().map(bit_bytes).sum::<u64>();
    if n > 1 {
        bytes += plan.levels[..n - 1].iter().map(bit_bytes).sum::<u64>();
        bytes += buffer_bytes(4 * list_entries(plan)) + 16;
    }
    bytes
}

/// Entries of the trace list a plan needs (0 without refinement).
pub fn list_entries(plan: &FramePlan) -> u64 {
    let n = plan.levels.len();
    if n < 2 {
        return 0;
    }
    let samples = |w: u32, h: u32| u64::from(w) * u64::from(h);
    let coarse = plan.levels[1..n - 1].iter().map(|l| samples(l.width, l.height)).max().unwrap_or(0);
    coarse.max(samples(plan.finest().width, plan.strip_rows))
}
