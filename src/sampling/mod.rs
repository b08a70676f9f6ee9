//! The paper's method (ALGORITHM.md §1–2): sampling methods, the level geometry of the
//! multi-resolution lattices, and (on the host) the contrast metric and tri neighbour indexing.
//! The GPU passes live in shaders/; this module says what they compute, free of Vulkan.

pub mod bits;
pub mod coverage;
pub mod geometry;
pub mod host;
pub mod lattice;
pub mod levels;
pub mod memory;
pub mod pack;
pub mod plan;
pub mod sample_map;

pub use levels::{plan_levels, Level, Pattern};
pub use memory::level_bytes;
pub use plan::{checkerboard_samples, plan_frame, CountedLevel, FramePlan, Post, Rows, Step};

use anyhow::{bail, Result};

/// How a frame is sampled.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Method {
    /// One ray path per pixel (the paper's baseline).
    Classic,
    /// Full supersampling: S×S ray paths per pixel.
    Ssaa,
    /// Adaptive on the square grid (4 opposite pairs, bilinear interpolation).
    Quad,
    /// Adaptive on the offset-row triangular grid (3 opposite pairs, barycentric interpolation).
    Tri,
    /// Rotated-grid 4× supersampling (the pattern GPUs ship as 4× MSAA).
    Rgss,
    /// One ray per pixel, then FXAA: a post-process edge blend on the display image (Lottes).
    Fxaa,
    /// Fewer pixels (1/scale² of them), upscaled: bilinear, or edge-adaptive with sharpening in
    /// the manner of FidelityFX Super Resolution 1 (EASU + RCAS).
    Upscale,
    /// Half the pixels in a checkerboard, the others reconstructed from their four neighbours.
    Checkerboard,
    /// One ray per pixel, a contrast mask, then rotated-grid or N-rooks supersamples at the
    /// flagged pixels only (the spatial half of adaptive temporal AA, Marrs et al. 2018; Jin et
    /// al. 2009).
    Selective,
}

/// How `upscale` brings its pixels to the screen.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Upscaler {
    Bilinear,
    /// Edge-adaptive upsampling (EASU) then robust contrast-adaptive sharpening (RCAS).
    Edge,
}

impl Upscaler {
    pub const ALL: [Upscaler; 2] = [Upscaler::Bilinear, Upscaler::Edge];

    pub fn name(self) -> &'static str {
        match self {
            Upscaler::Bilinear => "bilinear",
            Upscaler::Edge => "edge",
        }
    }
}

/// When a fine sample is traced rather than interpolated (ALGORITHM.md §2, §6).
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Rule {
    /// Its parent (the nearest coarse sample, the largest interpolation weight) is flagged.
    Parent,
    /// Any coarse sample of its interpolation support is flagged.
    Support,
}

/// Where each level's samples sit (ALGORITHM.md §6).
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Lattice {
    /// Each level's samples at its own cell centres: no coarse ray is reused.
    Centred,
    /// Each coarse sample is also a fine sample: its ray is reused.
    Nested,
}

/// The finest level's pattern for quad (issue 13): the square lattice of the other levels, or the
/// rotated grid (RGSS, the 4× MSAA positions; S = 2), whose four samples a pixel see the near
/// horizontal and vertical edges a square grid aliases. Coarser levels stay square; nested ones
/// sit on each pixel's first rotated-grid sample, so coarse rays are still reused.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Finest {
    Lattice,
    Rgss,
}

impl Finest {
    pub const ALL: [Finest; 2] = [Finest::Lattice, Finest::Rgss];

    /// The CLI's default: the rotated grid for quad at S = 2 — the best adaptive configuration on
    /// every suite scene (docs/PERFORMANCE.md, issue 13) — and the lattice otherwise (the only
    /// pattern tri and other S have).
    pub fn default_for(method: Method, ss: u32) -> Finest {
        if method == Method::Quad && ss == 2 {
            Finest::Rgss
        } else {
            Finest::Lattice
        }
    }

    pub fn name(self) -> &'static str {
        match self {
            Finest::Lattice => "lattice",
            Finest::Rgss => "rgss",
        }
    }
}

/// What the decision pass reads (issue 13; ALGORITHM.md §2 allows hit data in the metric): the
/// colour contrast alone; geometric edges alone (another object or material, a normal more than
/// 25° off, a depth step: `geometry.rs`), each counting as contrast 1; or both.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Metric {
    Colour,
    Geometry,
    Both,
}

impl Metric {
    pub const ALL: [Metric; 3] = [Metric::Colour, Metric::Geometry, Metric::Both];

    pub fn name(self) -> &'static str {
        match self {
            Metric::Colour => "colour",
            Metric::Geometry => "geometry",
            Metric::Both => "both",
        }
    }

    /// Levels a finer one is decided from keep their first hits.
    pub fn uses_geometry(self) -> bool {
        self != Metric::Colour
    }
}

/// Coverage for thin features (issue 13, part 3): a feature thinner than a level's spacing can
/// fall between its samples, so no decision ever sees it. `Thin` adds, after each decision, a
/// pass over the scene's triangles that flags the samples within one spacing of every projected
/// sliver (a triangle narrower than the spacing: `coverage.rs`), so their finer samples are
/// traced.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Coverage {
    Off,
    Thin,
}

impl Coverage {
    pub const ALL: [Coverage; 2] = [Coverage::Off, Coverage::Thin];

    pub fn name(self) -> &'static str {
        match self {
            Coverage::Off => "off",
            Coverage::Thin => "thin",
        }
    }
}

impl Method {
    pub const ALL: [Method; 9] = [
        Method::Classic,
        Method::Ssaa,
        Method::Quad,
        Method::Tri,
        Method::Rgss,
        Method::Fxaa,
        Method::Upscale,
        Method::Checkerboard,
        Method::Selective,
    ];

    pub fn name(self) -> &'static str {
        match self {
            Method::Classic => "classic",
            Method::Ssaa => "ssaa",
            Method::Quad => "quad",
            Method::Tri => "tri",
            Method::Rgss => "rgss",
            Method::Fxaa => "fxaa",
            Method::Upscale => "upscale",
            Method::Checkerboard => "checkerboard",
            Method::Selective => "selective",
        }
    }

    pub fn is_adaptive(self) -> bool {
        matches!(self, Method::Quad | Method::Tri)
    }

    /// Its frame ends in the screen's radiance, which temporal reuse blends with history.
    pub fn supports_temporal(self) -> bool {
        matches!(self, Method::Classic | Method::Ssaa | Method::Rgss | Method::Quad | Method::Tri)
    }

    /// Its runs form a curve over a threshold: τ for quad and tri, the mask threshold for
    /// selective.
    pub fn sweeps_threshold(self) -> bool {
        matches!(self, Method::Quad | Method::Tri | Method::Selective)
    }
}

impl Rule {
    pub const ALL: [Rule; 2] = [Rule::Parent, Rule::Support];

    pub fn name(self) -> &'static str {
        match self {
            Rule::Parent => "parent",
            Rule::Support => "support",
        }
    }
}

impl Lattice {
    pub const ALL: [Lattice; 2] = [Lattice::Centred, Lattice::Nested];

    pub fn name(self) -> &'static str {
        match self {
            Lattice::Centred => "centred",
            Lattice::Nested => "nested",
        }
    }
}

impl TraceMode {
    pub const ALL: [TraceMode; 2] = [TraceMode::List, TraceMode::Flags];

    pub fn name(self) -> &'static str {
        match self {
            TraceMode::List => "list",
            TraceMode::Flags => "flags",
        }
    }
}

/// How the trace pass of a refined level finds its samples.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "lowercase")]
pub enum TraceMode {
    /// The refinement pass appends traced samples to a list; an indirect dispatch shoots them.
    List,
    /// Every sample of the level gets a thread that checks its state (the simple variant).
    Flags,
}

/// The sampling half of a frame's settings.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct SamplingSettings {
    pub method: Method,
    /// Supersampling factor S (a power of two): the finest level has (W·S)×(H·S) samples.
    pub ss: u32,
    /// L: levels of the adaptive methods (1 = plain sampling at factor S).
    pub levels: u32,
    /// τ: a coarse sample is flagged when its contrast d ≥ τ (0 traces all, ∞ none).
    pub threshold: f32,
    pub rule: Rule,
    pub lattice: Lattice,
    pub trace_mode: TraceMode,
    /// A sub-pixel shift of every sample, in screen pixels (the reference's sub-frames use it).
    pub offset: [f32; 2],
    /// Finest-level samples held at once (the strip, `plan.rs`); 0: one screen's worth (W·H).
    pub strip_samples: u64,
    /// upscale: screen pixels per traced pixel along each axis (≥ 1; 1 is classic).
    pub scale: f32,
    pub upscaler: Upscaler,
    /// upscale with the edge upscaler: RCAS sharpening in stops (0 = sharpest; larger is softer).
    pub sharpness: f32,
    /// selective: samples per flagged pixel (4: rotated grid; 8 or 16: N-rooks).
    pub selective_samples: u32,
    /// selective: a pixel is supersampled where its contrast (the decision metric of §2 over its
    /// eight neighbours) is at least this (0 flags every pixel, inf none).
    pub mask_threshold: f32,
    /// quad: the finest level's pattern.
    pub finest: Finest,
    /// quad and tri: what the decision reads.
    pub metric: Metric,
    /// quad and tri: whether projected slivers flag the samples around them too.
    pub coverage: Coverage,
    /// Reuse across frames (issue 14): each frame's lattice is jittered, the previous frames'
    /// result is reprojected with each pixel's first-hit depth and blended in where it still sees
    /// the same surface (`temporal.comp`). Classic, ssaa, rgss, quad and tri.
    pub temporal: bool,
    /// A temporally stable decision (issue 14), quad and tri: a sample whose 3×3 neighbourhood
    /// was flagged on the previous frame stays flagged down to `hysteresis · τ` (0: off, the
    /// decision made afresh each frame; below 1). Ignored by the other methods, like τ.
    pub hysteresis: f32,
}

impl Default for SamplingSettings {
    fn default() -> Self {
        SamplingSettings {
            method: Method::Classic,
            ss: 2,
            levels: 3,
            threshold: 0.05,
            rule: Rule::Support,
            lattice: Lattice::Nested,
            trace_mode: TraceMode::List,
            offset: [0.0, 0.0],
            strip_samples: 0,
            scale: 2.0,
            upscaler: Upscaler::Edge,
            sharpness: 0.25,
            selective_samples: 8,
            mask_threshold: 0.05,
            finest: Finest::Lattice,
            metric: Metric::Colour,
            coverage: Coverage::Off,
            temporal: false,
            hysteresis: 0.0,
        }
    }
}

impl SamplingSettings {
    /// The factor the finest level really uses (classic is always 1).
    pub fn effective_ss(&self) -> u32 {
        match self.method {
            Method::Classic | Method::Fxaa | Method::Upscale | Method::Checkerboard | Method::Selective => 1,
            Method::Rgss => 2,
            Method::Ssaa | Method::Quad | Method::Tri => self.ss,
        }
    }

    /// The settings that decide which levels and buffers a frame needs (τ, rule, trace mode and
    /// thresholds change only what the passes do).
    pub fn shape(&self) -> Shape {
        Shape {
            method: self.method,
            ss: self.effective_ss(),
            levels: if self.method.is_adaptive() { self.levels } else { 1 },
            lattice: self.lattice,
            strip_samples: self.strip_samples,
            scale_bits: if self.method == Method::Upscale { self.scale.to_bits() } else { 0 },
            upscaler: if self.method == Method::Upscale { Some(self.upscaler) } else { None },
            selective_samples: if self.method == Method::Selective { self.selective_samples } else { 0 },
            finest: if self.method == Method::Quad { self.finest } else { Finest::Lattice },
            metric: if self.method.is_adaptive() { self.metric } else { Metric::Colour },
            temporal: self.temporal,
            hysteresis: self.method.is_adaptive() && self.hysteresis > 0.0,
        }
    }

    pub fn validate(&self) -> Result<()> {
        if self.ss == 0 || !self.ss.is_power_of_two() || self.ss > 16 {
            bail!("--ss {}: the supersampling factor must be a power of two from 1 to 16", self.ss);
        }
        if self.threshold.is_nan() || self.threshold < 0.0 {
            bail!("--threshold {}: τ must be a number >= 0 (0 traces every sample, inf none)", self.threshold);
        }
        if self.levels == 0 {
            bail!("--levels 0: at least one level is needed");
        }
        if !(self.scale.is_finite() && (1.0..=8.0).contains(&self.scale)) {
            bail!("--scale {}: the upscale factor must be from 1 to 8", self.scale);
        }
        if !(self.sharpness.is_finite() && (0.0..=2.0).contains(&self.sharpness)) {
            bail!("--sharpness {}: RCAS sharpness is in stops, from 0 (sharpest) to 2", self.sharpness);
        }
        if ![4, 8, 16].contains(&self.selective_samples) {
            bail!("--selective-samples {}: 4 (rotated grid), 8 or 16 (N-rooks)", self.selective_samples);
        }
        if self.finest == Finest::Rgss && !(self.method == Method::Quad && self.ss == 2) {
            bail!(
                "--finest rgss with --method {} --ss {}: the rotated grid is 2×2 samples a pixel on the square \
                 grid (--method quad --ss 2)",
                self.method.name(),
                self.ss
            );
        }
        if self.coverage == Coverage::Thin && !self.method.is_adaptive() {
            bail!(
                "--coverage thin with --method {}: coverage flags the samples of the adaptive methods' levels \
                 (--method quad or tri)",
                self.method.name()
            );
        }
        if self.temporal && !self.method.supports_temporal() {
            bail!(
                "--temporal with --method {}: reuse across frames is for classic, ssaa, rgss, quad and tri",
                self.method.name()
            );
        }
        if !(0.0..1.0).contains(&self.hysteresis) {
            bail!(
                "--hysteresis {}: the share of τ a recently refined sample stays refined down to, from 0 (off) \
                 to below 1",
                self.hysteresis
            );
        }
        if self.mask_threshold.is_nan() || self.mask_threshold < 0.0 {
            bail!("--mask-threshold {}: must be a number >= 0 (0 flags every pixel, inf none)", self.mask_threshold);
        }
        Ok(())
    }
}

/// What decides a frame's images and buffers (`SamplingSettings::shape`).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Shape {
    pub method: Method,
    pub ss: u32,
    pub levels: u32,
    pub lattice: Lattice,
    pub strip_samples: u64,
    pub scale_bits: u32,
    pub upscaler: Option<Upscaler>,
    pub selective_samples: u32,
    pub finest: Finest,
    pub metric: Metric,
    pub temporal: bool,
    pub hysteresis: bool,
}
