//! `trisample bench --path P --path-frames N`: the bench in motion. For each configuration of the
//! sweep (classic, ssaa S, rgss, quad/tri over rules × L × τ) render the N frames of the camera
//! path (two in flight, every frame's image read back), compare each frame with that pose's SSAA
//! reference (cached per pose like a still bench's), and report per-frame FLIP and PSNR (mean and
//! worst frame), tPSNR (flicker: `metrics::temporal`) and rays per frame; write temporal.json,
//! temporal.csv (one row per configuration) and temporal_frames.csv (one row per configuration
//! and frame), and with `gif` animated GIFs of every sequence and of its FLIP maps.
//!
//! No warm-up frames are rendered (frame 0 of the first configuration includes shader
//! compilation): times are medians over the path and secondary here; rays are the figure.

use super::output::{self, finite_or_string, num, opt_num};
use super::reference::{Reference, ReferenceFloor};
use super::{BenchSettings, RunSpec};
use crate::gpu::FRAMES_IN_FLIGHT;
use crate::image_io::Rgba8Image;
use crate::metrics::{compare_with_map, flip_image, psnr_from_mse, temporal_mse};
use crate::render::{Readback, RenderSettings, Renderer};
use crate::sampling::Method;
use crate::scene::path::CameraPath;
use crate::scene::Camera;
use anyhow::{bail, Context, Result};
use std::fmt::Write as _;
use std::path::{Path, PathBuf};
use std::time::Instant;

/// What the temporal bench runs.
#[derive(Clone, Debug)]
pub struct TemporalSettings {
    /// The sweep (frame settings, thresholds, levels, rules, lattice, reference, folders);
    /// `frames` and `warmup` (timed frames of a still bench) are not used.
    pub bench: BenchSettings,
    /// `still`, `orbit`, `dolly` or the path file.
    pub path: String,
    pub path_frames: usize,
    pub gif: bool,
    /// Also capture every frame of the adaptive runs and measure how their decision changes
    /// from frame to frame ([`DecisionChurn`]).
    pub decision_churn: bool,
}

/// `settings` of temporal.json.
#[derive(Clone, Debug, serde::Serialize)]
pub struct TemporalSettingsJson {
    pub frame: RenderSettings,
    pub path: String,
    pub path_frames: usize,
    pub reference_ss: u32,
    #[serde(serialize_with = "output::f32s_finite_or_string")]
    pub thresholds: Vec<f32>,
    pub levels: Vec<u32>,
    pub rules: Vec<crate::sampling::Rule>,
    pub lattice: crate::sampling::Lattice,
    pub out_dir: PathBuf,
    pub cache_dir: PathBuf,
    pub gif: bool,
    pub decision_churn: bool,
}

impl TemporalSettings {
    pub fn json(&self) -> TemporalSettingsJson {
        let b = &self.bench;
        TemporalSettingsJson {
            frame: b.frame.clone(),
            path: self.path.clone(),
            path_frames: self.path_frames,
            reference_ss: b.reference_ss,
            thresholds: b.thresholds.clone(),
            levels: b.levels.clone(),
            rules: b.rules.clone(),
            lattice: b.lattice,
            out_dir: b.out_dir.clone(),
            cache_dir: b.cache_dir.clone(),
            gif: self.gif,
            decision_churn: self.decision_churn,
        }
    }
}

/// One frame of one configuration.
#[derive(Clone, Debug, serde::Serialize)]
pub struct TemporalFrame {
    pub frame: usize,
    pub rays: u64,
    pub rays_per_pixel: f64,
    pub samples_per_pixel: f64,
    pub flip_mean: f64,
    #[serde(serialize_with = "finite_or_string")]
    pub psnr: f64,
    pub flip_over_0_1: f64,
    /// Temporal MSE and tPSNR of frames (k − 1, k); null on frame 0.
    pub tmse: Option<f64>,
    #[serde(serialize_with = "opt_finite_or_string")]
    pub tpsnr: Option<f64>,
    pub gpu_ms: f64,
}

/// One configuration over the whole path.
#[derive(Clone, Debug, serde::Serialize)]
pub struct TemporalRun {
    #[serde(flatten)]
    pub spec: RunSpec,
    pub label: String,
    pub frames: usize,
    /// Rays per frame: mean and largest; per pixel: mean.
    pub rays_per_frame: f64,
    pub rays_per_frame_max: u64,
    pub rays_per_pixel: f64,
    pub samples_per_pixel: f64,
    /// Mean over the frames of each frame's FLIP mean; the worst frame's and its index.
    pub flip_mean: f64,
    pub flip_worst: f64,
    pub flip_worst_frame: usize,
    /// PSNR of the mean MSE over the frames (pooled); the worst frame's and its index; the
    /// arithmetic mean of the frames' dB ("inf" if a frame equals its reference).
    #[serde(serialize_with = "finite_or_string")]
    pub psnr: f64,
    #[serde(serialize_with = "finite_or_string")]
    pub psnr_worst: f64,
    pub psnr_worst_frame: usize,
    #[serde(serialize_with = "finite_or_string")]
    pub psnr_mean_db: f64,
    /// Pooled temporal MSE and tPSNR over the consecutive pairs (null below 2 frames), and the
    /// worst pair's tPSNR with its later frame.
    pub tmse: Option<f64>,
    #[serde(serialize_with = "opt_finite_or_string")]
    pub tpsnr: Option<f64>,
    #[serde(serialize_with = "opt_finite_or_string")]
    pub tpsnr_worst: Option<f64>,
    pub tpsnr_worst_frame: Option<usize>,
    /// Against ssaa at the bench's S and rgss of the same path: rays per frame over theirs, FLIP
    /// mean over theirs, tPSNR minus theirs (dB; null where either is missing or infinite).
    pub ray_ratio_ssaa: Option<f64>,
    pub flip_ratio_ssaa: Option<f64>,
    pub tpsnr_minus_ssaa: Option<f64>,
    pub ray_ratio_rgss: Option<f64>,
    pub flip_ratio_rgss: Option<f64>,
    pub tpsnr_minus_rgss: Option<f64>,
    /// Median GPU time of a frame (sum of pass timestamps) and median host interval between
    /// finished frames (two in flight).
    pub gpu_ms: f64,
    pub frame_ms: f64,
    /// With `--decision-churn`, on adaptive runs: how the refinement changes between frames.
    pub decision_churn: Option<DecisionChurn>,
    pub per_frame: Vec<TemporalFrame>,
    /// Its FLIP or PSNR over the path is within the references' mean floor.
    pub within_reference_floor: bool,
    /// Its FLIP mean and ssaa's (rgss's) differ by no more than the floor: `flip_ratio_ssaa`
    /// (`_rgss`) ranks nothing (null without that baseline).
    pub flip_vs_ssaa_within_reference_floor: Option<bool>,
    pub flip_vs_rgss_within_reference_floor: Option<bool>,
}

/// How an adaptive run's decision changes from frame to frame, and how much of its temporal
/// error sits where it changed (host analysis of captured frames: a pixel's refinement is the
/// finest level that shot rays there, `sampling::sample_map::finest_levels`).
#[derive(Clone, Debug, serde::Serialize)]
pub struct DecisionChurn {
    /// Mean over consecutive pairs of the share of pixels whose finest traced level changed.
    pub changed_share: f64,
    /// The pooled tMSE split between the pixels whose refinement changed in the pair and the
    /// others, each summed over its pixels and divided by all pixels: the two add up to `tmse`.
    pub tmse_changed: f64,
    pub tmse_steady: f64,
    /// The same per pixel of each kind: how much more a changed pixel flickers than a steady one.
    pub tmse_per_changed_pixel: f64,
    pub tmse_per_steady_pixel: f64,
    /// ssaa's (at the bench's S, same path) temporal error split over the same pixels: what full
    /// supersampling flickers where this run's refinement changed, and elsewhere (null when the
    /// sweep has no ssaa run before this one). The excess over these is the decision's.
    pub ssaa_tmse_changed: Option<f64>,
    pub ssaa_tmse_steady: Option<f64>,
}

/// A pose of the path, as written into temporal.json.
#[derive(Clone, Debug, serde::Serialize)]
pub struct Pose {
    pub frame: usize,
    pub eye: [f32; 3],
    pub target: [f32; 3],
    pub up: [f32; 3],
    pub fov_y_deg: f32,
}

impl Pose {
    pub fn of(frame: usize, c: &Camera) -> Pose {
        Pose { frame, eye: c.eye.to_array(), target: c.target.to_array(), up: c.up.to_array(), fov_y_deg: c.fov_y_deg }
    }
}

#[derive(Clone, Debug, serde::Serialize)]
pub struct TemporalReference {
    pub method: String,
    pub ss: u32,
    /// Frames whose reference came from the cache, and that were rendered now.
    pub cached_frames: usize,
    pub rendered_frames: usize,
    pub render_ms: f64,
    /// Each pose's reference floor, in path order (`reference_floor` is their mean).
    pub floors: Vec<ReferenceFloor>,
}

/// Everything a temporal bench produced (temporal.json; field names are a contract).
#[derive(Clone, Debug, serde::Serialize)]
pub struct TemporalReport {
    pub device: String,
    pub driver: String,
    pub vulkan_version: String,
    pub backend: String,
    pub version: String,
    pub git_revision: String,
    pub scene: String,
    pub settings: TemporalSettingsJson,
    pub poses: Vec<Pose>,
    pub reference: TemporalReference,
    /// The references' own error, averaged over the poses (FLIP and MSE means).
    pub reference_floor: ReferenceFloor,
    pub runs: Vec<TemporalRun>,
    /// Files written besides temporal.json (relative to the out dir).
    pub files: Vec<String>,
}

fn opt_finite_or_string<S: serde::Serializer>(v: &Option<f64>, s: S) -> Result<S::Ok, S::Error> {
    match v {
        Some(v) => finite_or_string(v, s),
        None => s.serialize_none(),
    }
}

/// A sequence rendered for one configuration: images and statistics per frame.
pub struct Sequence {
    pub images: Vec<Rgba8Image>,
    pub stats: Vec<crate::render::FrameStats>,
    /// Host interval before each finished frame (ms).
    pub intervals: Vec<f64>,
}

/// Renders `poses` with `settings`, two frames in flight, reading every frame's display image.
/// The camera is left at the last pose.
pub fn render_sequence(r: &mut Renderer, settings: &RenderSettings, poses: &[Camera]) -> Result<Sequence> {
    if r.in_flight() > 0 {
        bail!("render_sequence: {} frame(s) still in flight", r.in_flight());
    }
    // A path is a cut: no history from whatever the renderer drew before it.
    r.reset_history();
    let mut seq = Sequence { images: Vec::new(), stats: Vec::new(), intervals: Vec::new() };
    let mut last = Instant::now();
    let mut take = |r: &mut Renderer, seq: &mut Sequence| -> Result<()> {
        let f = r.finish()?;
        let now = Instant::now();
        seq.intervals.push((now - last).as_secs_f64() * 1e3);
        last = now;
        seq.images.push(f.image.context("a path frame's image")?);
        seq.stats.push(f.stats);
        Ok(())
    };
    for pose in poses {
        if r.in_flight() >= FRAMES_IN_FLIGHT {
            take(r, &mut seq)?;
        }
        r.set_camera(pose.clone());
        r.submit(settings, Readback::DISPLAY)?;
    }
    while r.in_flight() > 0 {
        take(r, &mut seq)?;
    }
    Ok(seq)
}

/// The references of every pose (cached per pose), in order; the camera is left at the last.
pub fn references(r: &mut Renderer, b: &BenchSettings, poses: &[Camera]) -> Result<(Vec<Rgba8Image>, usize)> {
    let refs = PathReferences::of(r, b, poses)?;
    Ok((refs.images, refs.cached))
}

/// The references of a path: each pose's image and floor, and their mean floor.
pub struct PathReferences {
    pub images: Vec<Rgba8Image>,
    pub floors: Vec<ReferenceFloor>,
    pub floor: ReferenceFloor,
    /// Poses whose reference came from the cache.
    pub cached: usize,
    pub render_ms: f64,
}

impl PathReferences {
    /// Renders (or loads) every pose's reference; the camera is left at the last pose.
    pub fn of(r: &mut Renderer, b: &BenchSettings, poses: &[Camera]) -> Result<PathReferences> {
        let start = Instant::now();
        let mut refs: Vec<Reference> = Vec::with_capacity(poses.len());
        for (k, pose) in poses.iter().enumerate() {
            r.set_camera(pose.clone());
            let rf = super::reference::reference(r, &b.frame, b.reference_ss, &b.cache_dir)
                .with_context(|| format!("the reference of path frame {k}"))?;
            refs.push(rf);
        }
        let floors: Vec<ReferenceFloor> = refs.iter().map(|rf| rf.floor).collect();
        Ok(PathReferences {
            floor: mean_floor(&floors, b.reference_ss),
            floors,
            cached: refs.iter().filter(|rf| rf.cached).count(),
            images: refs.into_iter().map(|rf| rf.image).collect(),
            render_ms: start.elapsed().as_secs_f64() * 1e3,
        })
    }
}

/// The mean of the poses' floors.
fn mean_floor(floors: &[ReferenceFloor], ss: u32) -> ReferenceFloor {
    let n = floors.len().max(1) as f64;
    let sum = |f: fn(&ReferenceFloor) -> f64| floors.iter().map(f).sum::<f64>() / n;
    ReferenceFloor::from_parts(ss, sum(|f| f.flip_mean), sum(|f| f.mse), sum(|f| f.unconverged_share))
}

/// Runs the temporal bench and writes its files into `t.bench.out_dir`.
pub fn run_temporal(
    r: &mut Renderer,
    t: &TemporalSettings,
    path: &CameraPath,
    progress: bool,
) -> Result<TemporalReport> {
    let b = &t.bench;
    let start_camera = r.scene().camera.clone();
    let poses = path.poses(t.path_frames)?;
    if progress {
        eprintln!("references: {} frames of {}x{} samples a pixel", poses.len(), b.reference_ss, b.reference_ss);
    }
    let path_refs = PathReferences::of(r, b, &poses)?;
    let (refs, floor) = (&path_refs.images, path_refs.floor);
    let specs = b.specs();
    let gif_dir = b.out_dir.join("gif");
    let mut files = Vec::new();
    if t.gif {
        std::fs::create_dir_all(&gif_dir).with_context(|| format!("creating {}", gif_dir.display()))?;
        write_gif(&gif_dir.join("reference.gif"), refs)?;
        files.push("gif/reference.gif".to_string());
    }
    let mut runs = Vec::with_capacity(specs.len());
    let mut ssaa_images: Option<Vec<Rgba8Image>> = None;
    for (i, spec) in specs.iter().enumerate() {
        if progress {
            eprintln!("[{}/{}] {} τ={}", i + 1, specs.len(), spec.label(), spec.threshold);
        }
        let s = RenderSettings { sampling: spec.sampling(&b.frame.sampling), ..b.frame.clone() };
        let seq = render_sequence(r, &s, &poses)?;
        let (mut run, maps) = measure_sequence(spec, &seq, refs, t.gif)?;
        run.within_reference_floor = floor.contains(run.flip_mean, run.psnr);
        if t.decision_churn && spec.method.is_adaptive() && !spec.temporal {
            run.decision_churn = Some(decision_churn(r, &s, &poses, &seq, refs, ssaa_images.as_deref())?);
        }
        if t.gif {
            let slug = slug(spec);
            write_gif(&gif_dir.join(format!("{slug}.gif")), &seq.images)?;
            write_gif(&gif_dir.join(format!("{slug}-flip.gif")), &maps)?;
            files.push(format!("gif/{slug}.gif"));
            files.push(format!("gif/{slug}-flip.gif"));
        }
        if t.decision_churn && spec.method == Method::Ssaa && ssaa_images.is_none() {
            ssaa_images = Some(seq.images);
        }
        runs.push(run);
    }
    r.set_camera(start_camera);
    compare_with_baselines(&mut runs, &floor);
    let info = &r.gpu().info;
    files.splice(0..0, ["temporal.csv".to_string(), "temporal_frames.csv".to_string()]);
    let report = TemporalReport {
        device: info.name.clone(),
        driver: info.driver.clone(),
        vulkan_version: info.api_version.clone(),
        backend: r.backend.name().to_string(),
        version: env!("CARGO_PKG_VERSION").to_string(),
        git_revision: env!("TRISAMPLE_GIT_REV").to_string(),
        scene: r.scene().name.clone(),
        settings: t.json(),
        poses: poses.iter().enumerate().map(|(k, c)| Pose::of(k, c)).collect(),
        reference: TemporalReference {
            method: super::reference::PATTERN_NAME.into(),
            ss: b.reference_ss,
            cached_frames: path_refs.cached,
            rendered_frames: poses.len() - path_refs.cached,
            render_ms: path_refs.render_ms,
            floors: path_refs.floors.clone(),
        },
        reference_floor: floor,
        runs,
        files,
    };
    write_outputs(&b.out_dir, &report)?;
    Ok(report)
}

/// Per-frame and whole-path figures of one rendered sequence; with `maps`, the FLIP maps drawn.
pub fn measure_sequence(
    spec: &RunSpec,
    seq: &Sequence,
    refs: &[Rgba8Image],
    maps: bool,
) -> Result<(TemporalRun, Vec<Rgba8Image>)> {
    let n = seq.images.len();
    anyhow::ensure!(n == refs.len() && n > 0, "{n} frames for {} references", refs.len());
    let mut per_frame = Vec::with_capacity(n);
    let mut images = Vec::new();
    let mut mse_sum = 0.0;
    for k in 0..n {
        let (img, st) = (&seq.images[k], &seq.stats[k]);
        let (m, map) = compare_with_map(img, &refs[k])?;
        if maps {
            images.push(flip_image(&map, img.width, img.height));
        }
        mse_sum += m.mse;
        let tmse = if k > 0 { Some(temporal_mse(&seq.images[k - 1], img, &refs[k - 1], &refs[k])?) } else { None };
        let pixels = f64::from(img.width) * f64::from(img.height);
        per_frame.push(TemporalFrame {
            frame: k,
            rays: st.rays,
            rays_per_pixel: st.rays as f64 / pixels,
            samples_per_pixel: st.samples_traced as f64 / pixels,
            flip_mean: m.flip_mean,
            psnr: m.psnr,
            flip_over_0_1: m.flip_over_0_1,
            tmse,
            tpsnr: tmse.map(psnr_from_mse),
            gpu_ms: st.gpu_ms(),
        });
    }
    let nf = n as f64;
    let mean = |f: &dyn Fn(&TemporalFrame) -> f64| per_frame.iter().map(f).sum::<f64>() / nf;
    let worst = |key: &dyn Fn(&TemporalFrame) -> f64| {
        per_frame.iter().max_by(|a, b| key(a).total_cmp(&key(b))).map(|f| f.frame).unwrap_or(0)
    };
    let flip_worst_frame = worst(&|f| f.flip_mean);
    let psnr_worst_frame = worst(&|f| -f.psnr);
    let pairs: Vec<&TemporalFrame> = per_frame.iter().filter(|f| f.tmse.is_some()).collect();
    let tmse = (!pairs.is_empty()).then(|| pairs.iter().filter_map(|f| f.tmse).sum::<f64>() / pairs.len() as f64);
    let tworst = pairs.iter().max_by(|a, b| a.tmse.unwrap_or(0.0).total_cmp(&b.tmse.unwrap_or(0.0)));
    let run = TemporalRun {
        spec: spec.clone(),
        label: spec.label(),
        frames: n,
        rays_per_frame: mean(&|f| f.rays as f64),
        rays_per_frame_max: per_frame.iter().map(|f| f.rays).max().unwrap_or(0),
        rays_per_pixel: mean(&|f| f.rays_per_pixel),
        samples_per_pixel: mean(&|f| f.samples_per_pixel),
        flip_mean: mean(&|f| f.flip_mean),
        flip_worst: per_frame[flip_worst_frame].flip_mean,
        flip_worst_frame,
        psnr: psnr_from_mse(mse_sum / nf),
        psnr_worst: per_frame[psnr_worst_frame].psnr,
        psnr_worst_frame,
        psnr_mean_db: mean(&|f| f.psnr),
        tmse,
        tpsnr: tmse.map(psnr_from_mse),
        tpsnr_worst: tworst.and_then(|f| f.tpsnr),
        tpsnr_worst_frame: tworst.map(|f| f.frame),
        ray_ratio_ssaa: None,
        flip_ratio_ssaa: None,
        tpsnr_minus_ssaa: None,
        ray_ratio_rgss: None,
        flip_ratio_rgss: None,
        tpsnr_minus_rgss: None,
        gpu_ms: super::timing::Spread::of(&per_frame.iter().map(|f| f.gpu_ms).collect::<Vec<_>>()).median,
        frame_ms: super::timing::Spread::of(&seq.intervals).median,
        decision_churn: None,
        per_frame,
        within_reference_floor: false,
        flip_vs_ssaa_within_reference_floor: None,
        flip_vs_rgss_within_reference_floor: None,
    };
    Ok((run, images))
}

/// Renders the path again frame by frame with captures and measures the decision's churn (and,
/// given ssaa's sequence, ssaa's temporal error over the same pixels). The captured frames must
/// be the sequence's frames (else the analysis would be of other images).
pub fn decision_churn(
    r: &mut Renderer,
    settings: &RenderSettings,
    poses: &[Camera],
    seq: &Sequence,
    refs: &[Rgba8Image],
    ssaa: Option<&[Rgba8Image]>,
) -> Result<DecisionChurn> {
    use crate::sampling::sample_map::finest_levels;
    let mut finest = Vec::with_capacity(poses.len());
    for (k, pose) in poses.iter().enumerate() {
        r.set_camera(pose.clone());
        let (frame, capture) = r.render_captured(settings)?;
        if frame.image != seq.images[k] {
            bail!("--decision-churn: the captured frame {k} differs from the frame rendered in flight");
        }
        finest.push(finest_levels(&capture.level_states(), frame.image.width, frame.image.height));
    }
    let n = seq.images.len();
    let pixels = finest.first().map_or(0, Vec::len);
    let (mut changed_px, mut changed_err, mut steady_err) = (0usize, 0.0, 0.0);
    let (mut ssaa_changed, mut ssaa_steady) = (0.0, 0.0);
    for k in 1..n {
        let map = crate::metrics::temporal_error_map(&seq.images[k - 1], &seq.images[k], &refs[k - 1], &refs[k])?;
        let base = match ssaa {
            Some(b) => Some(crate::metrics::temporal_error_map(&b[k - 1], &b[k], &refs[k - 1], &refs[k])?),
            None => None,
        };
        for (i, e) in map.iter().enumerate() {
            let b = base.as_ref().map_or(0.0, |m| m[i]);
            if finest[k][i] != finest[k - 1][i] {
                changed_px += 1;
                changed_err += e;
                ssaa_changed += b;
            } else {
                steady_err += e;
                ssaa_steady += b;
            }
        }
    }
    let all = ((n.max(2) - 1) * pixels) as f64;
    let per = |sum: f64, count: usize| if count > 0 { sum / count as f64 } else { 0.0 };
    Ok(DecisionChurn {
        changed_share: changed_px as f64 / all,
        tmse_changed: changed_err / all,
        tmse_steady: steady_err / all,
        tmse_per_changed_pixel: per(changed_err, changed_px),
        tmse_per_steady_pixel: per(steady_err, (all as usize).saturating_sub(changed_px)),
        ssaa_tmse_changed: ssaa.map(|_| ssaa_changed / all),
        ssaa_tmse_steady: ssaa.map(|_| ssaa_steady / all),
    })
}

/// Fills the ratios against ssaa (the first ssaa run) and rgss, and marks FLIP comparisons whose
/// gap is within the references' floor.
fn compare_with_baselines(runs: &mut [TemporalRun], floor: &ReferenceFloor) {
    let find = |m: Method| runs.iter().find(|r| r.spec.method == m).map(|r| (r.rays_per_frame, r.flip_mean, r.tpsnr));
    let (ssaa, rgss) = (find(Method::Ssaa), find(Method::Rgss));
    let delta = |a: Option<f64>, b: Option<f64>| match (a, b) {
        (Some(a), Some(b)) if a.is_finite() && b.is_finite() => Some(a - b),
        _ => None,
    };
    for r in runs.iter_mut() {
        if let Some((rays, flip, tpsnr)) = ssaa {
            r.ray_ratio_ssaa = Some(r.rays_per_frame / rays);
            r.flip_ratio_ssaa = Some(r.flip_mean / flip);
            r.tpsnr_minus_ssaa = delta(r.tpsnr, tpsnr);
            r.flip_vs_ssaa_within_reference_floor = Some(!floor.separates_flip(r.flip_mean, flip));
        }
        if let Some((rays, flip, tpsnr)) = rgss {
            r.ray_ratio_rgss = Some(r.rays_per_frame / rays);
            r.flip_ratio_rgss = Some(r.flip_mean / flip);
            r.tpsnr_minus_rgss = delta(r.tpsnr, tpsnr);
            r.flip_vs_rgss_within_reference_floor = Some(!floor.separates_flip(r.flip_mean, flip));
        }
    }
}

/// A file-name form of a configuration: `classic`, `ssaa-s2`, `rgss`, `tri-support-l3-t0.05`.
pub fn slug(spec: &RunSpec) -> String {
    let still = slug_still(spec);
    if spec.temporal {
        format!("{still}-temporal")
    } else {
        still
    }
}

fn slug_still(spec: &RunSpec) -> String {
    let tau = if spec.threshold.is_finite() { format!("{}", spec.threshold) } else { "inf".into() };
    match spec.method {
        Method::Quad | Method::Tri => {
            // Every swept choice that tells two adaptive runs apart, so their GIFs do not collide.
            let finest = if spec.finest == crate::sampling::Finest::Rgss { "-rgss" } else { "" };
            let metric = if spec.metric == crate::sampling::Metric::Colour {
                String::new()
            } else {
                format!("-{}", spec.metric.name())
            };
            let cover = if spec.coverage == crate::sampling::Coverage::Thin { "-cover" } else { "" };
            format!("{}{finest}{metric}{cover}-{}-l{}-t{tau}", spec.method.name(), spec.rule.name(), spec.levels)
        }
        Method::Ssaa => format!("ssaa-s{}", spec.ss),
        m => m.name().to_string(),
    }
}

/// An animated GIF of `frames` (25 frames a second, looping).
pub fn write_gif(path: &Path, frames: &[Rgba8Image]) -> Result<()> {
    use image::codecs::gif::{GifEncoder, Repeat};
    let file = std::fs::File::create(path).with_context(|| format!("writing {}", path.display()))?;
    let mut enc = GifEncoder::new_with_speed(std::io::BufWriter::new(file), 10);
    enc.set_repeat(Repeat::Infinite).with_context(|| format!("writing {}", path.display()))?;
    for f in frames {
        let raw: Vec<u8> = f.pixels.iter().flatten().copied().collect();
        let rgba = image::RgbaImage::from_raw(f.width, f.height, raw).context("GIF frame size")?;
        let frame = image::Frame::from_parts(rgba, 0, 0, image::Delay::from_numer_denom_ms(40, 1));
        enc.encode_frame(frame).with_context(|| format!("writing {}", path.display()))?;
    }
    Ok(())
}

/// The columns of temporal.csv, one row per configuration.
pub const CSV_COLUMNS: [&str; 26] = [
    "method",
    "rule",
    "lattice",
    "levels",
    "ss",
    "threshold",
    "frames",
    "rays_per_frame",
    "rays_per_pixel",
    "samples_per_pixel",
    "flip_mean",
    "flip_worst",
    "flip_worst_frame",
    "psnr",
    "psnr_worst",
    "psnr_worst_frame",
    "tpsnr",
    "tpsnr_worst",
    "ray_ratio_ssaa",
    "flip_ratio_ssaa",
    "tpsnr_minus_ssaa",
    "ray_ratio_rgss",
    "flip_ratio_rgss",
    "tpsnr_minus_rgss",
    "gpu_ms",
    "temporal",
];

/// The columns of temporal_frames.csv, one row per configuration and frame.
pub const FRAME_CSV_COLUMNS: [&str; 16] = [
    "method",
    "rule",
    "lattice",
    "levels",
    "ss",
    "threshold",
    "frame",
    "rays",
    "rays_per_pixel",
    "samples_per_pixel",
    "flip_mean",
    "psnr",
    "flip_over_0_1",
    "tpsnr",
    "gpu_ms",
    "temporal",
];

fn spec_cells(s: &RunSpec) -> String {
    format!(
        "{},{},{},{},{},{}",
        s.method.name(),
        s.rule.name(),
        s.lattice.name(),
        s.levels,
        s.ss,
        num(f64::from(s.threshold))
    )
}

pub fn csv(runs: &[TemporalRun]) -> String {
    let mut out = CSV_COLUMNS.join(",");
    out.push('\n');
    for r in runs {
        let _ = writeln!(
            out,
            "{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{}",
            spec_cells(&r.spec),
            r.frames,
            num(r.rays_per_frame),
            num(r.rays_per_pixel),
            num(r.samples_per_pixel),
            num(r.flip_mean),
            num(r.flip_worst),
            r.flip_worst_frame,
            num(r.psnr),
            num(r.psnr_worst),
            r.psnr_worst_frame,
            r.tpsnr.map(num).unwrap_or_default(),
            r.tpsnr_worst.map(num).unwrap_or_default(),
            opt_num(r.ray_ratio_ssaa),
            opt_num(r.flip_ratio_ssaa),
            opt_num(r.tpsnr_minus_ssaa),
            opt_num(r.ray_ratio_rgss),
            opt_num(r.flip_ratio_rgss),
            opt_num(r.tpsnr_minus_rgss),
            num(r.gpu_ms),
            r.spec.temporal
        );
    }
    out
}

pub fn frames_csv(runs: &[TemporalRun]) -> String {
    let mut out = FRAME_CSV_COLUMNS.join(",");
    out.push('\n');
    for r in runs {
        let cells = spec_cells(&r.spec);
        for f in &r.per_frame {
            let _ = writeln!(
                out,
                "{cells},{},{},{},{},{},{},{},{},{},{}",
                f.frame,
                f.rays,
                num(f.rays_per_pixel),
                num(f.samples_per_pixel),
                num(f.flip_mean),
                num(f.psnr),
                num(f.flip_over_0_1),
                f.tpsnr.map(num).unwrap_or_default(),
                num(f.gpu_ms),
                r.spec.temporal
            );
        }
    }
    out
}

/// The printed table: one line per configuration.
pub fn table(runs: &[TemporalRun]) -> String {
    let mut out = String::new();
    let _ = writeln!(
        out,
        "{:<22} {:>7} {:>8} {:>8} {:>8} {:>7} {:>7} {:>7} {:>9} {:>9}",
        "method", "τ", "rays/px", "FLIP", "worst", "PSNR", "worst", "tPSNR", "rays/ssaa", "FLIP/ssaa"
    );
    let db = |v: f64| if v.is_finite() { format!("{v:.2}") } else { "inf".into() };
    for r in runs {
        let tau = if r.spec.method.is_adaptive() { num_short(r.spec.threshold) } else { "-".into() };
        let _ = writeln!(
            out,
            "{:<22} {:>7} {:>8.3} {:>8.4} {:>8.4} {:>7} {:>7} {:>7} {:>9} {:>9}{}",
            r.label,
            tau,
            r.rays_per_pixel,
            r.flip_mean,
            r.flip_worst,
            db(r.psnr),
            db(r.psnr_worst),
            r.tpsnr.map(db).unwrap_or_else(|| "-".into()),
            r.ray_ratio_ssaa.map_or("-".into(), |v| format!("{:.0}%", 100.0 * v)),
            r.flip_ratio_ssaa.map_or("-".into(), |v| format!("{v:.2}")),
            if r.flip_vs_ssaa_within_reference_floor == Some(true) { " ≈floor" } else { "" }
        );
    }
    out
}

fn num_short(v: f32) -> String {
    if v.is_finite() {
        format!("{v}")
    } else {
        "inf".into()
    }
}

fn write_outputs(dir: &Path, report: &TemporalReport) -> Result<()> {
    std::fs::create_dir_all(dir).with_context(|| format!("creating {}", dir.display()))?;
    let mut json = serde_json::to_string_pretty(report)?;
    json.push('\n');
    output::write(&dir.join("temporal.json"), &json)?;
    output::write(&dir.join("temporal.csv"), &csv(&report.runs))?;
    output::write(&dir.join("temporal_frames.csv"), &frames_csv(&report.runs))
}
