//! One frame end to end: the scene on the GPU, the sampling plan's passes (trace, refine, trace
//! marked, resolve in strips), and the frame's statistics (GPU timestamps and counters).
//!
//! Frames are submitted into `FRAMES_IN_FLIGHT` reusable slots and finished in order, so a loop
//! records frame N + 1 while the GPU runs frame N and reads N's timestamps and counters only after
//! that (`submit` / `finish`; `render` is one of each). Every frame of a shape shares one set of
//! level images: a barrier at the start of each frame orders it after the one before on the queue.

mod camera_control;
mod capture;
mod edges;
mod objects;
pub mod pass;
mod passes;
mod pipelines;
mod post_targets;
mod queue;
mod scene_gpu;
mod sets;
mod settings;
mod stats;
mod targets;
pub mod temporal;

pub use capture::{Capture, DecideInput, LevelCapture};
pub use pass::{PassId, PassKind, PassTime};
pub use settings::{BackendChoice, BackendPick, BackendReason, RenderSettings, View};
pub use stats::{Finished, Frame, FrameStats, LevelStats, Readback, TraversalCounts};

use crate::accel::{AccelStats, SceneAccel};
use crate::gpu::{Buffer, BufferDesc, BufferUsage, Gpu, GpuDesc, HostGate, MemoryLocation, PresentTarget};
use crate::image_io::Rgba8Image;
use crate::layout::*;
use crate::oracles::cover::ScreenCamera;
use crate::sampling::plan_frame;
use crate::scene::{Scene, ShadingFeatures, WorldGeometry};
use crate::shaders::Backend;
use anyhow::{bail, Context, Result};
use glam::Vec3;
use passes::{groups, metric_code};
use pipelines::Pipelines;
use queue::{FrameQueue, Job};
use scene_gpu::{upload_scene, SceneBuffers};
use std::sync::Arc;
use std::time::Instant;
use targets::Targets;

/// Counters slots: one per level.
const MAX_LEVELS: usize = 16;

/// Renders frames of one scene on one GPU and back-end.
pub struct Renderer {
    targets: Option<(RenderSettings, bool, Targets)>,
    pipelines: Pipelines,
    frame_ubo: Buffer,
    counters: Buffer,
    queue: FrameQueue,
    /// The edge-mask pass, made on first use (`edge_mask`).
    edges: Option<edges::EdgePass>,
    /// The object key of every world triangle (`objects.rs`).
    object_keys: Buffer,
    /// What temporal reuse keeps between frames.
    history: temporal::History,
    /// The settings the history was made with (temporal frames): other settings reset it.
    history_settings: Option<RenderSettings>,
    /// Hysteresis: the remembered levels' flags hold the previous frame's decision (false after
    /// new targets or a reset: the next frame decides afresh).
    flags_remembered: bool,
    accel: SceneAccel,
    pub accel_stats: AccelStats,
    scene_buffers: SceneBuffers,
    scene: Scene,
    pub backend: Backend,
    /// Why `backend` (JSON `backend_reason`).
    pub backend_reason: BackendReason,
    /// What the pipelines were specialised to.
    pub features: ShadingFeatures,
    /// The trace passes count node visits and triangle tests (compute BVH only).
    count_traversal: bool,
    // Last: everything above frees into this device.
    gpu: Gpu,
}

impl Renderer {
    /// A renderer whose pipelines are specialised to what the scene's materials use.
    pub fn new(gpu_desc: &GpuDesc, choice: BackendChoice, scene: Scene) -> Result<Renderer> {
        let features = ShadingFeatures::of(&scene);
        Renderer::with_features(gpu_desc, choice, scene, features)
    }

    /// A renderer with pipelines compiled for `features` (`ShadingFeatures::ALL`: the generic
    /// pipeline, to measure what specialisation saves). Features the scene uses are always on.
    pub fn with_features(
        gpu_desc: &GpuDesc,
        choice: BackendChoice,
        scene: Scene,
        features: ShadingFeatures,
    ) -> Result<Renderer> {
        Renderer::open(gpu_desc, choice, scene, features, false)
    }

    /// A renderer whose trace passes also count node visits and triangle tests
    /// (`FrameStats::traversal`, compute BVH only). The counting costs time: report its counts,
    /// never its timings.
    pub fn counting_traversal(gpu_desc: &GpuDesc, choice: BackendChoice, scene: Scene) -> Result<Renderer> {
        let features = ShadingFeatures::of(&scene);
        Renderer::open(gpu_desc, choice, scene, features, true)
    }

    fn open(
        gpu_desc: &GpuDesc,
        choice: BackendChoice,
        scene: Scene,
        features: ShadingFeatures,
        count_traversal: bool,
    ) -> Result<Renderer> {
        scene.validate()?;
        let used = ShadingFeatures::of(&scene);
        let features = features.union(&used);
        let gpu = Gpu::new(&GpuDesc { want_ray_query: choice.wants_ray_query(), ..gpu_desc.clone() })?;
        let BackendPick { backend, reason: backend_reason } = choice.resolve(&gpu)?;
        let geo = WorldGeometry::from_scene(&scene);
        let scene_buffers = upload_scene(&gpu, &scene, geo)?;
        let (accel, accel_stats) = SceneAccel::build(&gpu, backend, &scene, &scene_buffers.geo)?;
        let object_keys = objects::upload_object_keys(&gpu, &scene_buffers.geo)?;
        let pipelines = passes::pipelines(&pipelines::PipelineContext {
            gpu: &gpu,
            backend,
            features: &features,
            count_traversal,
        })?;
        let frame_ubo = gpu.create_buffer(&BufferDesc::new(
            "frame.uniforms",
            std::mem::size_of::<FrameUniforms>() as u64,
            BufferUsage::UNIFORM | BufferUsage::TRANSFER_DST,
            MemoryLocation::GpuOnly,
        ))?;
        let counters_size = (MAX_LEVELS * std::mem::size_of::<Counters>()) as u64;
        let counters = gpu.create_buffer(&BufferDesc::new(
            "frame.counters",
            counters_size,
            BufferUsage::STORAGE | BufferUsage::TRANSFER_SRC | BufferUsage::TRANSFER_DST,
            MemoryLocation::GpuOnly,
        ))?;
        let queue = FrameQueue::new(&gpu, counters_size)?;
        Ok(Renderer {
            targets: None,
            pipelines,
            frame_ubo,
            counters,
            queue,
            edges: None,
            object_keys,
            history: temporal::History::default(),
            history_settings: None,
            flags_remembered: false,
            accel,
            accel_stats,
            scene_buffers,
            scene,
            backend,
            backend_reason,
            count_traversal: count_traversal && backend == Backend::Bvh,
            features,
            gpu,
        })
    }

    pub fn gpu(&self) -> &Gpu {
        &self.gpu
    }

    pub fn scene(&self) -> &Scene {
        &self.scene
    }

    /// Frames submitted and not yet finished.
    pub fn in_flight(&self) -> usize {
        self.queue.len()
    }

    /// Frames in flight the GPU is still running (not yet finished on the device, whether or
    /// not `finish` has collected them), without waiting.
    pub fn running(&self) -> Result<usize> {
        self.queue.running(&self.gpu)
    }

    /// Renders one frame and waits for it: the tone-mapped image and the radiance.
    pub fn render(&mut self, settings: &RenderSettings) -> Result<Frame> {
        if self.in_flight() > 0 {
            bail!("render: {} frame(s) still in flight; finish them first", self.in_flight());
        }
        self.submit(settings, Readback::ALL)?;
        self.finish()?.into_frame()
    }

    /// Records and submits a frame without waiting for it (at most `FRAMES_IN_FLIGHT` at once).
    pub fn submit(&mut self, settings: &RenderSettings, readback: Readback) -> Result<()> {
        self.submit_with(settings, readback, None, false, None)
    }

    /// `submit`, the frame held back on the GPU until `gate` opens: lets a test order frames by
    /// what has run rather than by how long it takes.
    pub fn submit_gated(&mut self, settings: &RenderSettings, readback: Readback, gate: &Arc<HostGate>) -> Result<()> {
        self.submit_with(settings, readback, None, false, Some(gate))
    }

    /// Submits a frame that ends by copying its display image into an acquired swapchain image.
    pub fn submit_present(
        &mut self,
        settings: &RenderSettings,
        target: &PresentTarget,
        readback: Readback,
    ) -> Result<()> {
        self.submit_with(settings, readback, Some(target), false, None)
    }

    /// Presents an image drawn on the host (the viewer's sample-map overlay): uploaded into the
    /// display image of the last frame's size and copied to the swapchain image like a frame.
    pub fn submit_image(&mut self, image: &Rgba8Image, target: &PresentTarget) -> Result<()> {
        self.queue.check_room()?;
        let (_, _, targets) = self.targets.as_ref().context("submit_image: no frame rendered yet")?;
        if [targets.display.width, targets.display.height] != [image.width, image.height] {
            bail!(
                "submit_image: a {}x{} image for a {}x{} display",
                image.width,
                image.height,
                targets.display.width,
                targets.display.height
            );
        }
        let index = self.queue.idle_slot()?;
        let slot = self.queue.slot_mut(index);
        let bytes = u64::from(image.width) * u64::from(image.height) * 4;
        if slot.staging.as_ref().is_none_or(|b| b.size != bytes) {
            slot.staging = None;
            let name = format!("frame{index}.upload");
            let desc = BufferDesc::new(&name, bytes, BufferUsage::TRANSFER_SRC, MemoryLocation::CpuToGpu);
            slot.staging = Some(self.gpu.create_buffer(&desc)?);
        }
        let staging = slot.staging.as_mut().context("staging buffer")?;
        let bgra = target.bgra();
        let packed: Vec<u32> =
            image.pixels.iter().map(|p| u32::from_le_bytes(if bgra { [p[2], p[1], p[0], p[3]] } else { *p })).collect();
        staging.write(&packed)?;
        let mut rec = self.gpu.begin_frame(&mut slot.slot, 0)?;
        rec.barrier();
        rec.copy_buffer_to_image(staging, &targets.display);
        rec.copy_to_present(&targets.display, target)?;
        self.gpu.submit_frame(rec, Some(target))?;
        let job = Job {
            levels: Vec::new(),
            passes: Vec::new(),
            width: image.width,
            height: image.height,
            readback: Readback::NONE,
            bgra,
            level_bytes: 0,
            start: Instant::now(),
            temporal: false,
            count_traversal: false,
        };
        self.queue.push(index, job);
        Ok(())
    }

    fn submit_with(
        &mut self,
        settings: &RenderSettings,
        readback: Readback,
        present: Option<&PresentTarget>,
        capture: bool,
        gate: Option<&Arc<HostGate>>,
    ) -> Result<()> {
        settings.validate()?;
        self.queue.check_room()?;
        let start = Instant::now();
        let new_settings = settings.sampling.temporal && self.history_settings.as_ref() != Some(settings);
        if !self.targets_match(settings, capture) || new_settings {
            // New images hold no history, and history made with other settings (τ, bounces,
            // exposure...) would stay frozen where it is complete. Before the jitter, which
            // follows the history.
            self.reset_history();
            self.history_settings = Some(settings.clone());
        }
        // The camera's uniforms (the lattice jitter is not among them) and the history after
        // this frame, which decides the jitter.
        let uniforms = self.frame_uniforms(settings);
        let next = self.history.after(uniforms);
        let jittered = self.jittered(settings, &next);
        let settings = jittered.as_ref().unwrap_or(settings);
        self.prepare_targets(settings, capture)?;
        let index = self.queue.idle_slot()?;
        self.queue.prepare_readback(&self.gpu, index, settings, readback)?;
        let (_, _, targets) = self.targets.as_ref().context("render targets")?;
        let bgra = present.is_some_and(|p| p.bgra());
        let complete = temporal::complete_frames_of(&settings.sampling);
        let temporal =
            targets.plan.temporal.then(|| temporal::push(&self.history, &next, settings.exposure, bgra, complete));
        let slot = self.queue.slot_mut(index);
        let mut rec = self.gpu.begin_frame(&mut slot.slot, targets.plan.passes())?;
        let frame = passes::FrameContext {
            pipelines: &self.pipelines,
            targets,
            settings,
            bgra,
            radiance: readback.radiance || targets.plan.temporal,
            temporal,
            triangle_count: self.scene_buffers.triangle_count,
            hysteresis: if self.flags_remembered { settings.sampling.effective_hysteresis() } else { 0.0 },
            supports: passes::supports(&targets.plan),
        };
        passes::record_frame(&mut rec, &frame, &uniforms, &self.frame_ubo, &self.counters)?;
        rec.copy_buffer(&self.counters, &slot.counters, slot.counters.size);
        if let Some(b) = &slot.display {
            rec.copy_image_to_buffer(&targets.display, b);
        }
        if let Some(b) = &slot.radiance {
            // Temporal: the blended result (its alpha, the frames history holds, is set to 1 on
            // read-back).
            let source = targets.temporal.as_ref().map_or(&targets.radiance, |t| &t.history_before);
            rec.copy_image_to_buffer(source, b);
        }
        if let Some(target) = present {
            rec.copy_to_present(&targets.display, target)?;
        }
        rec.barrier_to_host();
        self.gpu.submit_frame_gated(rec, present, gate)?;
        let job = Job {
            levels: targets.plan.counted_levels(),
            passes: targets.plan.steps.iter().map(|&step| PassId::of(step)).collect(),
            width: settings.width,
            height: settings.height,
            readback,
            bgra: present.is_some_and(|p| p.bgra()),
            level_bytes: targets.level_bytes,
            start,
            temporal: targets.plan.temporal,
            count_traversal: self.count_traversal,
        };
        self.queue.push(index, job);
        self.flags_remembered = targets.plan.remembered_levels().next().is_some();
        if targets.plan.temporal {
            self.history = next;
        }
        Ok(())
    }

    /// Temporal frames: the settings with this frame's lattice jitter added (None otherwise).
    fn jittered(&self, s: &RenderSettings, next: &temporal::History) -> Option<RenderSettings> {
        if !s.sampling.temporal {
            return None;
        }
        let spacing = 1.0 / s.sampling.effective_ss() as f32;
        let [dx, dy] = next.jitter(spacing);
        let mut j = s.clone();
        j.sampling.offset = [s.sampling.offset[0] + dx, s.sampling.offset[1] + dy];
        Some(j)
    }

    /// Forgets temporal history: the next temporal frame starts afresh (a cut, a new path).
    pub fn reset_history(&mut self) {
        self.history = temporal::History::default();
        self.flags_remembered = false;
    }

    /// Waits for the oldest frame in flight and returns its results.
    pub fn finish(&mut self) -> Result<Finished> {
        self.queue.finish(&self.gpu)
    }

    /// The camera the coverage pass projects with at `s`'s screen (the frame's uniforms), for
    /// its host twin `oracles::cover::flag_slivers`.
    pub fn screen_camera(&self, s: &RenderSettings) -> ScreenCamera {
        let geo = &self.scene_buffers.geo;
        ScreenCamera::of(&self.scene.camera, geo.to_local(self.scene.camera.eye), s.width, s.height)
    }

    /// The world triangles as uploaded: camera-relative positions, instances flattened.
    pub fn world_triangles(&self) -> &[[Vec3; 3]] {
        &self.scene_buffers.geo.triangles
    }

    fn frame_uniforms(&self, s: &RenderSettings) -> FrameUniforms {
        let cam = self.screen_camera(s);
        let v4 = |v: Vec3| [v.x, v.y, v.z, 0.0];
        FrameUniforms {
            cam_eye: v4(cam.eye),
            cam_right: v4(cam.right),
            cam_up: v4(cam.up),
            cam_forward: v4(cam.forward),
            background: v4(self.scene.background),
            screen: [s.width, s.height],
            // Without specular or transmissive materials no chain continues: no bounces.
            max_bounces: if self.features.needs_bounces() { s.bounces } else { 0 },
            light_samples: s.light_samples,
            light_count: self.scene_buffers.light_count,
            triangle_count: self.scene_buffers.triangle_count,
            exposure: s.exposure,
            punctual_count: self.scene_buffers.punctual_count,
        }
    }

    /// Whether the targets made last fit a frame of this shape.
    fn targets_match(&self, settings: &RenderSettings, capture: bool) -> bool {
        self.targets.as_ref().is_some_and(|(old, old_capture, _)| {
            old.width == settings.width
                && old.height == settings.height
                && old.sampling.shape() == settings.sampling.shape()
                && *old_capture == capture
        })
    }

    /// Makes the targets of this frame's shape.
    fn prepare_targets(&mut self, settings: &RenderSettings, capture: bool) -> Result<()> {
        let mut plan = plan_frame(settings.width, settings.height, &settings.sampling)?;
        // Without a base-colour texture a sample's colour is the same at every footprint (other
        // maps do not change with it: the texture detail measures the base colour alone).
        plan.prefiltered &= self.scene.materials.iter().any(|m| m.base_color_texture.is_some());
        if settings.view == View::Traced {
            plan.show_traced()?;
        }
        if self.targets_match(settings, capture) {
            // Same images; the plan still carries this frame's lattice offset.
            let (old, _, targets) = self.targets.as_mut().context("render targets")?;
            *old = settings.clone();
            targets.plan = plan;
            return Ok(());
        }
        // Frames in flight use the old images: let them finish before those go.
        self.queue.drain(&self.gpu)?;
        self.targets = None;
        if plan.levels.len() > MAX_LEVELS {
            bail!("{} levels: at most {MAX_LEVELS}", plan.levels.len());
        }
        let shared = targets::Shared {
            gpu: &self.gpu,
            pipelines: &self.pipelines,
            scene: &self.scene_buffers,
            accel: &self.accel,
            frame_ubo: &self.frame_ubo,
            counters: &self.counters,
            object_keys: &self.object_keys,
        };
        let targets = Targets::new(&shared, settings.width, settings.height, plan, capture)?;
        self.targets = Some((settings.clone(), capture, targets));
        Ok(())
    }
}
