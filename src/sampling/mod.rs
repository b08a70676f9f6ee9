//! The paper's method (ALGORITHM.md §1–2): sampling methods, the level geometry of the
//! multi-resolution lattices, and (on the host) the contrast metric and tri neighbour indexing.
//! The GPU passes live in shaders/; this module says what they compute, free of Vulkan.

pub mod bits;
pub mod host;
pub mod lattice;
pub mod levels;
pub mod memory;
pub mod pack;
pub mod plan;
pub mod sample_map;

pub use levels::{plan_levels, Level, Pattern};
pub use memory::level_bytes;
pub use plan::{plan_frame, FramePlan, Rows, Step};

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

impl Method {
    pub const ALL: [Method; 5] = [Method::Classic, Method::Ssaa, Method::Quad, Method::Tri, Method::Rgss];

    pub fn name(self) -> &'static str {
        match self {
            Method::Classic => "classic",
            Method::Ssaa => "ssaa",
            Method::Quad => "quad",
            Method::Tri => "tri",
            Method::Rgss => "rgss",
        }
    }

    pub fn is_adaptive(self) -> bool {
        matches!(self, Method::Quad | Method::Tri)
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
        }
    }
}

impl SamplingSettings {
    /// The factor the finest level really uses (classic is always 1).
    pub fn effective_ss(&self) -> u32 {
        match self.method {
            Method::Classic => 1,
            Method::Rgss => 2,
            _ => self.ss,
        }
    }

    /// The settings that decide which levels and buffers a frame needs (τ, rule and trace mode
    /// change only what the passes do).
    pub fn shape(&self) -> (Method, u32, u32, Lattice, u64) {
        let levels = if self.method.is_adaptive() { self.levels } else { 1 };
        (self.method, self.effective_ss(), levels, self.lattice, self.strip_samples)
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
        Ok(())
    }
}
