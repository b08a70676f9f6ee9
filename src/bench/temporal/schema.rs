//! What temporal.json holds (field names are a contract): each configuration's run over the
//! path and its frames, the decision's churn, the poses, the references and the report.

use super::super::reference::ReferenceFloor;
use super::super::{Provenance, RunSpec};
use super::TemporalSettingsJson;
use crate::json_number::{finite_or_string, opt_finite_or_string};
use crate::scene::Camera;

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
    #[serde(flatten)]
    pub provenance: Provenance,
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
