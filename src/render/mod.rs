//! One frame end to end: the scene on the GPU, the sampling plan's passes (trace, decide,
//! refine, trace marked, resolve), tone mapping, read-back, and the frame's statistics (GPU
//! timestamps and counters).

mod camera_control;
mod capture;
mod pipelines;
mod scene_gpu;
mod settings;
mod targets;

pub use capture::{Capture, LevelCapture};
pub use settings::{BackendChoice, RenderSettings, MAX_SIDE};

use crate::accel::{AccelStats, SceneAccel};
use crate::gpu::{vk, Buffer, BufferDesc, Gpu, GpuDesc, MemoryLocation, PassTiming, Recorder};
use crate::image_io::Rgba8Image;
use crate::layout::*;
use crate::sampling::{plan_frame, Lattice, Level, Pattern, Rule, Step, TraceMode};
use crate::scene::{Scene, ShadingFeatures, WorldGeometry};
use crate::shaders::Backend;
use anyhow::{bail, Context, Result};
use glam::Vec3;
use pipelines::Pipelines;
use scene_gpu::{upload_scene, SceneBuffers};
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
    /// GPU time of this level's passes (decide on the coarser level, refine, trace).
    pub gpu_ms: f64,
}

/// What a frame cost.
#[derive(Clone, Debug, serde::Serialize)]
pub struct FrameStats {
    /// Total rays traced (primary, shadow, secondary), from GPU counters.
    pub rays: u64,
    /// Ray paths started (samples traced), from GPU counters.
    pub samples_traced: u64,
    /// Host time to record, submit and wait for the frame.
    pub frame_ms: f64,
    /// GPU time of each pass, from timestamps.
    pub passes: Vec<PassTiming>,
    /// Coarsest first.
    pub levels: Vec<LevelStats>,
    /// GPU memory held by the level textures and their buffers.
    pub level_bytes: u64,
}

/// A rendered frame: the tone-mapped image, the linear radiance behind it, and its cost.
pub struct Frame {
    pub image: Rgba8Image,
    /// Linear radiance per screen pixel (RGBA32F, A = 1).
    pub hdr: Vec<[f32; 4]>,
    pub stats: FrameStats,
}

/// Counters slots: one per level.
const MAX_LEVELS: usize = 16;

/// Renders frames of one scene on one GPU and back-end.
pub struct Renderer {
    targets: Option<(RenderSettings, Targets)>,
    pipelines: Pipelines,
    frame_ubo: Buffer,
    counters: Buffer,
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
        let pipelines = Pipelines::new(&gpu, backend, &features)?;
        let frame_ubo = gpu.create_buffer(&BufferDesc::new(
            "frame.uniforms",
            std::mem::size_of::<FrameUniforms>() as u64,
            vk::BufferUsageFlags::UNIFORM_BUFFER,
            MemoryLocation::CpuToGpu,
        ))?;
        let counters_size = (MAX_LEVELS * std::mem::size_of::<Counters>()) as u64;
        let counters = gpu.create_buffer(&BufferDesc::new(
            "frame.counters",
            counters_size,
            vk::BufferUsageFlags::STORAGE_BUFFER | vk::BufferUsageFlags::TRANSFER_DST,
            MemoryLocation::GpuToCpu,
        ))?;
        Ok(Renderer {
            targets: None,
            pipelines,
            frame_ubo,
            counters,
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

    /// Renders one frame.
    pub fn render(&mut self, settings: &RenderSettings) -> Result<Frame> {
        settings.validate()?;
        self.prepare_targets(settings)?;
        let uniforms = self.frame_uniforms(settings);
        self.frame_ubo.write(std::slice::from_ref(&uniforms))?;
        let (_, targets) = self.targets.as_ref().context("render targets")?;
        let start = Instant::now();
        let mut rec = self.gpu.record("frame")?;
        self.record_frame(&mut rec, targets, settings)?;
        let passes = self.gpu.submit(rec)?;
        let frame_ms = start.elapsed().as_secs_f64() * 1e3;
        let image = Rgba8Image::from_packed(settings.width, settings.height, &targets.ldr.read::<u32>()?);
        let hdr: Vec<[f32; 4]> = targets.hdr.read()?;
        let counters: Vec<Counters> = self.counters.read()?;
        let stats = frame_stats(&targets.plan.levels, &counters, passes, frame_ms, targets.level_bytes);
        Ok(Frame { image, hdr, stats })
    }

    fn record_frame(&self, rec: &mut Recorder, t: &Targets, s: &RenderSettings) -> Result<()> {
        rec.fill(&self.counters, 0);
        for lt in &t.levels {
            if let Some(args) = &lt.args {
                rec.update(args, 0, bytemuck::bytes_of(&DispatchArgs { x: 0, y: 1, z: 1, count: 0 }));
            }
        }
        rec.barrier();
        for step in &t.plan.steps {
            self.record_step(rec, t, s, *step)?;
            rec.barrier();
        }
        rec.begin_pass("tonemap")?;
        let push = TonemapPush { dims: [s.width, s.height], exposure: s.exposure, pad0: 0 };
        rec.dispatch(&self.pipelines.tonemap, &t.tonemap_set, bytemuck::bytes_of(&push), groups(s.width, s.height));
        rec.end_pass();
        rec.barrier_to_host();
        Ok(())
    }

    fn record_step(&self, rec: &mut Recorder, t: &Targets, s: &RenderSettings, step: Step) -> Result<()> {
        let p = &self.pipelines;
        let sampling = &s.sampling;
        match step {
            Step::TraceAll { level } => {
                let lv = &t.plan.levels[level];
                rec.begin_pass(&format!("trace.level{level}"))?;
                let push = trace_push(lv, level, TRACE_ALL);
                rec.dispatch(
                    &p.trace,
                    &t.levels[level].trace_set,
                    bytemuck::bytes_of(&push),
                    groups(lv.width, lv.height),
                );
            }
            Step::Decide { level } => {
                let lv = &t.plan.levels[level];
                // Named after the level it decides for, so a level's time includes its decision.
                rec.begin_pass(&format!("decide.level{}", level + 1))?;
                let push = DecidePush {
                    dims: [lv.width, lv.height],
                    tri: lv.is_tri() as u32,
                    threshold: sampling.threshold,
                    exposure: s.exposure,
                    ..Default::default()
                };
                let set = t.levels[level].decide_set.as_ref().context("decide set")?;
                rec.dispatch(&p.decide, set, bytemuck::bytes_of(&push), groups(lv.width, lv.height));
            }
            Step::Refine { level } => {
                let (fine, coarse) = (&t.plan.levels[level], &t.plan.levels[level - 1]);
                rec.begin_pass(&format!("refine.level{level}"))?;
                let push = RefinePush {
                    fine_dims: [fine.width, fine.height],
                    coarse_dims: [coarse.width, coarse.height],
                    fine_origin: fine.origin,
                    coarse_origin: coarse.origin,
                    fine_spacing: fine.spacing,
                    coarse_spacing: coarse.spacing,
                    tri: fine.is_tri() as u32,
                    rule: match sampling.rule {
                        Rule::Parent => RULE_PARENT,
                        Rule::Support => RULE_SUPPORT,
                    },
                    nested: (sampling.lattice == Lattice::Nested) as u32,
                    ..Default::default()
                };
                let set = t.levels[level].refine_set.as_ref().context("refine set")?;
                rec.dispatch(&p.refine, set, bytemuck::bytes_of(&push), groups(fine.width, fine.height));
            }
            Step::TraceMarked { level } => {
                let lv = &t.plan.levels[level];
                let lt = &t.levels[level];
                rec.begin_pass(&format!("trace.level{level}"))?;
                match sampling.trace_mode {
                    TraceMode::List => {
                        let push = trace_push(lv, level, TRACE_LIST);
                        rec.dispatch_indirect(
                            &p.trace,
                            &lt.trace_set,
                            bytemuck::bytes_of(&push),
                            lt.args.as_ref().context("args")?,
                            0,
                        );
                    }
                    TraceMode::Flags => {
                        let push = trace_push(lv, level, TRACE_FLAGS);
                        rec.dispatch(&p.trace, &lt.trace_set, bytemuck::bytes_of(&push), groups(lv.width, lv.height));
                    }
                }
            }
            Step::Resolve => {
                let fine = t.plan.finest();
                rec.begin_pass("resolve")?;
                let push = ResolvePush {
                    screen: [s.width, s.height],
                    fine: [fine.width, fine.height],
                    ss: t.plan.ss,
                    tri: fine.is_tri() as u32,
                    pad0: 0,
                    pad1: 0,
                };
                rec.dispatch(&p.resolve, &t.resolve_set, bytemuck::bytes_of(&push), groups(s.width, s.height));
            }
        }
        rec.end_pass();
        Ok(())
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

    fn prepare_targets(&mut self, settings: &RenderSettings) -> Result<()> {
        let shape_matches = |old: &RenderSettings| {
            old.width == settings.width
                && old.height == settings.height
                && old.sampling.shape() == settings.sampling.shape()
        };
        let plan = plan_frame(settings.width, settings.height, &settings.sampling)?;
        if let Some((old, targets)) = self.targets.as_mut().filter(|(old, _)| shape_matches(old)) {
            // Same textures; the plan still carries this frame's lattice offset.
            *old = settings.clone();
            targets.plan = plan;
            return Ok(());
        }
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
        };
        let targets = Targets::new(&shared, settings.width, settings.height, plan)?;
        self.targets = Some((settings.clone(), targets));
        Ok(())
    }
}

fn trace_push(level: &Level, index: usize, mode: u32) -> TracePush {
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
    }
}

fn groups(w: u32, h: u32) -> [u32; 3] {
    [w.div_ceil(8), h.div_ceil(8), 1]
}

fn frame_stats(
    levels: &[Level],
    counters: &[Counters],
    passes: Vec<PassTiming>,
    frame_ms: f64,
    level_bytes: u64,
) -> FrameStats {
    let level_stats: Vec<LevelStats> = levels
        .iter()
        .enumerate()
        .map(|(l, level)| {
            let suffix = format!(".level{l}");
            LevelStats {
                level: level.index,
                width: level.width,
                height: level.height,
                samples: level.samples(),
                traced: u64::from(counters[l].samples),
                rays: counters[l].rays(),
                gpu_ms: passes.iter().filter(|p| p.name.ends_with(&suffix)).map(|p| p.gpu_ms).sum(),
            }
        })
        .collect();
    FrameStats {
        rays: level_stats.iter().map(|l| l.rays).sum(),
        samples_traced: level_stats.iter().map(|l| l.traced).sum(),
        frame_ms,
        passes,
        levels: level_stats,
        level_bytes,
    }
}
