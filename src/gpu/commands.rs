//! Command recording and submission. A frame records into a `FrameSlot` — a command buffer,
//! fence and timestamp pool that are reused frame after frame — so a render loop can keep two
//! frames in flight and read each one's timestamps after the next was submitted. Named passes
//! are bracketed by timestamps that never overlap: both are written at BOTTOM_OF_PIPE, so a
//! pass's begin is latched only once everything before it has finished. The frame's last command
//! copies its timestamps into a host-visible buffer: the host reads memory, not the query pool
//! (lavapipe's `vkGetQueryPoolResults` waits for the queue to go idle, so reading frame N's
//! timestamps with it waited for frame N + 1 as well).

use super::context::{Gpu, Shared};
use super::descriptors::DescriptorSet;
use super::gate::{HostGate, Waits};
use super::pipeline::ComputePipeline;
use super::resources::{color_range, image_barrier, Buffer, BufferDesc, BufferUsage, Image};
use super::swapchain::PresentTarget;
use super::VkContext;
use anyhow::{bail, Context, Result};
use ash::vk;
use gpu_allocator::MemoryLocation;
use std::sync::Arc;

/// GPU time of one named pass, from timestamps around it.
#[derive(Clone, Debug, serde::Serialize)]
pub struct PassTiming {
    pub name: String,
    pub gpu_ms: f64,
}

/// One frame in flight: a command buffer recorded anew for each frame, its fence, its timestamp
/// queries, and what its recording keeps alive until the GPU has run it.
pub struct FrameSlot {
    cmd: vk::CommandBuffer,
    fence: vk::Fence,
    queries: vk::QueryPool,
    query_capacity: u32,
    /// Where the frame's last command copies its timestamps (the host reads them from here).
    stamps: Option<Buffer>,
    passes: Vec<String>,
    kept: Vec<Box<dyn std::any::Any>>,
    /// The gate a pending submission waits on (`submit_frame_gated`), held until it finishes.
    gate: Option<Arc<HostGate>>,
    pending: bool,
    name: String,
    pool: vk::CommandPool,
    shared: Arc<Shared>,
}

impl FrameSlot {
    /// Submitted and not yet finished.
    pub fn pending(&self) -> bool {
        self.pending
    }
}

impl Drop for FrameSlot {
    fn drop(&mut self) {
        let dev = &self.shared.device;
        unsafe {
            if self.pending && !self.shared.is_lost() {
                // A frame still held back would never finish: let it.
                if let Some(g) = &self.gate {
                    let _ = g.open();
                }
                let _ = dev.wait_for_fences(&[self.fence], true, u64::MAX);
            }
            dev.destroy_fence(self.fence, None);
            if self.queries != vk::QueryPool::null() {
                dev.destroy_query_pool(self.queries, None);
            }
            dev.free_command_buffers(self.pool, &[self.cmd]);
        }
    }
}

/// Records one frame's commands into a slot.
pub struct Recorder<'s> {
    gpu: &'s Gpu,
    slot: &'s mut FrameSlot,
    open: bool,
}

impl Gpu {
    /// A reusable frame slot (command buffer, fence, timestamp pool).
    pub fn create_frame_slot(&self, name: &str) -> Result<FrameSlot> {
        let dev = self.device();
        let info = vk::CommandBufferAllocateInfo::default()
            .command_pool(self.command_pool)
            .level(vk::CommandBufferLevel::PRIMARY)
            .command_buffer_count(1);
        let cmd = unsafe { dev.allocate_command_buffers(&info) }.vk("vkAllocateCommandBuffers")?[0];
        let fence = match unsafe { dev.create_fence(&vk::FenceCreateInfo::default(), None) } {
            Ok(f) => f,
            Err(e) => {
                unsafe { dev.free_command_buffers(self.command_pool, &[cmd]) };
                return Err(super::VkError { call: "vkCreateFence", result: e }.into());
            }
        };
        self.name(cmd, &format!("trisample.cmd.{name}"));
        self.name(fence, &format!("trisample.fence.{name}"));
        Ok(FrameSlot {
            cmd,
            fence,
            queries: vk::QueryPool::null(),
            query_capacity: 0,
            stamps: None,
            passes: Vec::new(),
            kept: Vec::new(),
            gate: None,
            pending: false,
            name: name.to_string(),
            pool: self.command_pool,
            shared: self.shared.clone(),
        })
    }

    /// A submitted frame the GPU has finished (its fence signalled), without waiting.
    pub fn frame_done(&self, slot: &FrameSlot) -> Result<bool> {
        unsafe { self.device().get_fence_status(slot.fence) }.vk("vkGetFenceStatus")
    }

    /// Per-pass GPU timing is available on this device's compute queue.
    pub fn has_timestamps(&self) -> bool {
        self.limits.timestamp_valid_bits > 0
    }

    /// Starts recording a frame of at most `passes` timed passes into an idle slot.
    pub fn begin_frame<'s>(&'s self, slot: &'s mut FrameSlot, passes: u32) -> Result<Recorder<'s>> {
        if slot.pending {
            bail!("frame slot '{}' is still in flight: finish it before recording again", slot.name);
        }
        let dev = self.device();
        slot.passes.clear();
        slot.kept.clear();
        if self.has_timestamps() && slot.query_capacity < 2 * passes {
            if slot.queries != vk::QueryPool::null() {
                unsafe { dev.destroy_query_pool(slot.queries, None) };
                slot.queries = vk::QueryPool::null();
                slot.query_capacity = 0;
            }
            let count = (2 * passes).max(2);
            let name = format!("trisample.timestamps.{}", slot.name);
            let desc =
                BufferDesc::new(&name, u64::from(count) * 8, BufferUsage::TRANSFER_DST, MemoryLocation::GpuToCpu);
            slot.stamps = Some(self.create_buffer(&desc)?);
            let info = vk::QueryPoolCreateInfo::default().query_type(vk::QueryType::TIMESTAMP).query_count(count);
            slot.queries = unsafe { dev.create_query_pool(&info, None) }.vk("vkCreateQueryPool")?;
            slot.query_capacity = count;
            self.name(slot.queries, &name);
        }
        unsafe {
            dev.reset_command_buffer(slot.cmd, vk::CommandBufferResetFlags::empty()).vk("vkResetCommandBuffer")?;
            let begin = vk::CommandBufferBeginInfo::default().flags(vk::CommandBufferUsageFlags::ONE_TIME_SUBMIT);
            dev.begin_command_buffer(slot.cmd, &begin).vk("vkBeginCommandBuffer")?;
            if slot.query_capacity > 0 {
                dev.cmd_reset_query_pool(slot.cmd, slot.queries, 0, slot.query_capacity);
            }
        }
        Ok(Recorder { gpu: self, slot, open: false })
    }

    /// Submits a recorded frame without waiting for it. With `present`, the submission waits for
    /// the swapchain image to be acquired and signals that it may be presented.
    pub fn submit_frame(&self, rec: Recorder<'_>, present: Option<&PresentTarget>) -> Result<()> {
        self.submit_frame_gated(rec, present, None)
    }

    /// `submit_frame`, the frame's commands held back until `gate` opens.
    pub fn submit_frame_gated(
        &self,
        mut rec: Recorder<'_>,
        present: Option<&PresentTarget>,
        gate: Option<&Arc<HostGate>>,
    ) -> Result<()> {
        if rec.open {
            bail!("pass '{}' was begun but not ended", rec.slot.passes.last().cloned().unwrap_or_default());
        }
        rec.copy_timestamps();
        let dev = self.device();
        let slot = rec.slot;
        unsafe {
            dev.end_command_buffer(slot.cmd).vk("vkEndCommandBuffer")?;
            dev.reset_fences(&[slot.fence]).vk("vkResetFences")?;
        }
        let cmds = [slot.cmd];
        let waits = Waits::of(present.map(|p| p.acquired), gate.map(|g| &**g));
        let signals: Vec<vk::Semaphore> = present.iter().map(|p| p.rendered).collect();
        let mut timeline = vk::TimelineSemaphoreSubmitInfo::default().wait_semaphore_values(&waits.values);
        // Empty arrays stay null: a pointer with a count of 0 is valid but best practices flags it.
        let mut submit = vk::SubmitInfo::default().command_buffers(&cmds);
        if !waits.semaphores.is_empty() {
            submit = submit.wait_semaphores(&waits.semaphores).wait_dst_stage_mask(&waits.stages);
        }
        if gate.is_some() {
            submit = submit.push_next(&mut timeline);
        }
        if !signals.is_empty() {
            submit = submit.signal_semaphores(&signals);
        }
        unsafe { dev.queue_submit(self.queue, &[submit], slot.fence) }.vk("vkQueueSubmit")?;
        slot.pending = true;
        slot.gate = gate.cloned();
        Ok(())
    }

    /// Waits for a submitted frame and returns each pass's GPU time (empty without timestamps).
    pub fn finish_frame(&self, slot: &mut FrameSlot) -> Result<Vec<PassTiming>> {
        if !slot.pending {
            bail!("frame slot '{}' has nothing in flight", slot.name);
        }
        self.wait_fence(slot.fence)?;
        slot.pending = false;
        slot.kept.clear();
        slot.gate = None;
        if !self.has_timestamps() || slot.passes.is_empty() {
            return Ok(Vec::new());
        }
        let stamps: Vec<u64> = slot.stamps.as_ref().context("a timed frame without its timestamp buffer")?.read()?;
        let to_ms = self.timestamp_period_ns * 1e-6;
        let mask = self.timestamp_mask;
        Ok(slot
            .passes
            .iter()
            .enumerate()
            .map(|(i, name)| {
                let ticks = (stamps[2 * i + 1] & mask).wrapping_sub(stamps[2 * i] & mask) & mask;
                PassTiming { name: name.clone(), gpu_ms: ticks as f64 * to_ms }
            })
            .collect())
    }

    /// Records with `f` into a fresh slot, submits, waits: for work outside the frame loop
    /// (uploads, captures, tests).
    pub fn run_once(&self, what: &str, f: impl FnOnce(&mut Recorder) -> Result<()>) -> Result<Vec<PassTiming>> {
        let mut slot = self.create_frame_slot(what)?;
        let mut rec = self.begin_frame(&mut slot, 64)?;
        f(&mut rec)?;
        self.submit_frame(rec, None)?;
        self.finish_frame(&mut slot)
    }

    /// Records raw commands with `f` into a fresh command buffer, submits, waits.
    pub(crate) fn one_shot(&self, what: &str, f: impl FnOnce(&ash::Device, vk::CommandBuffer)) -> Result<()> {
        self.run_once(what, |rec| {
            f(self.device(), rec.slot.cmd);
            Ok(())
        })
        .map(|_| ())
    }

    /// Waits for a fence, but not forever: a device that hangs or is lost becomes an error (and
    /// the device is marked lost so teardown does not wait on it either).
    pub(crate) fn wait_fence(&self, fence: vk::Fence) -> Result<()> {
        let timeout = gpu_timeout();
        match unsafe { self.device().wait_for_fences(&[fence], true, timeout.as_nanos() as u64) } {
            Ok(()) => Ok(()),
            Err(vk::Result::TIMEOUT) => {
                self.shared.mark_lost();
                bail!("vkWaitForFences: the GPU did not finish within {} s (hung or lost device; TRISAMPLE_GPU_TIMEOUT_S sets the limit)", timeout.as_secs())
            }
            Err(e) => {
                if e == vk::Result::ERROR_DEVICE_LOST {
                    self.shared.mark_lost();
                }
                Err(super::VkError { call: "vkWaitForFences", result: e }.into())
            }
        }
    }
}

const ALL_STAGES: vk::PipelineStageFlags = vk::PipelineStageFlags::from_raw(
    vk::PipelineStageFlags::COMPUTE_SHADER.as_raw()
        | vk::PipelineStageFlags::TRANSFER.as_raw()
        | vk::PipelineStageFlags::DRAW_INDIRECT.as_raw(),
);

impl Recorder<'_> {
    pub fn gpu(&self) -> &Gpu {
        self.gpu
    }

    fn dev(&self) -> &ash::Device {
        self.gpu.device()
    }

    fn cmd(&self) -> vk::CommandBuffer {
        self.slot.cmd
    }

    /// Keeps `object` (a descriptor set, a buffer) alive until this recording has run.
    pub fn keep<T: 'static>(&mut self, object: T) {
        self.slot.kept.push(Box::new(object));
    }

    /// Opens a timed pass; every command until `end_pass` counts towards it.
    pub fn begin_pass(&mut self, name: &str) -> Result<()> {
        if self.open {
            bail!("pass '{name}' begun inside another pass");
        }
        if self.gpu.has_timestamps() {
            let q = self.slot.passes.len() as u32 * 2;
            if q + 2 > self.slot.query_capacity {
                bail!("more than {} timed passes in one frame", self.slot.query_capacity / 2);
            }
            unsafe {
                self.dev().cmd_write_timestamp(self.cmd(), vk::PipelineStageFlags::BOTTOM_OF_PIPE, self.slot.queries, q)
            };
        }
        self.slot.passes.push(name.to_string());
        self.open = true;
        Ok(())
    }

    pub fn end_pass(&mut self) {
        if self.gpu.has_timestamps() {
            let q = self.slot.passes.len() as u32 * 2 - 1;
            unsafe {
                self.dev().cmd_write_timestamp(self.cmd(), vk::PipelineStageFlags::BOTTOM_OF_PIPE, self.slot.queries, q)
            };
        }
        self.open = false;
    }

    fn bind(&self, pipeline: &ComputePipeline, set: &DescriptorSet, push: &[u8]) {
        let dev = self.dev();
        unsafe {
            dev.cmd_bind_pipeline(self.cmd(), vk::PipelineBindPoint::COMPUTE, pipeline.pipeline);
            dev.cmd_bind_descriptor_sets(
                self.cmd(),
                vk::PipelineBindPoint::COMPUTE,
                pipeline.layout,
                0,
                &[set.raw],
                &[],
            );
            if !push.is_empty() {
                dev.cmd_push_constants(self.cmd(), pipeline.layout, vk::ShaderStageFlags::COMPUTE, 0, push);
            }
        }
    }

    pub fn dispatch(&mut self, pipeline: &ComputePipeline, set: &DescriptorSet, push: &[u8], groups: [u32; 3]) {
        self.bind(pipeline, set, push);
        unsafe { self.dev().cmd_dispatch(self.cmd(), groups[0], groups[1], groups[2]) };
    }

    /// A dispatch whose group counts the GPU wrote into `args` at `offset` (three u32).
    pub fn dispatch_indirect(
        &mut self,
        pipeline: &ComputePipeline,
        set: &DescriptorSet,
        push: &[u8],
        args: &Buffer,
        offset: u64,
    ) {
        self.bind(pipeline, set, push);
        unsafe { self.dev().cmd_dispatch_indirect(self.cmd(), args.raw, offset) };
    }

    /// Orders all earlier compute, transfer and indirect work before later compute, transfer and
    /// indirect work, with earlier writes visible to later reads and writes (one global memory
    /// barrier: every level image stays in GENERAL). At the start of a frame it also orders the
    /// frame after the one before it on the queue, which uses the same level images.
    pub fn barrier(&mut self) {
        let mem = vk::MemoryBarrier::default()
            .src_access_mask(vk::AccessFlags::SHADER_WRITE | vk::AccessFlags::TRANSFER_WRITE)
            .dst_access_mask(
                vk::AccessFlags::SHADER_READ
                    | vk::AccessFlags::SHADER_WRITE
                    | vk::AccessFlags::UNIFORM_READ
                    | vk::AccessFlags::TRANSFER_READ
                    | vk::AccessFlags::TRANSFER_WRITE
                    | vk::AccessFlags::INDIRECT_COMMAND_READ,
            );
        unsafe {
            self.dev().cmd_pipeline_barrier(
                self.cmd(),
                ALL_STAGES,
                ALL_STAGES,
                vk::DependencyFlags::empty(),
                &[mem],
                &[],
                &[],
            )
        };
    }

    /// Makes earlier transfer and compute writes visible to the host after the fence.
    /// Records, as the frame's last commands, the copy of its timestamps into the slot's
    /// host-visible buffer (the GPU waits for them to be written) and the barrier that makes it
    /// visible to the host.
    fn copy_timestamps(&mut self) {
        let Some(stamps) = self.slot.stamps.as_ref().filter(|_| !self.slot.passes.is_empty()) else {
            return;
        };
        let count = 2 * self.slot.passes.len() as u32;
        let flags = vk::QueryResultFlags::TYPE_64 | vk::QueryResultFlags::WAIT;
        unsafe {
            self.dev().cmd_copy_query_pool_results(self.cmd(), self.slot.queries, 0, count, stamps.raw, 0, 8, flags)
        };
        self.barrier_to_host();
    }

    pub fn barrier_to_host(&mut self) {
        let mem = vk::MemoryBarrier::default()
            .src_access_mask(vk::AccessFlags::SHADER_WRITE | vk::AccessFlags::TRANSFER_WRITE)
            .dst_access_mask(vk::AccessFlags::HOST_READ);
        unsafe {
            self.dev().cmd_pipeline_barrier(
                self.cmd(),
                vk::PipelineStageFlags::COMPUTE_SHADER | vk::PipelineStageFlags::TRANSFER,
                vk::PipelineStageFlags::HOST,
                vk::DependencyFlags::empty(),
                &[mem],
                &[],
                &[],
            )
        };
    }

    pub fn fill(&mut self, buffer: &Buffer, value: u32) {
        unsafe { self.dev().cmd_fill_buffer(self.cmd(), buffer.raw, 0, vk::WHOLE_SIZE, value) };
    }

    /// Writes small data (at most 65536 bytes, a multiple of 4) into a buffer in command order.
    pub fn update(&mut self, buffer: &Buffer, offset: u64, data: &[u8]) {
        unsafe { self.dev().cmd_update_buffer(self.cmd(), buffer.raw, offset, data) };
    }

    pub fn copy_buffer(&mut self, src: &Buffer, dst: &Buffer, size: u64) {
        let region = vk::BufferCopy { src_offset: 0, dst_offset: 0, size };
        unsafe { self.dev().cmd_copy_buffer(self.cmd(), src.raw, dst.raw, &[region]) };
    }

    fn image_region(image: &Image) -> vk::BufferImageCopy {
        vk::BufferImageCopy {
            buffer_offset: 0,
            buffer_row_length: 0,
            buffer_image_height: 0,
            image_subresource: vk::ImageSubresourceLayers {
                aspect_mask: vk::ImageAspectFlags::COLOR,
                mip_level: 0,
                base_array_layer: 0,
                layer_count: 1,
            },
            image_offset: vk::Offset3D::default(),
            image_extent: vk::Extent3D { width: image.width, height: image.height, depth: 1 },
        }
    }

    /// Moves a GENERAL image to `layout` for a transfer (or back), ordering it after earlier
    /// compute and transfer work on it and before later work.
    fn transition(&mut self, image: &Image, (from, to): (vk::ImageLayout, vk::ImageLayout)) {
        let b = image_barrier(image.raw, color_range(), (from, to), layout_access(from), layout_access(to));
        let stages = vk::PipelineStageFlags::COMPUTE_SHADER | vk::PipelineStageFlags::TRANSFER;
        unsafe {
            self.dev().cmd_pipeline_barrier(self.cmd(), stages, stages, vk::DependencyFlags::empty(), &[], &[], &[b])
        };
    }

    /// Copies a GENERAL-layout image (mip 0, tightly packed rows) into a buffer, through
    /// TRANSFER_SRC_OPTIMAL and back.
    pub fn copy_image_to_buffer(&mut self, image: &Image, buffer: &Buffer) {
        let region = Self::image_region(image);
        let src = vk::ImageLayout::TRANSFER_SRC_OPTIMAL;
        self.transition(image, (vk::ImageLayout::GENERAL, src));
        unsafe { self.dev().cmd_copy_image_to_buffer(self.cmd(), image.raw, src, buffer.raw, &[region]) };
        self.transition(image, (src, vk::ImageLayout::GENERAL));
    }

    /// Copies one GENERAL-layout image into another of the same size and format (mip 0), through
    /// the transfer layouts and back.
    pub fn copy_image(&mut self, src: &Image, dst: &Image) {
        let layers = vk::ImageSubresourceLayers {
            aspect_mask: vk::ImageAspectFlags::COLOR,
            mip_level: 0,
            base_array_layer: 0,
            layer_count: 1,
        };
        let region = vk::ImageCopy {
            src_subresource: layers,
            src_offset: vk::Offset3D::default(),
            dst_subresource: layers,
            dst_offset: vk::Offset3D::default(),
            extent: vk::Extent3D { width: src.width, height: src.height, depth: 1 },
        };
        let (s, d) = (vk::ImageLayout::TRANSFER_SRC_OPTIMAL, vk::ImageLayout::TRANSFER_DST_OPTIMAL);
        self.transition(src, (vk::ImageLayout::GENERAL, s));
        self.transition(dst, (vk::ImageLayout::GENERAL, d));
        unsafe { self.dev().cmd_copy_image(self.cmd(), src.raw, s, dst.raw, d, &[region]) };
        self.transition(src, (s, vk::ImageLayout::GENERAL));
        self.transition(dst, (d, vk::ImageLayout::GENERAL));
    }

    /// Copies a buffer (tightly packed rows) into a GENERAL-layout image, through
    /// TRANSFER_DST_OPTIMAL and back.
    pub fn copy_buffer_to_image(&mut self, buffer: &Buffer, image: &Image) {
        let region = Self::image_region(image);
        let dst = vk::ImageLayout::TRANSFER_DST_OPTIMAL;
        self.transition(image, (vk::ImageLayout::GENERAL, dst));
        unsafe { self.dev().cmd_copy_buffer_to_image(self.cmd(), buffer.raw, image.raw, dst, &[region]) };
        self.transition(image, (dst, vk::ImageLayout::GENERAL));
    }

    /// Copies `display` (a GENERAL image of packed 8-bit pixels, the target's size) into the
    /// acquired swapchain image and leaves it ready to present. A copy, not a blit: it needs no
    /// graphics queue, and the bytes are already in the swapchain's channel order.
    pub fn copy_to_present(&mut self, display: &Image, target: &PresentTarget) -> Result<()> {
        if [display.width, display.height] != target.extent() {
            bail!(
                "present: a {}x{} frame for a {}x{} swapchain image",
                display.width,
                display.height,
                target.extent()[0],
                target.extent()[1]
            );
        }
        let src_layout = vk::ImageLayout::TRANSFER_SRC_OPTIMAL;
        self.transition(display, (vk::ImageLayout::GENERAL, src_layout));
        let dev = self.dev();
        let cmd = self.cmd();
        let to_dst = image_barrier(
            target.image,
            color_range(),
            (vk::ImageLayout::UNDEFINED, vk::ImageLayout::TRANSFER_DST_OPTIMAL),
            vk::AccessFlags::empty(),
            vk::AccessFlags::TRANSFER_WRITE,
        );
        let written = vk::MemoryBarrier::default()
            .src_access_mask(vk::AccessFlags::SHADER_WRITE | vk::AccessFlags::TRANSFER_WRITE)
            .dst_access_mask(vk::AccessFlags::TRANSFER_READ);
        let layers = vk::ImageSubresourceLayers {
            aspect_mask: vk::ImageAspectFlags::COLOR,
            mip_level: 0,
            base_array_layer: 0,
            layer_count: 1,
        };
        let region = vk::ImageCopy {
            src_subresource: layers,
            src_offset: vk::Offset3D::default(),
            dst_subresource: layers,
            dst_offset: vk::Offset3D::default(),
            extent: vk::Extent3D { width: display.width, height: display.height, depth: 1 },
        };
        // Presentation needs no access mask: the semaphore signal makes the writes available.
        let to_present = image_barrier(
            target.image,
            color_range(),
            (vk::ImageLayout::TRANSFER_DST_OPTIMAL, vk::ImageLayout::PRESENT_SRC_KHR),
            vk::AccessFlags::TRANSFER_WRITE,
            vk::AccessFlags::empty(),
        );
        unsafe {
            // The acquire semaphore's wait is at TRANSFER, so the layout change chains to it.
            dev.cmd_pipeline_barrier(
                cmd,
                vk::PipelineStageFlags::COMPUTE_SHADER | vk::PipelineStageFlags::TRANSFER,
                vk::PipelineStageFlags::TRANSFER,
                vk::DependencyFlags::empty(),
                &[written],
                &[],
                &[to_dst],
            );
            dev.cmd_copy_image(
                cmd,
                display.raw,
                src_layout,
                target.image,
                vk::ImageLayout::TRANSFER_DST_OPTIMAL,
                &[region],
            );
            dev.cmd_pipeline_barrier(
                cmd,
                vk::PipelineStageFlags::TRANSFER,
                vk::PipelineStageFlags::BOTTOM_OF_PIPE,
                vk::DependencyFlags::empty(),
                &[],
                &[],
                &[to_present],
            );
        }
        self.transition(display, (src_layout, vk::ImageLayout::GENERAL));
        Ok(())
    }
}

/// How long a submission may run before it counts as hung: $TRISAMPLE_GPU_TIMEOUT_S, else 600 s.
fn gpu_timeout() -> std::time::Duration {
    let secs = std::env::var("TRISAMPLE_GPU_TIMEOUT_S").ok().and_then(|v| v.parse::<u64>().ok()).unwrap_or(600);
    std::time::Duration::from_secs(secs.max(1))
}

/// The accesses an image in `layout` may see here: a transfer layout only its transfer, GENERAL
/// (the storage images' layout) shader and transfer reads and writes.
fn layout_access(layout: vk::ImageLayout) -> vk::AccessFlags {
    match layout {
        vk::ImageLayout::TRANSFER_SRC_OPTIMAL => vk::AccessFlags::TRANSFER_READ,
        vk::ImageLayout::TRANSFER_DST_OPTIMAL => vk::AccessFlags::TRANSFER_WRITE,
        _ => {
            vk::AccessFlags::SHADER_READ
                | vk::AccessFlags::SHADER_WRITE
                | vk::AccessFlags::TRANSFER_READ
                | vk::AccessFlags::TRANSFER_WRITE
        }
    }
}
