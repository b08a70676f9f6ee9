//! Timing a configuration: warm-up frames, then N measured frames with two in flight (frame
//! k + 1 is recorded and submitted while the GPU runs frame k; each frame's timestamps are read
//! after the next one was submitted); medians and spread of the host frame interval and of each
//! pass's GPU time.

use crate::gpu::FRAMES_IN_FLIGHT;
use crate::render::{Finished, Frame, Readback, RenderSettings, Renderer};
use anyhow::{bail, Context, Result};
use std::collections::BTreeMap;
use std::time::Instant;

/// Median and spread of a series of milliseconds.
#[derive(Clone, Copy, Debug, Default, serde::Serialize)]
pub struct Spread {
    pub median: f64,
    pub min: f64,
    pub max: f64,
}

impl Spread {
    pub fn of(values: &[f64]) -> Spread {
        if values.is_empty() {
            return Spread::default();
        }
        let mut v = values.to_vec();
        v.sort_by(f64::total_cmp);
        let n = v.len();
        let median = if n % 2 == 1 { v[n / 2] } else { 0.5 * (v[n / 2 - 1] + v[n / 2]) };
        Spread { median, min: v[0], max: v[n - 1] }
    }
}

/// What N frames of one configuration cost.
#[derive(Clone, Debug, serde::Serialize)]
pub struct Timing {
    pub frames: usize,
    /// Host time between consecutive finished frames of the loop (the first from the loop's
    /// start): what a frame costs a real-time loop with frames in flight.
    pub frame_ms: Spread,
    /// Sum of every pass's GPU time per frame.
    pub gpu_ms: Spread,
    /// Sum of the trace passes' GPU time per frame.
    pub trace_ms: Spread,
    /// Median GPU time per pass name.
    pub passes: BTreeMap<String, f64>,
}

impl Timing {
    /// Share of the GPU frame time spent outside trace passes (decide, refine, resolve, tone map).
    pub fn non_trace_share(&self) -> f64 {
        if self.gpu_ms.median > 0.0 {
            1.0 - self.trace_ms.median / self.gpu_ms.median
        } else {
            0.0
        }
    }

    pub fn fps(&self) -> f64 {
        if self.frame_ms.median > 0.0 {
            1000.0 / self.frame_ms.median
        } else {
            0.0
        }
    }
}

/// Refuses to time on a device whose queue has no timestamps (per-pass times would be zeros).
pub fn require_timestamps(r: &Renderer) -> Result<()> {
    if !r.gpu().has_timestamps() {
        bail!(
            "device '{}': its compute queue has timestampValidBits = 0, so per-pass GPU times cannot be measured",
            r.gpu().info.name
        );
    }
    Ok(())
}

/// Finished frames of a loop with the host interval before each.
struct Loop {
    warmup: usize,
    done: usize,
    last: Instant,
    timed: Vec<(Finished, f64)>,
}

impl Loop {
    fn take(&mut self, r: &mut Renderer) -> Result<()> {
        let f = r.finish()?;
        let now = Instant::now();
        let interval = (now - self.last).as_secs_f64() * 1e3;
        self.last = now;
        if self.done >= self.warmup {
            self.timed.push((f, interval));
        }
        self.done += 1;
        Ok(())
    }
}

/// Renders `warmup` frames untimed, then `frames` timed ones with two in flight; returns the
/// last frame (the only one read back) too.
pub fn time_frames(r: &mut Renderer, s: &RenderSettings, warmup: usize, frames: usize) -> Result<(Timing, Frame)> {
    require_timestamps(r)?;
    let frames = frames.max(1);
    let total = warmup + frames;
    let mut lp = Loop { warmup, done: 0, last: Instant::now(), timed: Vec::with_capacity(frames) };
    for k in 0..total {
        if k == warmup {
            // Warm-up frames finish before the timed loop starts from an idle GPU.
            while r.in_flight() > 0 {
                lp.take(r)?;
            }
            lp.last = Instant::now();
        }
        if r.in_flight() >= FRAMES_IN_FLIGHT {
            lp.take(r)?;
        }
        r.submit(s, if k + 1 == total { Readback::ALL } else { Readback::NONE })?;
    }
    while r.in_flight() > 0 {
        lp.take(r)?;
    }
    let finished = lp.timed;
    let mut frame_ms = Vec::new();
    let mut gpu = Vec::new();
    let mut trace = Vec::new();
    let mut per_pass: BTreeMap<String, Vec<f64>> = BTreeMap::new();
    for (f, interval) in &finished {
        frame_ms.push(*interval);
        gpu.push(f.stats.gpu_ms());
        trace.push(f.stats.trace_ms());
        for p in &f.stats.passes {
            per_pass.entry(p.name.clone()).or_default().push(p.gpu_ms);
        }
    }
    let passes = per_pass.into_iter().map(|(k, v)| (k, Spread::of(&v).median)).collect();
    let timing = Timing {
        frames: frame_ms.len(),
        frame_ms: Spread::of(&frame_ms),
        gpu_ms: Spread::of(&gpu),
        trace_ms: Spread::of(&trace),
        passes,
    };
    let mut finished = finished;
    let (last, _) = finished.pop().context("at least one frame")?;
    let frame = last.into_frame()?;
    Ok((timing, frame))
}

#[cfg(test)]
mod tests {
    use super::Spread;

    #[test]
    fn median_and_range() {
        let s = Spread::of(&[5.0, 1.0, 3.0]);
        assert_eq!((s.median, s.min, s.max), (3.0, 1.0, 5.0));
        assert_eq!(Spread::of(&[1.0, 2.0, 3.0, 10.0]).median, 2.5);
        assert_eq!(Spread::of(&[]).median, 0.0);
    }
}
