//! `trisample render` and `trisample info`.

use super::args::{FrameArgs, GpuArgs, PathArgs, SamplingArgs, DEFAULT_PATH_FRAMES};
use super::render_json::{ExposureRecord, FrameRecord, LoadedJson, PathFrameRecord, PathRecord};
use super::scene::SceneArgs;
use crate::bench::budget::{choose, Choice, Goal};
use crate::gpu::{subgroup_names, Gpu, StageResources};
use crate::render::{BackendChoice, Frame, RenderSettings, Renderer, View};
use crate::scene::auto_exposure;
use anyhow::{bail, Context, Result};
use clap::Args;
use std::path::PathBuf;

#[derive(Args, Debug, Clone)]
pub struct RenderArgs {
    #[command(flatten)]
    pub gpu: GpuArgs,
    #[command(flatten)]
    pub scene: SceneArgs,
    #[command(flatten)]
    pub frame: FrameArgs,
    #[command(flatten)]
    pub sampling: SamplingArgs,
    /// Write the sample map: the image tinted by the finest level that shot rays at each pixel.
    #[arg(long)]
    pub sample_map: Option<PathBuf>,
    /// What the PNG shows: the image, or (traced, a debug pass on the GPU; quad and tri) the
    /// image in grey tinted red by the share of each pixel's finest-level samples traced.
    #[arg(long, value_enum, default_value_t = View::Image, conflicts_with_all = ["sample_map", "budget_ms", "max_error"])]
    pub view: View,
    /// Budget mode: choose τ and L (quad/tri) for the most accurate frame within this many ms.
    #[arg(long, conflicts_with = "max_error")]
    pub budget_ms: Option<f64>,
    /// Budget mode: choose τ and L for the fastest frame whose FLIP mean is at most this.
    #[arg(long)]
    pub max_error: Option<f64>,
    /// Timed frames per calibration point of budget mode.
    #[arg(long, default_value_t = 3)]
    pub calibration_frames: usize,
    /// Output PNG (or .exr: linear HDR). With --path, frame k goes to <stem>-<kkkk>.<ext>
    /// (seq.png: seq-0000.png, seq-0001.png, …), and so does --sample-map.
    #[arg(long, default_value = "trisample.png")]
    pub out: PathBuf,
    /// Render an image sequence along a camera path.
    #[command(flatten)]
    pub path: PathArgs,
}

impl RenderArgs {
    pub fn settings(&self) -> Result<RenderSettings> {
        let hdr = self.out.extension().is_some_and(|e| e.eq_ignore_ascii_case("exr"));
        if self.view != View::Image && hdr {
            bail!("--view {}: the view is drawn on the display image, and an .exr holds the linear radiance; write a .png", view_name(self.view));
        }
        let sampling = self.sampling.clone().fit_levels(self.frame.width, self.frame.height);
        Ok(RenderSettings { view: self.view, ..self.frame.settings(sampling.settings()?) })
    }
}

fn view_name(view: View) -> String {
    clap::ValueEnum::to_possible_value(&view).map_or_else(|| format!("{view:?}"), |v| v.get_name().to_string())
}

pub fn info(args: &GpuArgs) -> Result<()> {
    let devices = Gpu::list_devices()?;
    let chosen = Gpu::new(&args.desc())?;
    let pick = BackendChoice::Auto.resolve(&chosen)?;
    let (backend, reason) = (pick.backend.name(), pick.reason.name());
    let needs = crate::shaders::stage_needs(pick.backend)?;
    let subgroups = crate::shaders::subgroup_needs(pick.backend)?;
    let offered = ash::vk::SubgroupFeatureFlags::from_raw(chosen.limits.subgroup_operations);
    if args.json {
        let v = serde_json::json!({
            "devices": devices, "chosen": chosen.info.index, "backend": backend, "backend_reason": reason,
            "stage_limits": chosen.limits.stage, "stage_needs": needs,
            "subgroup_operations": subgroup_names(offered), "subgroup_needs": subgroup_names(subgroups),
        });
        println!("{}", serde_json::to_string_pretty(&v)?);
        return validation_verdict(args, &chosen);
    }
    let yes = |b: bool| if b { "yes" } else { "no" };
    for d in &devices {
        let mark = if d.index == chosen.info.index { "*" } else { " " };
        println!("{mark} [{}] {} ({})", d.index, d.name, d.device_type);
        println!("      driver: {}", d.driver);
        println!(
            "      Vulkan {}; ray query + acceleration structure: {}; timestamps: {}",
            d.api_version,
            yes(d.ray_query),
            yes(d.timestamps)
        );
    }
    println!("chosen: [{}] {}, back-end: {backend} ({reason})", chosen.info.index, chosen.info.name);
    println!("{}", stage_fit(&needs, &chosen.limits.stage, subgroups & !offered));
    validation_verdict(args, &chosen)
}

/// Whether every pass fits the chosen device's compute-stage limits and subgroup operations, in
/// a line.
fn stage_fit(needs: &StageResources, limits: &StageResources, missing: ash::vk::SubgroupFeatureFlags) -> String {
    let mut over = needs.exceeded(limits);
    if !missing.is_empty() {
        over.push(format!(
            "subgroup operations: {} (not offered to compute shaders)",
            subgroup_names(missing).join(", ")
        ));
    }
    if over.is_empty() {
        let (b, i) = (needs.storage_buffers, needs.storage_images);
        return format!("compute stage: every pass fits (at most {b} storage buffers and {i} storage images a pass)");
    }
    format!("compute stage: some passes need more than this device allows: {}", over.join(", "))
}

/// With --validate, `info` fails like the other commands when the layer said anything.
fn validation_verdict(args: &GpuArgs, gpu: &Gpu) -> Result<()> {
    let messages = gpu.validation().count();
    if args.validate && messages > 0 {
        bail!("the validation layer reported {messages} message(s); see the log");
    }
    Ok(())
}

pub fn render(args: &RenderArgs) -> Result<()> {
    let mut settings = args.settings()?;
    settings.validate()?;
    let loaded = args.scene.load_exposed(args.frame.exposure)?;
    super::scene::report(&loaded);
    let exposure = auto_exposure(&loaded.scene);
    settings.exposure = super::scene::choose_exposure(args.frame.exposure, &loaded.scene);
    let mut renderer = Renderer::new(&args.gpu.desc(), args.frame.backend, loaded.scene.clone())?;
    let budget = choose_budget(&mut renderer, &mut settings, args)?;
    // What the file brought and how it was lit and exposed: in the JSON of a frame and of a path.
    let mut loaded_json = LoadedJson {
        ignored: loaded.ignored.clone(),
        lighting: loaded.lighting.clone(),
        exposure: ExposureRecord {
            value: settings.exposure,
            auto: args.frame.exposure.is_none(),
            metered_lux: exposure.illuminance,
            rig_lux: exposure.reference,
        },
    };
    let camera = renderer.scene().camera.clone();
    if let Some((path, frames)) = args.path.camera_path(&camera, |_| DEFAULT_PATH_FRAMES)? {
        return render_path(&mut renderer, &settings, args, &path, frames, (budget, loaded_json));
    }
    let frame = match &args.sample_map {
        Some(path) => {
            let (frame, capture) = renderer.render_captured(&settings)?;
            crate::sampling::sample_map::render_map(&frame.image, &capture.level_states()).save_png(path)?;
            frame
        }
        None => renderer.render(&settings)?,
    };
    crate::image_io::save_frame(&frame.image, &frame.hdr, &args.out)?;
    if let Some(w) = super::scene::dark_frame_warning(&frame.image, &loaded.lighting, &loaded.scene.name) {
        eprintln!("warning: {w}");
        loaded_json.lighting.warnings.push(w);
    }
    let validation = renderer.gpu().validation().count();
    if args.gpu.json {
        let record = FrameRecord { budget, ..FrameRecord::of(&renderer, &settings, &frame, validation) }
            .with_loaded(loaded_json);
        println!("{}", serde_json::to_string_pretty(&record)?);
    } else {
        if let Some(b) = &budget {
            eprintln!(
                "budget mode ({:?}): chose L={} τ={} (calibration: {:.2} ms, FLIP {:.4}; {} points)",
                b.goal,
                b.levels,
                b.threshold,
                b.predicted_frame_ms,
                b.predicted_flip,
                b.calibration.len()
            );
        }
        print_summary(&renderer, &settings, &frame, args);
    }
    if args.gpu.validate && validation > 0 {
        bail!("the validation layer reported {validation} message(s); see the log");
    }
    Ok(())
}

fn print_summary(r: &Renderer, s: &RenderSettings, f: &Frame, args: &RenderArgs) {
    let st = &f.stats;
    let pixels = f64::from(s.width) * f64::from(s.height);
    let trace_ms = st.trace_ms();
    eprintln!("device: {} ({})", r.gpu().info.name, r.gpu().info.driver);
    eprintln!(
        "back-end: {} (build {:.1} ms, {} triangles)",
        r.backend, r.accel_stats.build_ms, r.accel_stats.triangles
    );
    println!(
        "{}x{} {}: frame {:.2} ms, {} rays ({:.2} per pixel, {:.2} Mrays/s of trace time)",
        s.width,
        s.height,
        s.sampling.method().name(),
        st.frame_ms,
        st.rays,
        st.rays as f64 / pixels,
        st.rays as f64 / 1e3 / trace_ms.max(1e-9),
    );
    for p in &st.passes {
        println!("  {:<16} {:8.3} ms", p.name, p.gpu_ms);
    }
    println!("wrote {}", args.out.display());
}

/// `render --path`: every frame of the path into numbered files, frames in flight (captured one
/// at a time with --sample-map); per-frame statistics printed, or a `frames` list in the JSON.
fn render_path(
    r: &mut Renderer,
    settings: &RenderSettings,
    args: &RenderArgs,
    path: &crate::scene::path::CameraPath,
    frames: usize,
    (budget, loaded): (Option<Choice>, LoadedJson),
) -> Result<()> {
    let poses = path.poses(frames)?;
    let mut out = PathOutput { args, poses: &poses, records: Vec::with_capacity(frames), last: None };
    if !args.gpu.json {
        print_path_header(r, settings, path, frames, budget.as_ref());
    }
    match &args.sample_map {
        Some(map_path) => render_path_captured(r, settings, map_path, &mut out)?,
        None => render_path_in_flight(r, settings, &mut out)?,
    }
    let PathOutput { records, last, .. } = out;
    let validation = r.gpu().validation().count();
    let last = last.context("a path of no frames")?;
    if args.gpu.json {
        let record = FrameRecord {
            budget,
            path: Some(PathRecord { name: path.name(), frames }),
            frames: Some(records),
            ..FrameRecord::of(r, settings, &last, validation)
        }
        .with_loaded(loaded);
        println!("{}", serde_json::to_string_pretty(&record)?);
    }
    if args.gpu.validate && validation > 0 {
        bail!("the validation layer reported {validation} message(s); see the log");
    }
    Ok(())
}

/// Where a path's frames go as they come back: each saved to its numbered file, reported, and
/// recorded for the JSON; the last kept for the JSON's frame statistics.
struct PathOutput<'a> {
    args: &'a RenderArgs,
    poses: &'a [crate::scene::Camera],
    records: Vec<PathFrameRecord>,
    last: Option<Frame>,
}

impl PathOutput<'_> {
    fn keep(&mut self, k: usize, frame: Frame) -> Result<()> {
        let args = self.args;
        let out = crate::scene::path::numbered(&args.out, k);
        crate::image_io::save_frame(&frame.image, &frame.hdr, &out)?;
        let st = &frame.stats;
        let pixels = f64::from(st.width) * f64::from(st.height);
        if !args.gpu.json {
            println!(
                "frame {k:4}: {} rays ({:.2} per pixel), GPU {:.2} ms, frame {:.2} ms -> {}",
                st.rays,
                st.rays as f64 / pixels,
                st.gpu_ms(),
                st.frame_ms,
                out.display()
            );
        }
        let pose = crate::bench::temporal::Pose::of(k, &self.poses[k]);
        self.records.push(PathFrameRecord::of(k, out, &pose, st));
        self.last = Some(frame);
        Ok(())
    }
}

/// The text header of a path: the budget's choice, the device, what is rendered.
fn print_path_header(
    r: &Renderer,
    settings: &RenderSettings,
    path: &crate::scene::path::CameraPath,
    frames: usize,
    budget: Option<&Choice>,
) {
    if let Some(b) = budget {
        eprintln!("budget mode ({:?}): chose L={} τ={} for every frame", b.goal, b.levels, b.threshold);
    }
    eprintln!("device: {} ({}), back-end {}", r.gpu().info.name, r.gpu().info.driver, r.backend);
    println!(
        "path {}: {frames} frames of {}x{} {}",
        path.name(),
        settings.width,
        settings.height,
        settings.sampling.method().name()
    );
}

/// --sample-map: one captured frame at a time (a capture needs the frame alone on the GPU), its
/// sample map beside it.
fn render_path_captured(
    r: &mut Renderer,
    settings: &RenderSettings,
    map_path: &std::path::Path,
    out: &mut PathOutput,
) -> Result<()> {
    for (k, pose) in out.poses.iter().enumerate() {
        r.set_camera(pose.clone());
        let (frame, capture) = r.render_captured(settings)?;
        crate::sampling::sample_map::render_map(&frame.image, &capture.level_states())
            .save_png(&crate::scene::path::numbered(map_path, k))?;
        out.keep(k, frame)?;
    }
    Ok(())
}

/// Up to FRAMES_IN_FLIGHT frames submitted ahead, each finished (in order) to make room for the
/// next, the rest drained at the end.
fn render_path_in_flight(r: &mut Renderer, settings: &RenderSettings, out: &mut PathOutput) -> Result<()> {
    use crate::gpu::FRAMES_IN_FLIGHT;
    use crate::render::Readback;
    let mut done = 0usize;
    for pose in out.poses {
        if r.in_flight() >= FRAMES_IN_FLIGHT {
            let f = finish_path_frame(r)?;
            out.keep(done, f)?;
            done += 1;
        }
        r.set_camera(pose.clone());
        r.submit(settings, Readback::ALL)?;
    }
    while r.in_flight() > 0 {
        let f = finish_path_frame(r)?;
        out.keep(done, f)?;
        done += 1;
    }
    Ok(())
}

/// The oldest frame in flight, with the image and radiance every path frame reads back.
fn finish_path_frame(r: &mut Renderer) -> Result<Frame> {
    r.finish()?.into_frame()
}

/// Budget mode: calibrate, then set the chosen L and τ into `settings`.
fn choose_budget(r: &mut Renderer, settings: &mut RenderSettings, args: &RenderArgs) -> Result<Option<Choice>> {
    let goal = match (args.budget_ms, args.max_error) {
        (Some(ms), _) => Goal::BudgetMs(ms),
        (None, Some(e)) => Goal::MaxError(e),
        (None, None) => return Ok(None),
    };
    let cache = crate::bench::reference::default_cache_dir();
    let choice = choose(r, settings, goal, args.calibration_frames.max(1), &cache)?;
    let a = settings.sampling.adaptive_mut().context("budget mode chooses L and τ of quad or tri")?;
    a.levels = choice.levels;
    a.threshold = choice.threshold;
    Ok(Some(choice))
}
