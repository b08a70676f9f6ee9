//! The frames in flight: `FRAMES_IN_FLIGHT` reusable slots, each a command buffer with its fence
//! and timestamps and the host buffers its frame copies into, and what a submitted frame needs
//! to be finished. Frames finish in the order they were submitted.

use super::pass::PassId;
use super::stats::{frame_stats, Finished, Readback, TraversalCounts};
use super::RenderSettings;
use crate::gpu::{Buffer, BufferDesc, BufferUsage, FrameSlot, Gpu, MemoryLocation, FRAMES_IN_FLIGHT};
use crate::image_io::Rgba8Image;
use crate::layout::Counters;
use crate::sampling::CountedLevel;
use anyhow::{bail, Context, Result};
use std::collections::VecDeque;
use std::time::Instant;

/// A frame slot and the host-visible buffers its frame copies into.
pub(super) struct Slot {
    pub slot: FrameSlot,
    pub counters: Buffer,
    pub display: Option<Buffer>,
    pub radiance: Option<Buffer>,
    /// Host images uploaded for presentation (`submit_image`).
    pub staging: Option<Buffer>,
    pub job: Option<Job>,
}

/// What a submitted frame needs to be finished.
pub(super) struct Job {
    pub levels: Vec<CountedLevel>,
    /// Its passes, one per step of its plan, in the order their timestamps come back.
    pub passes: Vec<PassId>,
    pub width: u32,
    pub height: u32,
    pub readback: Readback,
    /// The display image holds BGRA bytes (it was made for a BGRA swapchain).
    pub bgra: bool,
    pub level_bytes: u64,
    pub start: Instant,
    /// The radiance read back is temporal history: alpha holds its frame count.
    pub temporal: bool,
    /// The counters hold node visits and triangle tests (`FrameStats::traversal`).
    pub count_traversal: bool,
}

fn host_buffer(gpu: &Gpu, name: &str, bytes: u64) -> Result<Buffer> {
    gpu.create_buffer(&BufferDesc::new(name, bytes.max(16), BufferUsage::TRANSFER_DST, MemoryLocation::GpuToCpu))
}

/// The slots, the frames in flight (oldest first) and the frames finished early.
pub(super) struct FrameQueue {
    slots: Vec<Slot>,
    in_flight: VecDeque<usize>,
    /// Frames finished early (their targets had to go), returned by `finish` first.
    done: VecDeque<Finished>,
}

impl FrameQueue {
    /// `FRAMES_IN_FLIGHT` idle slots, each with a counters read-back of `counters_size` bytes.
    pub fn new(gpu: &Gpu, counters_size: u64) -> Result<FrameQueue> {
        let slots = (0..FRAMES_IN_FLIGHT)
            .map(|i| {
                Ok(Slot {
                    slot: gpu.create_frame_slot(&format!("frame{i}"))?,
                    counters: host_buffer(gpu, &format!("frame{i}.counters_readback"), counters_size)?,
                    display: None,
                    radiance: None,
                    staging: None,
                    job: None,
                })
            })
            .collect::<Result<Vec<_>>>()?;
        Ok(FrameQueue { slots, in_flight: VecDeque::new(), done: VecDeque::new() })
    }

    /// Frames submitted and not yet finished.
    pub fn len(&self) -> usize {
        self.in_flight.len() + self.done.len()
    }

    /// An error unless another frame may be submitted.
    pub fn check_room(&self) -> Result<()> {
        if self.len() >= FRAMES_IN_FLIGHT {
            bail!("{} frames already in flight: finish one first", self.len());
        }
        Ok(())
    }

    /// Frames in flight the GPU is still running, without waiting.
    pub fn running(&self, gpu: &Gpu) -> Result<usize> {
        let mut n = 0;
        for &i in &self.in_flight {
            n += usize::from(!gpu.frame_done(&self.slots[i].slot)?);
        }
        Ok(n)
    }

    /// The next slot after the newest in flight that the GPU is done with.
    pub fn idle_slot(&self) -> Result<usize> {
        (0..FRAMES_IN_FLIGHT)
            .map(|k| (self.in_flight.back().map_or(0, |&b| b + 1) + k) % FRAMES_IN_FLIGHT)
            .find(|&i| !self.slots[i].slot.pending())
            .context("no idle frame slot")
    }

    pub fn slot_mut(&mut self, index: usize) -> &mut Slot {
        &mut self.slots[index]
    }

    /// Slot `index` now runs `job`.
    pub fn push(&mut self, index: usize, job: Job) {
        self.slots[index].job = Some(job);
        self.in_flight.push_back(index);
    }

    /// (Re)creates the slot's read-back buffers for this frame's size and wishes.
    pub fn prepare_readback(&mut self, gpu: &Gpu, index: usize, s: &RenderSettings, readback: Readback) -> Result<()> {
        let slot = &mut self.slots[index];
        let px = u64::from(s.width) * u64::from(s.height);
        let ensure = |b: &mut Option<Buffer>, want: bool, bytes: u64, name: String| -> Result<()> {
            if !want {
                *b = None;
            } else if b.as_ref().is_none_or(|b| b.size != bytes) {
                *b = Some(host_buffer(gpu, &name, bytes)?);
            }
            Ok(())
        };
        ensure(&mut slot.display, readback.display, px * 4, format!("frame{index}.display_readback"))?;
        ensure(&mut slot.radiance, readback.radiance, px * 16, format!("frame{index}.radiance_readback"))
    }

    /// Waits for the oldest frame in flight and returns its results.
    pub fn finish(&mut self, gpu: &Gpu) -> Result<Finished> {
        if let Some(f) = self.done.pop_front() {
            return Ok(f);
        }
        let index = self.in_flight.pop_front().context("finish: no frame in flight")?;
        let slot = &mut self.slots[index];
        let timings = gpu.finish_frame(&mut slot.slot)?;
        let job = slot.job.take().context("a frame slot without its job")?;
        if !timings.is_empty() && timings.len() != job.passes.len() {
            bail!("{} timed passes for a plan of {} steps", timings.len(), job.passes.len());
        }
        let counters: Vec<Counters> = slot.counters.read()?;
        let image = match (&slot.display, job.readback.display) {
            (Some(b), true) => Some(display_image(b, &job)?),
            _ => None,
        };
        let mut history_frames = Vec::new();
        let hdr = match (&slot.radiance, job.readback.radiance) {
            (Some(b), true) => {
                let mut hdr = b.read::<[f32; 4]>()?;
                if job.temporal {
                    // History's alpha is its frame count; the radiance's contract is A = 1.
                    history_frames = hdr.iter().map(|p| p[3] as u32).collect();
                    hdr.iter_mut().for_each(|p| p[3] = 1.0);
                }
                Some(hdr)
            }
            _ => None,
        };
        let frame_ms = job.start.elapsed().as_secs_f64() * 1e3;
        let mut stats =
            frame_stats(&job.levels, &counters, &job.passes, &timings, gpu.has_timestamps(), frame_ms, job.level_bytes);
        (stats.width, stats.height) = (job.width, job.height);
        if job.count_traversal {
            stats.traversal = Some(TraversalCounts::of(&counters));
        }
        Ok(Finished { stats, image, hdr, history_frames })
    }

    /// Finishes every frame in flight, keeping the results for `finish`.
    pub fn drain(&mut self, gpu: &Gpu) -> Result<()> {
        while !self.in_flight.is_empty() {
            let f = self.finish(gpu)?;
            self.done.push_back(f);
        }
        Ok(())
    }
}

/// The display read-back as R, G, B, A bytes.
fn display_image(b: &Buffer, job: &Job) -> Result<Rgba8Image> {
    let mut packed = b.read::<u32>()?;
    if job.bgra {
        // Back to R, G, B, A bytes: swap the first and third.
        for p in &mut packed {
            *p = (*p & 0xff00_ff00) | ((*p & 0xff) << 16) | ((*p >> 16) & 0xff);
        }
    }
    Ok(Rgba8Image::from_packed(job.width, job.height, &packed))
}
