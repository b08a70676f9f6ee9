//! The flat form of the sampling settings: one value for every parameter of every method. It is
//! what the command line parses (each field is a flag), what the viewer's keys turn, and what
//! JSON writes (`settings.frame.sampling`); [`SamplingParams::settings`] checks it and builds
//! the typed [`SamplingSettings`], and `From<&SamplingSettings>` writes the typed form back with
//! the defaults in the parameters its method does not read. Its errors name the flags.

use super::scheme::{Adaptive, Grid, Scheme, Selective, Upscale};
use super::{Coverage, Finest, Lattice, Levels, Method, Metric, Rule, SamplingSettings, TraceMode, Upscaler};
use anyhow::{bail, Result};
use clap::builder::{PossibleValuesParser, TypedValueParser};

/// A clap parser for one of trisample's enums, from its list of values and their names: the
/// spelling on the command line is each enum's `name()`, and the enums themselves know nothing
/// of clap.
pub fn named<T: Copy + Send + Sync + 'static>(
    all: &'static [T],
    name: fn(T) -> &'static str,
) -> impl TypedValueParser<Value = T> {
    PossibleValuesParser::new(all.iter().map(|&v| name(v)))
        .map(move |s: String| *all.iter().find(|&&v| name(v) == s).expect("clap accepted only listed names"))
}

const A: Adaptive = Adaptive::DEFAULT;
const U: Upscale = Upscale::DEFAULT;
const SEL: Selective = Selective::DEFAULT;

/// How a frame is sampled (the fields serialize in this order: a JSON contract).
#[derive(clap::Args, Debug, Clone, PartialEq, serde::Serialize)]
pub struct SamplingParams {
    /// Sampling method.
    #[arg(long, value_parser = named(&Method::ALL, Method::name), default_value = Method::Classic.name())]
    pub method: Method,
    /// Supersampling factor S (power of two): the finest level has (W·S)×(H·S) samples.
    #[arg(long, default_value_t = A.ss)]
    pub ss: u32,
    /// L: levels of quad / tri (level 0 traced in full; the coarsest grid may be 1x1), or auto:
    /// level 0 two pixels apart at the frame's S, at least 3 levels — 3 at S = 1 and 2, 4 at
    /// S = 4 (measured on the suite: docs/performance/quality.md).
    #[arg(long, value_name = "L", value_parser = Levels::parse, default_value = "auto")]
    pub levels: Levels,
    /// τ: refine where the contrast d >= τ (0 traces everything, inf nothing after level 0).
    #[arg(long, default_value_t = A.threshold, allow_negative_numbers = true)]
    pub threshold: f32,
    /// Which coarse samples decide whether a fine sample is traced.
    #[arg(long, value_parser = named(&Rule::ALL, Rule::name), default_value = A.rule.name())]
    pub rule: Rule,
    /// Pixel-centred levels, or nested ones whose coarse rays are reused.
    #[arg(long, value_parser = named(&Lattice::ALL, Lattice::name), default_value = A.lattice.name())]
    pub lattice: Lattice,
    /// How refined levels find the samples to trace (compacted list + indirect dispatch, or a
    /// thread per sample checking its flag).
    #[arg(long, value_parser = named(&TraceMode::ALL, TraceMode::name), default_value = TraceMode::List.name())]
    pub trace_mode: TraceMode,
    /// A sub-pixel shift of every sample in screen pixels (not a flag: the reference sets it).
    #[arg(skip)]
    pub offset: [f32; 2],
    /// Every sample's texture footprint in pixels, where not its own spacing (not a flag: the
    /// reference sets it).
    #[arg(skip)]
    #[serde(skip_serializing_if = "Option::is_none")]
    pub footprint: Option<f32>,
    /// Finest-level samples held in memory at once (the finest level is refined, traced and
    /// resolved in strips of whole screen rows); 0: one screen's worth, W·H.
    #[arg(long, default_value_t = 0)]
    pub strip_samples: u64,
    /// upscale: screen pixels per traced pixel along each axis (1 to 8; 1 is classic).
    #[arg(long, default_value_t = U.scale)]
    pub scale: f32,
    /// upscale: bilinear, or edge (EASU edge-adaptive upsampling + RCAS sharpening).
    #[arg(long, value_parser = named(&Upscaler::ALL, Upscaler::name), default_value = U.upscaler.name())]
    pub upscaler: Upscaler,
    /// upscale --upscaler edge: RCAS sharpening in stops, 0 (sharpest) to 2.
    #[arg(long, default_value_t = U.sharpness)]
    pub sharpness: f32,
    /// selective: supersamples of each flagged pixel (4: rotated grid; 8 or 16: N-rooks).
    #[arg(long, default_value_t = SEL.samples)]
    pub selective_samples: u32,
    /// selective: supersample the pixels whose contrast over their 8 neighbours is at least this
    /// (0 all, inf none).
    #[arg(long, default_value_t = SEL.mask_threshold, allow_negative_numbers = true)]
    pub mask_threshold: f32,
    /// quad, tri: the finest level's pattern — the lattice, the rotated grid (rgss; --ss 2),
    /// N-rooks 16 (nrooks16; --ss 4) or N-rooks 8 (nrooks8; --ss 4, in half the cells). Default: rgss for quad and tri at --ss 2 (measured best), lattice
    /// otherwise.
    #[arg(long, value_parser = named(&Finest::ALL, Finest::name))]
    pub finest: Option<Finest>,
    /// quad, tri: what decides refinement — colour contrast, geometric edges (object, normal,
    /// depth), both, or colour contrast with texture detail (texture: the measured best).
    #[arg(long, value_parser = named(&Metric::ALL, Metric::name), default_value = A.metric.name())]
    pub metric: Metric,
    /// quad, tri: coverage for thin features — off, or thin (after each decision, every projected
    /// triangle narrower than the level's spacing flags the samples within one spacing of it).
    /// Default: thin for quad and tri (measured to pay), off otherwise.
    #[arg(long, value_parser = named(&Coverage::ALL, Coverage::name))]
    pub coverage: Option<Coverage>,
    /// Reuse across frames: jittered lattices while the camera holds still, the previous frames
    /// reprojected by each pixel's first-hit depth and blended in where they saw the same surface
    /// (classic, ssaa, rgss, quad, tri).
    #[arg(long)]
    pub temporal: bool,
    /// quad, tri: a temporally stable decision — a sample near one flagged on the frame before
    /// stays flagged down to this share of τ (0: off; below 1).
    #[arg(long, default_value_t = 0.0)]
    pub hysteresis: f32,
}

impl Default for SamplingParams {
    fn default() -> Self {
        SamplingParams::from(&SamplingSettings::default())
    }
}

impl From<&SamplingSettings> for SamplingParams {
    /// The typed settings written flat: the parameters its method does not read take their
    /// defaults.
    fn from(s: &SamplingSettings) -> Self {
        let a = s.adaptive().copied().unwrap_or(A);
        let (u, sel) = match s.scheme {
            Scheme::Upscale(u) => (u, SEL),
            Scheme::Selective(sel) => (U, sel),
            _ => (U, SEL),
        };
        let ss = match s.scheme {
            Scheme::Ssaa { ss } => ss,
            _ => a.ss,
        };
        SamplingParams {
            method: s.method(),
            ss,
            levels: Levels::Given(a.levels),
            threshold: a.threshold,
            rule: a.rule,
            lattice: a.lattice,
            trace_mode: s.trace_mode,
            offset: s.offset,
            footprint: s.footprint,
            strip_samples: s.strip_samples,
            scale: u.scale,
            upscaler: u.upscaler,
            sharpness: u.sharpness,
            selective_samples: sel.samples,
            mask_threshold: sel.mask_threshold,
            // The default pattern stays implicit, so the flat form of a method switched by hand
            // (`method: Classic, ..from(tri)`) carries no pattern its new method refuses.
            finest: s.adaptive().map(|a| a.finest).filter(|&f| f != Finest::default_for(s.method(), ss)),
            metric: a.metric,
            coverage: s.adaptive().map(|a| a.coverage).filter(|&c| c != Coverage::default_for(s.method())),
            temporal: s.temporal,
            hysteresis: s.hysteresis,
        }
    }
}

impl SamplingParams {
    /// The finest pattern: the one given, else rgss for quad and tri at S = 2 (measured best) and the
    /// lattice otherwise.
    pub fn finest(&self) -> Finest {
        self.finest.unwrap_or_else(|| Finest::default_for(self.method, self.ss))
    }

    /// The paper's plain adaptive configuration whatever the CLI's defaults: the lattice finest
    /// level, colour contrast, no coverage and the support rule (what frame-cost.md's perf figures
    /// measure).
    pub fn plain(self) -> SamplingParams {
        SamplingParams {
            finest: Some(Finest::Lattice),
            metric: Metric::Colour,
            coverage: Some(Coverage::Off),
            rule: Rule::Support,
            ..self
        }
    }

    /// These parameters for a `width`×`height` frame: auto's L no more than the frame's levels
    /// can shrink to (a tiny frame at a large S), so the default never fails where a number
    /// given would be refused.
    pub fn fit_levels(self, width: u32, height: u32) -> SamplingParams {
        if self.levels != Levels::Auto || width == 0 || height == 0 {
            return self;
        }
        let levels = self.levels.for_frame(self.ss, width, height, self.method == Method::Tri);
        SamplingParams { levels: Levels::Given(levels), ..self }
    }

    /// Coverage for thin features: the mode given, else thin for quad and tri and off otherwise.
    pub fn coverage(&self) -> Coverage {
        self.coverage.unwrap_or_else(|| Coverage::default_for(self.method))
    }

    /// The typed settings, after every flag's value is checked (each flag is checked whatever the
    /// method, so a mistyped value never passes silently) and the flags that belong to other
    /// methods are refused.
    pub fn settings(&self) -> Result<SamplingSettings> {
        self.check_values()?;
        self.check_combinations()?;
        let scheme = match self.method {
            Method::Classic => Scheme::Classic,
            Method::Ssaa => Scheme::Ssaa { ss: self.ss },
            Method::Rgss => Scheme::Rgss,
            Method::Fxaa => Scheme::Fxaa,
            Method::Checkerboard => Scheme::Checkerboard,
            Method::Upscale => {
                Scheme::Upscale(Upscale { scale: self.scale, upscaler: self.upscaler, sharpness: self.sharpness })
            }
            Method::Selective => {
                Scheme::Selective(Selective { samples: self.selective_samples, mask_threshold: self.mask_threshold })
            }
            Method::Quad => Scheme::Adaptive(self.adaptive(Grid::Quad)),
            Method::Tri => Scheme::Adaptive(self.adaptive(Grid::Tri)),
        };
        let s = SamplingSettings {
            scheme,
            temporal: self.temporal,
            hysteresis: self.hysteresis,
            trace_mode: self.trace_mode,
            offset: self.offset,
            footprint: self.footprint,
            strip_samples: self.strip_samples,
        };
        s.validate()?;
        Ok(s)
    }

    fn adaptive(&self, grid: Grid) -> Adaptive {
        Adaptive {
            grid,
            ss: self.ss,
            levels: self.levels.at(self.ss),
            threshold: self.threshold,
            rule: self.rule,
            lattice: self.lattice,
            finest: self.finest(),
            metric: self.metric,
            coverage: self.coverage(),
        }
    }

    fn check_values(&self) -> Result<()> {
        if self.ss == 0 || !self.ss.is_power_of_two() || self.ss > 16 {
            bail!("--ss {}: the supersampling factor must be a power of two from 1 to 16", self.ss);
        }
        if self.threshold.is_nan() || self.threshold < 0.0 {
            bail!("--threshold {}: τ must be a number >= 0 (0 traces every sample, inf none)", self.threshold);
        }
        if self.levels == Levels::Given(0) {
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

    fn check_combinations(&self) -> Result<()> {
        let finest = self.finest();
        if let Some(ss) = finest.ss().filter(|&ss| ss != self.ss || !self.method.is_adaptive()) {
            bail!(
                "--finest {} with --method {} --ss {}: the pattern lies on the {ss}×{ss} cells a pixel of the \
                 adaptive methods' finest level (--method quad or tri --ss {ss})",
                finest.name(),
                self.method.name(),
                self.ss
            );
        }
        if self.coverage == Some(Coverage::Thin) && !self.method.is_adaptive() {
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
        Ok(())
    }
}
