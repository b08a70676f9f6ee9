//! A configuration's sequence along the path: rendered with frames in flight, each frame read
//! back, measured against its pose's reference (per-frame FLIP and PSNR, tPSNR between frames),
//! and the path's references with their floors.

use super::super::reference::{Reference, ReferenceFloor};
use super::super::{BenchSettings, RunSpec};
use super::schema::{TemporalFrame, TemporalRun};
use crate::gpu::FRAMES_IN_FLIGHT;
use crate::image_io::Rgba8Image;
use crate::metrics::{compare_with_map, flip_image, psnr_from_mse, temporal_mse};
use crate::render::{Readback, RenderSettings, Renderer};
use crate::scene::Camera;
use anyhow::{bail, Context, Result};
use std::time::Instant;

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
            let rf = crate::bench::reference::reference(r, &b.frame, b.reference_ss, &b.cache_dir)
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
        gpu_ms: crate::bench::timing::Spread::of(&per_frame.iter().map(|f| f.gpu_ms).collect::<Vec<_>>()).median,
        frame_ms: crate::bench::timing::Spread::of(&seq.intervals).median,
        decision_churn: None,
        per_frame,
        within_reference_floor: false,
        flip_vs_ssaa_within_reference_floor: None,
        flip_vs_rgss_within_reference_floor: None,
    };
    Ok((run, images))
}
