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
mod pipelines;
mod post;
mod post_targets;
mod scene_gpu;
mod settings;
mod targets;
pub mod temporal;

pub use capture::{Capture, DecideInput, LevelCapture};
pub use settings::{BackendChoice, RenderSettings};

use crate::accel::{AccelStats, SceneAccel};
use crate::gpu::{
    Buffer, BufferDesc, BufferUsage, FrameSlot, Gpu, GpuDesc, MemoryLocation, PassTiming, PresentTarget, Recorder,
    FRAMES_IN_FLIGHT,
};
use crate::image_io::Rgba8Image;
use crate::layout::*;
use crate::sampling::coverage::ScreenCamera;
use crate::sampling::lattice::{reach, support_table, SUPPORT_CLASSES};
use crate::sampling::{
    bits, plan_frame, CountedLevel, FramePlan, Lattice, Level, Metric, Pattern, Rows, Rule, Step, TraceMode,
};
use crate::scene::{Scene, ShadingFeatures, WorldGeometry};
use crate::shaders::Backend;
use anyhow::{bail, Context, Result};
use glam::Vec3;
use pipelines::Pipelines;
use scene_gpu::{upload_scene, SceneBuffers};
use std::collections::VecDeque;
use std::time::Instant;
use targets::Targets;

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
    pub passes: Vec<PassTiming>,
    pub gpu_timing: bool,
    /// Coarsest first.
    pub levels: Vec<LevelStats>,
    /// GPU memory of the frame's sample stores (`sampling::memory`).
    pub level_bytes: u64,
}

impl FrameStats {
    /// Sum of every pass's GPU time.
    pub fn gpu_ms(&self) -> f64 {
        self.passes.iter().map(|p| p.gpu_ms).sum()
    }

    /// Sum of the trace passes' GPU time.
    pub fn trace_ms(&self) -> f64 {
        self.passes.iter().filter(|p| p.name.starts_with("trace")).map(|p| p.gpu_ms).sum()
    }
}

/// A rendered frame: the tone-mapped image, the linear radiance behind it, and its cost.
pub struct Frame {
    pub image: Rgba8Image,
    /// Linear radiance per screen pixel (RGBA32F, A = 1).
    pub hdr: Vec<[f32; 4]>,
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
}

/// Counters slots: one per level.
const MAX_LEVELS: usize = 16;

/// A frame slot and the host-visible buffers its frame copies into.
struct Slot {
    slot: FrameSlot,
    counters: Buffer,
    display: Option<Buffer>,
    radiance: Option<Buffer>,
    /// Host images uploaded for presentation (`submit_image`).
    staging: Option<Buffer>,
    job: Option<Job>,
}

/// What a submitted frame needs to be finished.
struct Job {
    levels: Vec<CountedLevel>,
    width: u32,
    height: u32,
    readback: Readback,
    /// The display image holds BGRA bytes (it was made for a BGRA swapchain).
    bgra: bool,
    level_bytes: u64,
    start: Instant,
    /// The radiance read back is temporal history: alpha holds its frame count.
    temporal: bool,
}

/// Renders frames of one scene on one GPU and back-end.
pub struct Renderer {
    targets: Option<(RenderSettings, bool, Targets)>,
    pipelines: Pipelines,
    frame_ubo: Buffer,
    counters: Buffer,
    slots: Vec<Slot>,
    /// Slots in flight, oldest first.
    in_flight: VecDeque<usize>,
    /// Frames finished early (their targets had to go), returned by `finish` first.
    done: VecDeque<Finished>,
    /// The edge-mask pass, made on first use (`edge_mask`).
    edges: Option<edges::EdgePass>,
    /// The object key of every world triangle (`objects.rs`).
    object_keys: Buffer,
    /// What temporal reuse keeps between frames.
    history: temporal::History,
    /// Hysteresis: the remembered levels' flags hold the previous frame's decision (false after
    /// new targets or a reset: the next frame decides afresh).
    flags_remembered: bool,
    accel: SceneAccel,
    pub accel_stats: AccelStats,
    scene_buffers: SceneBuffers,
    scene: Scene,
    pub backend: Backend,
    /// What the pipelines were specialised to.
    pub features: ShadingFeatures,
    // Last: everything above frees into this device.
    gpu: Gpu,
}

fn host_buffer(gpu: &Gpu, name: &str, bytes: u64) -> Result<Buffer> {
    gpu.create_buffer(&BufferDesc::new(name, bytes.max(16), BufferUsage::TRANSFER_DST, MemoryLocation::GpuToCpu))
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
        scene.validate()?;
        let used = ShadingFeatures::of(&scene);
        let features = features.union(&used);
        let gpu = Gpu::new(&GpuDesc { want_ray_query: choice != BackendChoice::Bvh, ..gpu_desc.clone() })?;
        let backend = choice.resolve(&gpu)?;
        let geo = WorldGeometry::from_scene(&scene);
        let scene_buffers = upload_scene(&gpu, &scene, geo)?;
        let (accel, accel_stats) = SceneAccel::build(&gpu, backend, &scene, &scene_buffers.geo)?;
        let object_keys = objects::upload_object_keys(&gpu, &scene_buffers.geo)?;
        let pipelines = Pipelines::new(&gpu, backend, &features)?;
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
        let slots = (0..FRAMES_IN_FLIGHT)
            .map(|i| {
                Ok(Slot {
                    slot: gpu.create_frame_slot(&format!("frame{i}"))?,
                    counters: host_buffer(&gpu, &format!("frame{i}.counters_readback"), counters_size)?,
                    display: None,
                    radiance: None,
                    staging: None,
                    job: None,
                })
            })
            .collect::<Result<Vec<_>>>()?;
        Ok(Renderer {
            targets: None,
            pipelines,
            frame_ubo,
            counters,
            slots,
            in_flight: VecDeque::new(),
            done: VecDeque::new(),
            edges: None,
            object_keys,
            history: temporal::History::default(),
            flags_remembered: false,
            accel,
            accel_stats,
            scene_buffers,
            scene,
            backend,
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
        self.in_flight.len() + self.done.len()
    }

    /// Frames in flight the GPU is still running (not yet finished on the device, whether or
    /// not `finish` has collected them), without waiting.
    pub fn running(&self) -> Result<usize> {
        let mut n = 0;
        for &i in &self.in_flight {
            n += usize::from(!self.gpu.frame_done(&self.slots[i].slot)?);
        }
        Ok(n)
    }

    /// Renders one frame and waits for it: the tone-mapped image and the radiance.
    pub fn render(&mut self, settings: &RenderSettings) -> Result<Frame> {
        if self.in_flight() > 0 {
            bail!("render: {} frame(s) still in flight; finish them first", self.in_flight());
        }
        self.submit(settings, Readback::ALL)?;
        let f = self.finish()?;
        let image = f.image.context("display read-back")?;
        let hdr = f.hdr.context("radiance read-back")?;
        Ok(Frame { image, hdr, stats: f.stats })
    }

    /// Records and submits a frame without waiting for it (at most `FRAMES_IN_FLIGHT` at once).
    pub fn submit(&mut self, settings: &RenderSettings, readback: Readback) -> Result<()> {
        self.submit_with(settings, readback, None, false)
    }

    /// Submits a frame that ends by copying its display image into an acquired swapchain image.
    pub fn submit_present(
        &mut self,
        settings: &RenderSettings,
        target: &PresentTarget,
        readback: Readback,
    ) -> Result<()> {
        self.submit_with(settings, readback, Some(target), false)
    }

    /// Presents an image drawn on the host (the viewer's sample-map overlay): uploaded into the
    /// display image of the last frame's size and copied to the swapchain image like a frame.
    pub fn submit_image(&mut self, image: &Rgba8Image, target: &PresentTarget) -> Result<()> {
        if self.in_flight() >= FRAMES_IN_FLIGHT {
            bail!("{} frames already in flight: finish one first", self.in_flight());
        }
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
        let index = self.idle_slot()?;
        let slot = &mut self.slots[index];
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
            width: image.width,
            height: image.height,
            readback: Readback::NONE,
            bgra,
            level_bytes: 0,
            start: Instant::now(),
            temporal: false,
        };
        slot.job = Some(job);
        self.in_flight.push_back(index);
        Ok(())
    }

    fn idle_slot(&self) -> Result<usize> {
        (0..FRAMES_IN_FLIGHT)
            .map(|k| (self.in_flight.back().map_or(0, |&b| b + 1) + k) % FRAMES_IN_FLIGHT)
            .find(|&i| !self.slots[i].slot.pending())
            .context("no idle frame slot")
    }

    fn submit_with(
        &mut self,
        settings: &RenderSettings,
        readback: Readback,
        present: Option<&PresentTarget>,
        capture: bool,
    ) -> Result<()> {
        settings.validate()?;
        if self.in_flight() >= FRAMES_IN_FLIGHT {
            bail!("{} frames already in flight: finish one first", self.in_flight());
        }
        let start = Instant::now();
        let jittered = self.jittered(settings);
        let settings = jittered.as_ref().unwrap_or(settings);
        if self.prepare_targets(settings, capture)? {
            // New images: no history in them.
            self.reset_history();
        }
        let index = self.idle_slot()?;
        self.prepare_readback(index, settings, readback)?;
        let (_, _, targets) = self.targets.as_ref().context("render targets")?;
        let uniforms = self.frame_uniforms(settings);
        let bgra = present.is_some_and(|p| p.bgra());
        let temporal = targets
            .plan
            .temporal
            .then(|| temporal::push(&self.history, settings.width, settings.height, settings.exposure, bgra));
        let slot = &mut self.slots[index];
        let mut rec = self.gpu.begin_frame(&mut slot.slot, targets.plan.passes())?;
        let frame = FrameContext {
            pipelines: &self.pipelines,
            targets,
            settings,
            bgra,
            radiance: readback.radiance || targets.plan.temporal,
            temporal,
            triangle_count: self.scene_buffers.triangle_count,
            hysteresis: if self.flags_remembered { settings.sampling.hysteresis } else { 0.0 },
            supports: supports(&targets.plan),
        };
        record_frame(&mut rec, &frame, &uniforms, &self.frame_ubo, &self.counters)?;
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
        self.gpu.submit_frame(rec, present)?;
        slot.job = Some(Job {
            levels: targets.plan.counted_levels(),
            width: settings.width,
            height: settings.height,
            readback,
            bgra: present.is_some_and(|p| p.bgra()),
            level_bytes: targets.level_bytes,
            start,
            temporal: targets.plan.temporal,
        });
        self.in_flight.push_back(index);
        self.flags_remembered = targets.plan.remembered_levels().next().is_some();
        if targets.plan.temporal {
            self.history = temporal::History { frame: self.history.frame + 1, previous: Some(uniforms) };
        }
        Ok(())
    }

    /// Temporal frames: the settings with this frame's lattice jitter added (None otherwise).
    fn jittered(&self, s: &RenderSettings) -> Option<RenderSettings> {
        if !s.sampling.temporal {
            return None;
        }
        let spacing = 1.0 / s.sampling.effective_ss() as f32;
        let [dx, dy] = temporal::jitter(self.history.frame, spacing);
        let mut j = s.clone();
        j.sampling.offset = [s.sampling.offset[0] + dx, s.sampling.offset[1] + dy];
        Some(j)
    }

    /// Forgets temporal history: the next temporal frame starts afresh (a cut, a new path).
    pub fn reset_history(&mut self) {
        self.history = temporal::History::default();
        self.flags_remembered = false;
    }

    /// (Re)creates the slot's read-back buffers for this frame's size and wishes.
    fn prepare_readback(&mut self, index: usize, s: &RenderSettings, readback: Readback) -> Result<()> {
        let gpu = &self.gpu;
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
    pub fn finish(&mut self) -> Result<Finished> {
        if let Some(f) = self.done.pop_front() {
            return Ok(f);
        }
        let index = self.in_flight.pop_front().context("finish: no frame in flight")?;
        let slot = &mut self.slots[index];
        let passes = self.gpu.finish_frame(&mut slot.slot)?;
        let job = slot.job.take().context("a frame slot without its job")?;
        let counters: Vec<Counters> = slot.counters.read()?;
        let image = match (&slot.display, job.readback.display) {
            (Some(b), true) => {
                let mut packed = b.read::<u32>()?;
                if job.bgra {
                    // Back to R, G, B, A bytes: swap the first and third.
                    for p in &mut packed {
                        *p = (*p & 0xff00_ff00) | ((*p & 0xff) << 16) | ((*p >> 16) & 0xff);
                    }
                }
                Some(Rgba8Image::from_packed(job.width, job.height, &packed))
            }
            _ => None,
        };
        let hdr = match (&slot.radiance, job.readback.radiance) {
            (Some(b), true) => {
                let mut hdr = b.read::<[f32; 4]>()?;
                if job.temporal {
                    hdr.iter_mut().for_each(|p| p[3] = 1.0);
                }
                Some(hdr)
            }
            _ => None,
        };
        let frame_ms = job.start.elapsed().as_secs_f64() * 1e3;
        let mut stats =
            frame_stats(&job.levels, &counters, passes, self.gpu.has_timestamps(), frame_ms, job.level_bytes);
        (stats.width, stats.height) = (job.width, job.height);
        Ok(Finished { stats, image, hdr })
    }

    /// Finishes every frame in flight, keeping the results for `finish`.
    fn drain(&mut self) -> Result<()> {
        while !self.in_flight.is_empty() {
            let f = self.finish()?;
            self.done.push_back(f);
        }
        Ok(())
    }

    /// The camera the coverage pass projects with at `s`'s screen (the frame's uniforms), for
    /// its host twin `sampling::coverage::flag_slivers`.
    pub fn screen_camera(&self, s: &RenderSettings) -> ScreenCamera {
        let u = self.frame_uniforms(s);
        let v3 = |v: [f32; 4]| Vec3::new(v[0], v[1], v[2]);
        ScreenCamera {
            eye: v3(u.cam_eye),
            forward: v3(u.cam_forward),
            right: v3(u.cam_right),
            up: v3(u.cam_up),
            screen: u.screen,
        }
    }

    /// The world triangles as uploaded: camera-relative positions, instances flattened.
    pub fn world_triangles(&self) -> &[[Vec3; 3]] {
        &self.scene_buffers.geo.triangles
    }

    fn frame_uniforms(&self, s: &RenderSettings) -> FrameUniforms {
        let cam = &self.scene.camera;
        let geo = &self.scene_buffers.geo;
        let eye = geo.to_local(cam.eye);
        let forward = (cam.target - cam.eye).normalize();
        let right = forward.cross(cam.up).normalize();
        let up = right.cross(forward);
        let tan_half = (cam.fov_y_deg.to_radians() * 0.5).tan();
        let aspect = s.width as f32 / s.height as f32;
        let v4 = |v: Vec3| [v.x, v.y, v.z, 0.0];
        FrameUniforms {
            cam_eye: v4(eye),
            cam_right: v4(right * tan_half * aspect),
            cam_up: v4(up * tan_half),
            cam_forward: v4(forward),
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

    /// Makes the targets of this frame's shape; true when they are new.
    fn prepare_targets(&mut self, settings: &RenderSettings, capture: bool) -> Result<bool> {
        let plan = plan_frame(settings.width, settings.height, &settings.sampling)?;
        let shape_matches = |old: &RenderSettings, old_capture: bool| {
            old.width == settings.width
                && old.height == settings.height
                && old.sampling.shape() == settings.sampling.shape()
                && old_capture == capture
        };
        if let Some((old, _, targets)) = self.targets.as_mut().filter(|(old, c, _)| shape_matches(old, *c)) {
            // Same images; the plan still carries this frame's lattice offset.
            *old = settings.clone();
            targets.plan = plan;
            return Ok(false);
        }
        // Frames in flight use the old images: let them finish before those go.
        self.drain()?;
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
        Ok(true)
    }
}

/// What recording a frame reads.
struct FrameContext<'a> {
    pipelines: &'a Pipelines,
    targets: &'a Targets,
    settings: &'a RenderSettings,
    /// The display image is copied to a BGRA swapchain.
    bgra: bool,
    /// The linear radiance is read back (or blended with history): the passes that make the
    /// screen write it.
    radiance: bool,
    /// Temporal frames: the temporal pass's push constants.
    temporal: Option<TemporalPush>,
    /// World triangles (the coverage pass's invocations).
    triangle_count: u32,
    /// The decisions' hysteresis this frame (0 when there is no previous decision to keep).
    hysteresis: f32,
    /// This frame's support tables, computed once for the refinements, the resolve and the
    /// block maps.
    supports: Supports,
}

/// The frame's commands: uniforms and counters reset, the plan's steps with a barrier after each.
fn record_frame(
    rec: &mut Recorder,
    f: &FrameContext,
    uniforms: &FrameUniforms,
    frame_ubo: &Buffer,
    counters: &Buffer,
) -> Result<()> {
    rec.barrier(); // after the frame before it on the queue, which used the same images
    rec.update(frame_ubo, 0, bytemuck::bytes_of(uniforms));
    rec.fill(counters, 0);
    if let Some(table) = &f.targets.support {
        rec.update(table, 0, bytemuck::cast_slice(&f.supports.table));
    }
    // Decisions and refinements set their bits with atomic ORs.
    for lt in &f.targets.levels {
        for bits in [&lt.traced, &lt.flags, &lt.block_bits].into_iter().flatten() {
            rec.fill(bits, 0);
        }
    }
    rec.barrier();
    for step in &f.targets.plan.steps {
        record_step(rec, f, *step)?;
        rec.barrier();
    }
    Ok(())
}

fn record_step(rec: &mut Recorder, f: &FrameContext, step: Step) -> Result<()> {
    let (p, t, s) = (f.pipelines, f.targets, f.settings);
    let plan = &t.plan;
    let finest = plan.levels.len() - 1;
    // The finest level's image is its strip: it holds rows from the strip's first on.
    let store_row0 = |level: usize, rows: Rows| if level == finest { rows.first } else { 0 };
    let trace_push = |level: usize, mode: u32, rows: Rows| {
        let mut push = trace_push(&plan.levels[level], level, mode, rows, store_row0(level, rows));
        push.record_hits = t.levels[level].hits.is_some() as u32;
        push.write_geo = t.levels[level].geo.is_some() as u32;
        if s.sampling.lattice == Lattice::Nested {
            // Nested samples may be reused at the finest level: its footprint for textures.
            push.cone_spacing = plan.finest().spacing;
        }
        push
    };
    match step {
        Step::TraceAll { level, rows } => {
            let lv = &plan.levels[level];
            let mut push = trace_push(level, TRACE_ALL, rows);
            if plan.direct {
                push.output_kind = OUTPUT_SCREEN;
                let (bgra, radiance) = post::trace_output_flags(f);
                push.bgra = bgra as u32;
                push.write_radiance = radiance as u32;
            }
            rec.begin_pass(&format!("trace.level{level}"))?;
            rec.dispatch(&p.trace, &t.levels[level].trace_set, bytemuck::bytes_of(&push), groups(lv.width, rows.count));
        }
        Step::Decide { level } => {
            let lv = &plan.levels[level];
            let (reach, fine_blocks) = block_map_of(f, level);
            let push = DecidePush {
                dims: [lv.width, lv.height],
                tri: lv.is_tri() as u32,
                threshold: s.sampling.threshold,
                record_decisions: t.levels[level].decisions.is_some() as u32,
                metric: metric_code(s.sampling.metric),
                spacing: lv.spacing,
                history: f.temporal.as_ref().is_some_and(|t| t.history_valid != 0) as u32,
                origin: lv.origin,
                hysteresis: f.hysteresis,
                reach,
                fine_blocks,
            };
            let set = t.levels[level].decide_set.as_ref().context("decide set")?;
            // Named after the level it decides for, so a level's time includes its decision.
            rec.begin_pass(&format!("decide.level{}", level + 1))?;
            rec.dispatch(&p.decide, set, bytemuck::bytes_of(&push), groups(lv.width, lv.height));
        }
        Step::Cover { level } => {
            let lv = &plan.levels[level];
            let (reach, fine_blocks) = block_map_of(f, level);
            let push = CoverPush {
                dims: [lv.width, lv.height],
                origin: lv.origin,
                spacing: lv.spacing,
                tri: lv.is_tri() as u32,
                reach,
                fine_blocks,
                ..Default::default()
            };
            let set = t.levels[level].cover_set.as_ref().context("cover set")?;
            // Named like its decision, so the level's time includes it.
            rec.begin_pass(&format!("cover.level{}", level + 1))?;
            let groups = triangle_groups(f.triangle_count, max_groups_x(rec));
            rec.dispatch(&p.cover, set, bytemuck::bytes_of(&push), groups);
        }
        Step::Refine { level, rows } => {
            let args = t.args.as_ref().context("a refined frame without dispatch arguments")?;
            rec.update(args, 0, bytemuck::bytes_of(&DispatchArgs { x: 0, y: 0, z: 1, count: 0 }));
            rec.barrier();
            let (fine, coarse) = (&plan.levels[level], &plan.levels[level - 1]);
            let push = RefinePush {
                fine_dims: [fine.width, fine.height],
                coarse_dims: [coarse.width, coarse.height],
                fine_origin: fine.origin,
                coarse_origin: coarse.origin,
                fine_spacing: fine.spacing,
                coarse_spacing: coarse.spacing,
                tri: fine.is_tri() as u32,
                rule: match s.sampling.rule {
                    Rule::Parent => RULE_PARENT,
                    Rule::Support => RULE_SUPPORT,
                },
                nested: (s.sampling.lattice == Lattice::Nested) as u32,
                row0: rows.first,
                rows: rows.count,
                store_row0: store_row0(level, rows),
                max_groups_x: max_groups_x(rec),
                table_base: (level * SUPPORT_CLASSES) as u32,
                fine_geo: t.levels[level].geo.is_some() as u32,
                lazy: (t.lazy_finest && level == finest) as u32,
            };
            let set = t.levels[level].refine_set.as_ref().context("refine set")?;
            rec.begin_pass(&format!("refine.level{level}"))?;
            rec.dispatch(&p.refine, set, bytemuck::bytes_of(&push), groups(fine.width, rows.count));
        }
        Step::TraceMarked { level, rows } => {
            let lv = &plan.levels[level];
            let lt = &t.levels[level];
            rec.begin_pass(&format!("trace.level{level}"))?;
            match s.sampling.trace_mode {
                TraceMode::List => {
                    let push = trace_push(level, TRACE_LIST, rows);
                    let args = t.args.as_ref().context("args")?;
                    rec.dispatch_indirect(&p.trace, &lt.trace_set, bytemuck::bytes_of(&push), args, 0);
                }
                TraceMode::Flags => {
                    let push = trace_push(level, TRACE_FLAGS, rows);
                    rec.dispatch(&p.trace, &lt.trace_set, bytemuck::bytes_of(&push), groups(lv.width, rows.count));
                }
            }
        }
        Step::Fxaa
        | Step::Upscale
        | Step::Sharpen
        | Step::TraceCheckerboard
        | Step::Reconstruct
        | Step::Mask
        | Step::TraceSamples
        | Step::Combine => return post::record(rec, f, step),
        Step::PixelHits => {
            let mut push = trace_push(0, TRACE_PIXEL_HITS, Rows::all(s.height));
            push.dims = [s.width, s.height];
            push.counter = plan.levels.len() as u32;
            push.record_hits = 0;
            push.write_geo = 0;
            rec.begin_pass("temporal.hits")?;
            rec.dispatch(&p.trace, &t.levels[0].trace_set, bytemuck::bytes_of(&push), groups(s.width, s.height));
        }
        Step::HistoryCheck => {
            let (tt, push) = temporal_parts(f)?;
            rec.begin_pass("temporal.check")?;
            tt.record_check(rec, p, push)?;
        }
        Step::Remember { level } => {
            let lt = &t.levels[level];
            let (flags, before) = (lt.flags.as_ref(), lt.flags_before.as_ref());
            let (flags, before) = flags.zip(before).context("a remembered level without its flags")?;
            // Named like its decision, so the level's time includes it.
            rec.begin_pass(&format!("remember.level{}", level + 1))?;
            rec.copy_buffer(flags, before, flags.size);
        }
        Step::Temporal => {
            let (tt, push) = temporal_parts(f)?;
            rec.begin_pass("temporal")?;
            tt.record(rec, p, push)?;
        }
        Step::Resolve { rows } => {
            let fine = plan.finest();
            let push = ResolvePush {
                screen: [s.width, s.height],
                fine: [fine.width, fine.height],
                ss: plan.ss,
                tri: fine.is_tri() as u32,
                row0: rows.first,
                rows: rows.count,
                store_row0: rows.first * plan.ss,
                exposure: s.exposure,
                bgra: f.bgra as u32,
                write_radiance: f.radiance as u32,
                coarse: plan
                    .levels
                    .len()
                    .checked_sub(2)
                    .map_or([0, 0], |c| [plan.levels[c].width, plan.levels[c].height]),
                lazy: t.lazy_finest as u32,
                nested: (s.sampling.lattice == Lattice::Nested) as u32,
                table_base: (finest * SUPPORT_CLASSES) as u32,
                pad0: 0,
            };
            let set = t.resolve_set.as_ref().context("resolve set")?;
            rec.begin_pass("resolve")?;
            rec.dispatch(&p.resolve, set, bytemuck::bytes_of(&push), groups(s.width, rows.count));
        }
    }
    rec.end_pass();
    Ok(())
}

pub(crate) fn metric_code(m: Metric) -> u32 {
    match m {
        Metric::Colour => METRIC_COLOUR,
        Metric::Geometry => METRIC_GEOMETRY,
        Metric::Both => METRIC_BOTH,
    }
}

/// The reach of the supports of the level after `level` into it, and that finer level's 8×8
/// blocks: what a flag of `level` marks in its block map (shaders/flags.glsl).
fn block_map_of(f: &FrameContext, level: usize) -> (i32, [u32; 2]) {
    let fine = &f.targets.plan.levels[level + 1];
    (f.supports.reach[level], [bits::blocks(fine.width), bits::blocks(fine.height)])
}

/// A frame's support tables: every refined level's classes, at SUPPORT_CLASSES a level (level
/// 0's are unused), and `reach[l]`, how far level l + 1's supports reach into level l.
struct Supports {
    table: Vec<GpuSupportClass>,
    reach: Vec<i32>,
}

fn supports(plan: &FramePlan) -> Supports {
    let mut table = vec![GpuSupportClass::default(); SUPPORT_CLASSES];
    let mut reaches = Vec::with_capacity(plan.levels.len().saturating_sub(1));
    for w in plan.levels.windows(2) {
        let classes = support_table(&w[1], &w[0]);
        table.extend(classes.iter().map(GpuSupportClass::of));
        reaches.push(reach(&classes));
    }
    Supports { table, reach: reaches }
}

/// A temporal frame's images and push constants (its temporal steps need both).
fn temporal_parts<'a>(f: &'a FrameContext) -> Result<(&'a temporal::TemporalTargets, &'a TemporalPush)> {
    let images = f.targets.temporal.as_ref().context("a temporal frame without its images")?;
    let push = f.temporal.as_ref().context("a temporal frame without its history")?;
    Ok((images, push))
}

/// Workgroups of 64 for one invocation a triangle: along x up to the device's limit, then rows of
/// them (cover.comp numbers them row-major), so millions of triangles stay one dispatch.
fn triangle_groups(triangles: u32, max_x: u32) -> [u32; 3] {
    let groups = triangles.div_ceil(64).max(1);
    let x = groups.min(max_x);
    [x, groups.div_ceil(x), 1]
}

/// The device's limit on workgroups along x (the trace list's indirect dispatch stays within it).
fn max_groups_x(rec: &Recorder) -> u32 {
    rec.gpu().limits.max_compute_work_group_count[0].clamp(1, 65535)
}

fn trace_push(level: &Level, index: usize, mode: u32, rows: Rows, store_row0: u32) -> TracePush {
    let pattern = match level.pattern {
        Pattern::Quad => PATTERN_QUAD,
        Pattern::Tri => PATTERN_TRI,
        Pattern::Rgss => PATTERN_RGSS,
    };
    TracePush {
        dims: [level.width, level.height],
        spacing: level.spacing,
        pattern,
        origin: level.origin,
        counter: index as u32,
        mode,
        row0: rows.first,
        rows: rows.count,
        store_row0,
        output_kind: OUTPUT_LEVEL,
        cone_spacing: level.spacing,
        ..Default::default()
    }
}

pub(crate) fn groups(w: u32, h: u32) -> [u32; 3] {
    [w.div_ceil(8), h.div_ceil(8), 1]
}

/// Passes of the same name (the strips of one pass) summed, in order of first appearance.
fn merge_passes(passes: Vec<PassTiming>) -> Vec<PassTiming> {
    let mut out: Vec<PassTiming> = Vec::new();
    for p in passes {
        match out.iter_mut().find(|q| q.name == p.name) {
            Some(q) => q.gpu_ms += p.gpu_ms,
            None => out.push(p),
        }
    }
    out
}

fn frame_stats(
    levels: &[CountedLevel],
    counters: &[Counters],
    passes: Vec<PassTiming>,
    gpu_timing: bool,
    frame_ms: f64,
    level_bytes: u64,
) -> FrameStats {
    let passes = merge_passes(passes);
    let level_stats: Vec<LevelStats> = levels
        .iter()
        .enumerate()
        .map(|(l, level)| {
            let suffix = format!(".level{l}");
            LevelStats {
                level: level.index,
                width: level.width,
                height: level.height,
                samples: level.samples,
                traced: u64::from(counters[l].samples),
                rays: counters[l].rays(),
                gpu_ms: passes.iter().filter(|p| p.name.ends_with(&suffix)).map(|p| p.gpu_ms).sum(),
            }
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
    }
}

#[cfg(test)]
mod tests {
    use super::triangle_groups;

    #[test]
    fn triangle_groups_cover_every_triangle_within_the_device_limit() {
        assert_eq!(triangle_groups(0, 65535), [1, 1, 1]);
        assert_eq!(triangle_groups(64, 65535), [1, 1, 1]);
        assert_eq!(triangle_groups(65, 65535), [2, 1, 1]);
        // 10M triangles: 156 250 groups, in rows of the limit.
        let [x, y, _] = triangle_groups(10_000_000, 65535);
        assert!(x <= 65535 && u64::from(x) * u64::from(y) * 64 >= 10_000_000);
        assert!(u64::from(x) * u64::from(y - 1) * 64 < 10_000_000);
    }
}
