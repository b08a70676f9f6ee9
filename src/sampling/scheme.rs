//! A frame's sampling as a type: each method carries only the parameters it reads, so a
//! parameter another method owns (a τ on classic, a mask threshold on quad, coverage on fxaa)
//! cannot be written. The parts every method shares (reuse across frames, the decision's
//! hysteresis, the trace mode, the sub-pixel offset, the strip budget) sit beside it in
//! [`SamplingSettings`]. Its one flat form is [`SamplingParams`](super::params::SamplingParams)
//! (the CLI's flags, the viewer's knobs and the JSON); its names — label, slug and the key of a
//! results row — come from here.

use super::{Coverage, Finest, Lattice, Method, Metric, Rule, TraceMode, Upscaler};
use anyhow::{bail, Result};

/// The adaptive methods' grid (docs/ALGORITHM.md §1–2).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Grid {
    /// The square grid: 4 opposite pairs, bilinear interpolation.
    Quad,
    /// The offset-row triangular grid: 3 opposite pairs, barycentric interpolation.
    Tri,
}

impl Grid {
    pub fn method(self) -> Method {
        match self {
            Grid::Quad => Method::Quad,
            Grid::Tri => Method::Tri,
        }
    }
}

/// quad and tri: the multi-resolution lattice and its decision.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Adaptive {
    pub grid: Grid,
    /// S (a power of two): the finest level has (W·S)×(H·S) samples.
    pub ss: u32,
    /// L: levels (1 = plain sampling at factor S).
    pub levels: u32,
    /// τ: a coarse sample is flagged when its contrast d ≥ τ (0 traces all, ∞ none).
    pub threshold: f32,
    pub rule: Rule,
    pub lattice: Lattice,
    /// The finest level's pattern (the rotated grid needs S = 2).
    pub finest: Finest,
    /// What the decision reads.
    pub metric: Metric,
    /// Whether projected slivers flag the samples around them too.
    pub coverage: Coverage,
}

impl Adaptive {
    /// The adaptive defaults, stated once (the CLI's flags default to these, except L, which
    /// defaults to `--levels auto`: [`super::levels::auto_levels`], 3 at S = 2 as here; the finest
    /// pattern and coverage per method: [`Finest::default_for`], [`Coverage::default_for`]).
    pub const DEFAULT: Adaptive = Adaptive {
        grid: Grid::Tri,
        ss: 2,
        levels: 3,
        threshold: 0.05,
        // Straddle: at the joint tolerance, rgss's quality with 7-31 % fewer rays than the
        // support rule on four suite scenes and 2 % fewer on DamagedHelmet, 15 % more on the
        // stripes (docs/performance/quality.md, "The straddle rule").
        rule: Rule::Straddle,
        lattice: Lattice::Nested,
        finest: Finest::Rgss,
        // Texture detail: the same decisions as colour contrast where nothing is textured (the
        // suite's other four scenes, bit for bit), on the stripes 47 % of rgss's rays at its
        // quality where colour needed 58 %, on DamagedHelmet the same rays (+0.1 %) and error, at
        // no measurable cost a frame (docs/performance/quality.md, "Texture detail").
        metric: Metric::Texture,
        coverage: Coverage::Thin,
    };

    /// `grid` with the defaults, and the finest pattern the CLI picks for it.
    pub fn new(grid: Grid) -> Adaptive {
        let d = Adaptive { grid, ..Adaptive::DEFAULT };
        Adaptive { finest: Finest::default_for(grid.method(), d.ss), ..d }
    }
}

/// upscale: fewer pixels, brought to the screen.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Upscale {
    /// Screen pixels per traced pixel along each axis (1 to 8; 1 is classic).
    pub scale: f32,
    pub upscaler: Upscaler,
    /// The edge upscaler's RCAS sharpening in stops (0 = sharpest; larger is softer).
    pub sharpness: f32,
}

impl Upscale {
    pub const DEFAULT: Upscale = Upscale { scale: 2.0, upscaler: Upscaler::Edge, sharpness: 0.25 };
}

/// selective: supersamples where a contrast mask fires.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Selective {
    /// Samples per flagged pixel (4: rotated grid; 8 or 16: N-rooks).
    pub samples: u32,
    /// A pixel is supersampled where its contrast over its eight neighbours is at least this
    /// (0 flags every pixel, ∞ none).
    pub mask_threshold: f32,
}

impl Selective {
    pub const DEFAULT: Selective = Selective { samples: 8, mask_threshold: 0.05 };
}

/// How a frame is sampled, with each method's own parameters.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Scheme {
    /// One ray path per pixel (the paper's baseline).
    Classic,
    /// Full supersampling: S×S ray paths per pixel.
    Ssaa {
        ss: u32,
    },
    /// Rotated-grid 4× supersampling (the pattern GPUs ship as 4× MSAA).
    Rgss,
    /// One ray per pixel, then FXAA on the display image.
    Fxaa,
    Upscale(Upscale),
    /// Half the pixels in a checkerboard, the others reconstructed.
    Checkerboard,
    Selective(Selective),
    /// quad or tri.
    Adaptive(Adaptive),
}

impl Scheme {
    pub fn method(&self) -> Method {
        match self {
            Scheme::Classic => Method::Classic,
            Scheme::Ssaa { .. } => Method::Ssaa,
            Scheme::Rgss => Method::Rgss,
            Scheme::Fxaa => Method::Fxaa,
            Scheme::Upscale(_) => Method::Upscale,
            Scheme::Checkerboard => Method::Checkerboard,
            Scheme::Selective(_) => Method::Selective,
            Scheme::Adaptive(a) => a.grid.method(),
        }
    }

    pub fn quad() -> Scheme {
        Scheme::Adaptive(Adaptive::new(Grid::Quad))
    }

    pub fn tri() -> Scheme {
        Scheme::Adaptive(Adaptive::new(Grid::Tri))
    }

    pub fn upscale() -> Scheme {
        Scheme::Upscale(Upscale::DEFAULT)
    }

    pub fn selective() -> Scheme {
        Scheme::Selective(Selective::DEFAULT)
    }
}

/// The sampling half of a frame's settings: the scheme and what every scheme shares.
#[derive(Clone, Debug, PartialEq)]
pub struct SamplingSettings {
    pub scheme: Scheme,
    /// Reuse across frames: a still camera's lattice is jittered frame to frame, the previous
    /// frames' result is reprojected with each pixel's first-hit depth and blended in where it
    /// still sees the same surface (`temporal.comp`). Classic, ssaa, rgss, quad and tri.
    pub temporal: bool,
    /// A temporally stable decision (quad and tri; the others have no decision): a sample whose
    /// 3×3 neighbourhood was flagged on the previous frame stays flagged down to
    /// `hysteresis · τ` (0: off, decided afresh each frame; below 1).
    pub hysteresis: f32,
    /// How the trace pass of a refined level finds its samples (quad and tri refine levels).
    pub trace_mode: TraceMode,
    /// A sub-pixel shift of every sample, in screen pixels (the reference's sub-frames use it).
    pub offset: [f32; 2],
    /// The texture footprint of every sample, in screen pixels, where it is not the sample's own
    /// spacing: the reference's sub-frames, each one sample of F×F a pixel, take 1/F.
    pub footprint: Option<f32>,
    /// Finest-level samples held at once (the strip, `plan.rs`); 0: one screen's worth (W·H).
    pub strip_samples: u64,
}

impl Default for SamplingSettings {
    fn default() -> Self {
        SamplingSettings::new(Scheme::Classic)
    }
}

impl From<Scheme> for SamplingSettings {
    fn from(scheme: Scheme) -> Self {
        SamplingSettings::new(scheme)
    }
}

impl From<Adaptive> for SamplingSettings {
    fn from(a: Adaptive) -> Self {
        SamplingSettings::new(Scheme::Adaptive(a))
    }
}

impl SamplingSettings {
    /// `scheme` with the shared parts at their defaults (no reuse, no hysteresis, list trace).
    pub fn new(scheme: Scheme) -> SamplingSettings {
        SamplingSettings {
            scheme,
            temporal: false,
            hysteresis: 0.0,
            trace_mode: TraceMode::List,
            offset: [0.0, 0.0],
            footprint: None,
            strip_samples: 0,
        }
    }

    pub fn method(&self) -> Method {
        self.scheme.method()
    }

    /// Whether the frame refines: quad or tri with two levels or more, the frames whose plan has
    /// a finest level below a coarser one (`FramePlan::show_traced`'s rule).
    pub fn refines(&self) -> bool {
        self.adaptive().is_some_and(|a| a.levels >= 2)
    }

    pub fn adaptive(&self) -> Option<&Adaptive> {
        match &self.scheme {
            Scheme::Adaptive(a) => Some(a),
            _ => None,
        }
    }

    pub fn adaptive_mut(&mut self) -> Option<&mut Adaptive> {
        match &mut self.scheme {
            Scheme::Adaptive(a) => Some(a),
            _ => None,
        }
    }

    /// Samples a pixel of the finest level's pattern: S² on the lattice (1 for classic and the
    /// methods with one ray a pixel), 4 for rgss, 8 and 16 for the N-rooks patterns.
    pub fn finest_samples(&self) -> u32 {
        let finest = self.adaptive().map(|a| a.finest);
        match (&self.scheme, finest) {
            (Scheme::Rgss, _) | (_, Some(Finest::Rgss)) => 4,
            (_, Some(Finest::NRooks8)) => 8,
            (_, Some(Finest::NRooks16)) => 16,
            _ => self.effective_ss().pow(2),
        }
    }

    /// The factor the finest level really uses (classic is always 1).
    pub fn effective_ss(&self) -> u32 {
        match &self.scheme {
            Scheme::Ssaa { ss } => *ss,
            Scheme::Adaptive(a) => a.ss,
            Scheme::Rgss => 2,
            _ => 1,
        }
    }

    /// Levels the frame has (1 for every method but quad and tri).
    pub fn levels(&self) -> u32 {
        self.adaptive().map_or(1, |a| a.levels)
    }

    /// The threshold its curve sweeps: τ for quad and tri, the mask threshold for selective,
    /// None for the methods with no curve.
    pub fn threshold(&self) -> Option<f32> {
        match &self.scheme {
            Scheme::Adaptive(a) => Some(a.threshold),
            Scheme::Selective(s) => Some(s.mask_threshold),
            _ => None,
        }
    }

    /// The same settings at threshold `t` (τ, or selective's mask threshold); unchanged for the
    /// methods with no curve.
    pub fn with_threshold(&self, t: f32) -> SamplingSettings {
        let mut s = self.clone();
        match &mut s.scheme {
            Scheme::Adaptive(a) => a.threshold = t,
            Scheme::Selective(sel) => sel.mask_threshold = t,
            _ => {}
        }
        s
    }

    /// Where the levels' samples sit (the adaptive lattice; every other method has one level,
    /// on which centred and nested coincide).
    pub fn lattice(&self) -> Lattice {
        self.adaptive().map_or(Lattice::Nested, |a| a.lattice)
    }

    /// What the decision reads (colour where there is no decision).
    pub fn metric(&self) -> Metric {
        self.adaptive().map_or(Metric::Colour, |a| a.metric)
    }

    /// The hysteresis that applies (0 where there is no decision).
    pub fn effective_hysteresis(&self) -> f32 {
        if self.adaptive().is_some() {
            self.hysteresis
        } else {
            0.0
        }
    }

    /// The settings that decide which levels and buffers a frame needs (τ, rule, trace mode and
    /// thresholds change only what the passes do).
    pub fn shape(&self) -> Shape {
        let a = self.adaptive();
        let upscale = match &self.scheme {
            Scheme::Upscale(u) => Some(u),
            _ => None,
        };
        Shape {
            method: self.method(),
            ss: self.effective_ss(),
            levels: self.levels(),
            lattice: self.lattice(),
            strip_samples: self.strip_samples,
            scale_bits: upscale.map_or(0, |u| u.scale.to_bits()),
            upscaler: upscale.map(|u| u.upscaler),
            selective_samples: match &self.scheme {
                Scheme::Selective(s) => s.samples,
                _ => 0,
            },
            finest: a.map_or(Finest::Lattice, |a| a.finest),
            metric: self.metric(),
            temporal: self.temporal,
            hysteresis: self.effective_hysteresis() > 0.0,
        }
    }

    /// The values each parameter may take, and the combinations the types cannot rule out
    /// (the rotated grid's S, which methods reuse history).
    pub fn validate(&self) -> Result<()> {
        match &self.scheme {
            Scheme::Ssaa { ss } => validate_ss(*ss)?,
            Scheme::Adaptive(a) => validate_adaptive(a)?,
            Scheme::Upscale(u) => validate_upscale(u)?,
            Scheme::Selective(s) => validate_selective(s)?,
            Scheme::Classic | Scheme::Rgss | Scheme::Fxaa | Scheme::Checkerboard => {}
        }
        if let Some(f) = self.footprint.filter(|f| !(f.is_finite() && *f > 0.0)) {
            bail!("texture footprint {f} pixels: it must be a finite number > 0");
        }
        if self.temporal && !self.method().supports_temporal() {
            bail!(
                "reuse across frames (temporal) with {}: it is for classic, ssaa, rgss, quad and tri",
                self.method().name()
            );
        }
        if !(0.0..1.0).contains(&self.hysteresis) {
            bail!(
                "hysteresis {}: the share of τ a recently refined sample stays refined down to, from 0 (off) \
                 to below 1",
                self.hysteresis
            );
        }
        Ok(())
    }
}

fn validate_ss(ss: u32) -> Result<()> {
    if ss == 0 || !ss.is_power_of_two() || ss > 16 {
        bail!("supersampling factor S = {ss}: it must be a power of two from 1 to 16");
    }
    Ok(())
}

fn validate_adaptive(a: &Adaptive) -> Result<()> {
    validate_ss(a.ss)?;
    if a.threshold.is_nan() || a.threshold < 0.0 {
        bail!("threshold τ = {}: it must be a number >= 0 (0 traces every sample, inf none)", a.threshold);
    }
    if a.levels == 0 {
        bail!("0 levels: at least one level is needed");
    }
    if let Some(ss) = a.finest.ss().filter(|&ss| ss != a.ss) {
        bail!(
            "the {} finest pattern at S = {}: it lies on the {ss}×{ss} cells a pixel (S = {ss})",
            a.finest.name(),
            a.ss
        );
    }
    Ok(())
}

fn validate_upscale(u: &Upscale) -> Result<()> {
    if !(u.scale.is_finite() && (1.0..=8.0).contains(&u.scale)) {
        bail!("upscale factor {}: it must be from 1 to 8", u.scale);
    }
    if !(u.sharpness.is_finite() && (0.0..=2.0).contains(&u.sharpness)) {
        bail!("RCAS sharpness {}: it is in stops, from 0 (sharpest) to 2", u.sharpness);
    }
    Ok(())
}

fn validate_selective(s: &Selective) -> Result<()> {
    if ![4, 8, 16].contains(&s.samples) {
        bail!("{} selective samples a pixel: 4 (rotated grid), 8 or 16 (N-rooks)", s.samples);
    }
    if s.mask_threshold.is_nan() || s.mask_threshold < 0.0 {
        bail!("mask threshold {}: it must be a number >= 0 (0 flags every pixel, inf none)", s.mask_threshold);
    }
    Ok(())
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
