//! The paper's method (docs/ALGORITHM.md §1–2): sampling methods, the level geometry of the
//! multi-resolution lattices, and (on the host) the contrast metric and tri neighbour indexing.
//! The GPU passes live in shaders/; this module says what they compute, free of Vulkan.

pub mod bits;
pub mod geometry;
pub mod lattice;
pub mod levels;
pub mod memory;
pub mod names;
pub mod pack;
pub mod params;
pub mod plan;
pub mod sample_map;
pub mod scheme;

pub use levels::{plan_levels, Level, Pattern};
pub use memory::level_bytes;
pub use params::SamplingParams;
pub use plan::{checkerboard_samples, plan_frame, CountedLevel, FramePlan, Post, Rows, Step};
pub use scheme::{Adaptive, Grid, SamplingSettings, Scheme, Selective, Shape, Upscale};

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

    pub const fn name(self) -> &'static str {
        match self {
            Upscaler::Bilinear => "bilinear",
            Upscaler::Edge => "edge",
        }
    }
}

/// When a fine sample is traced rather than interpolated (docs/ALGORITHM.md §2, §6).
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Rule {
    /// Its parent (the nearest coarse sample, the largest interpolation weight) is flagged.
    Parent,
    /// Any coarse sample of its interpolation support is flagged.
    Support,
    /// As `Support`, but a sample whose support's colours agree (their range plus the support's
    /// largest texture detail under τ) is interpolated even so, unless every sample of its support
    /// is flagged or a flag that no colour contrast set reaches it (coverage, lost history, a
    /// geometric edge, texture detail): only the cells an edge crosses are traced, not every cell
    /// beside a flagged sample.
    Straddle,
}

/// Where each level's samples sit (docs/ALGORITHM.md §6).
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Lattice {
    /// Each level's samples at its own cell centres: no coarse ray is reused.
    Centred,
    /// Each coarse sample is also a fine sample: its ray is reused.
    Nested,
}

/// The finest level's pattern, for quad and tri: the lattice of the coarser levels; the rotated
/// grid (RGSS, the 4× MSAA positions; S = 2), whose four samples a pixel see the near horizontal
/// and vertical edges a square grid aliases; or N-rooks 16 (S = 4), selective supersampling's 16
/// positions a pixel, one in every row and column of its 16×16 grid and one in each of its 4×4
/// cells. Coarser levels keep the grid's lattice; nested ones move onto each pixel's first
/// sample of the pattern, so coarse rays are still reused where they land on it (every
/// rotated-grid coarse sample of quad; under N-rooks half the next-coarser level's on quad, a
/// quarter on tri).
/// N-rooks 8 (S = 4) is selective's 8 positions a pixel, one in each of 8 of its 4×4 cells: the
/// other 8 cells hold none, are never traced and never resolved, so a refined pixel costs 8
/// rays where N-rooks 16 costs 16.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Finest {
    Lattice,
    Rgss,
    #[serde(rename = "nrooks16")]
    NRooks16,
    #[serde(rename = "nrooks8")]
    NRooks8,
}

impl Finest {
    pub const ALL: [Finest; 4] = [Finest::Lattice, Finest::Rgss, Finest::NRooks16, Finest::NRooks8];

    /// The CLI's default: the rotated grid at S = 2, for both grids — at rgss's quality quad's
    /// best pattern on two suite scenes and never far behind, where N-rooks 16 (best on two) costs
    /// 3.7× rgss's rays on the stripes, and ahead of the offset-row lattice for tri on four
    /// scenes of five (docs/performance/quality.md, 2026-12-24) — and the lattice otherwise.
    pub fn default_for(method: Method, ss: u32) -> Finest {
        if method.is_adaptive() && ss == 2 {
            Finest::Rgss
        } else {
            Finest::Lattice
        }
    }

    pub const fn name(self) -> &'static str {
        match self {
            Finest::Lattice => "lattice",
            Finest::Rgss => "rgss",
            Finest::NRooks16 => "nrooks16",
            Finest::NRooks8 => "nrooks8",
        }
    }

    /// The finest level's pattern where it is not the lattice's, and the S it holds.
    pub const fn pattern(self) -> Option<(Pattern, u32)> {
        match self {
            Finest::Lattice => None,
            Finest::Rgss => Some((Pattern::Rgss, 2)),
            Finest::NRooks16 => Some((Pattern::NRooks16, 4)),
            Finest::NRooks8 => Some((Pattern::NRooks8, 4)),
        }
    }

    /// The S this pattern needs, if it needs one.
    pub fn ss(self) -> Option<u32> {
        self.pattern().map(|(_, ss)| ss)
    }
}

/// L of quad and tri as given: a number, or auto — level 0 [`levels::AUTO_LEVEL0_SPACING`]
/// pixels apart at the frame's S, at least [`levels::AUTO_MIN_LEVELS`] levels
/// ([`levels::auto_levels`]). JSON writes the number a frame used.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Levels {
    Auto,
    Given(u32),
}

impl Levels {
    /// The flag's spelling: `auto` or a whole number (0 is refused with the other values).
    pub fn parse(s: &str) -> Result<Levels, String> {
        if s == "auto" {
            return Ok(Levels::Auto);
        }
        s.parse().map(Levels::Given).map_err(|_| format!("{s:?}: a number of levels, or auto"))
    }

    /// L at S = `ss`.
    pub fn at(self, ss: u32) -> u32 {
        match self {
            Levels::Auto => levels::auto_levels(ss),
            Levels::Given(n) => n,
        }
    }

    /// L at S = `ss` for a `width`×`height` frame on the tri grid or not: auto no more than the
    /// frame's levels can shrink to (a tiny frame at a large S), a number as given.
    pub fn for_frame(self, ss: u32, width: u32, height: u32, tri: bool) -> u32 {
        match self {
            Levels::Auto => levels::auto_levels(ss).min(levels::max_levels(width, height, ss.max(1), tri)),
            Levels::Given(n) => n,
        }
    }
}

impl From<u32> for Levels {
    fn from(n: u32) -> Levels {
        Levels::Given(n)
    }
}

impl serde::Serialize for Levels {
    fn serialize<S: serde::Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        match self {
            Levels::Auto => s.serialize_str("auto"),
            Levels::Given(n) => s.serialize_u32(*n),
        }
    }
}

/// What the decision pass reads (docs/ALGORITHM.md §2 allows hit data in the metric): the
/// colour contrast alone; geometric edges alone (another object or material, a normal more than
/// 25° off, a depth step: `oracles/geometry.rs`), each counting as contrast 1; or both; or the
/// colour contrast with texture detail: a traced sample whose display colour moves by d when its
/// base-colour texture is taken at the level's spacing rather than the finest level's has
/// contrast at least d, since the level's interpolation cannot reproduce detail between the two
/// scales however alike its neighbours look (docs/ALGORITHM.md, "Texture detail").
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Metric {
    Colour,
    Geometry,
    Both,
    Texture,
}

impl Metric {
    pub const ALL: [Metric; 4] = [Metric::Colour, Metric::Geometry, Metric::Both, Metric::Texture];

    pub const fn name(self) -> &'static str {
        match self {
            Metric::Colour => "colour",
            Metric::Geometry => "geometry",
            Metric::Both => "both",
            Metric::Texture => "texture",
        }
    }

    /// Levels a finer one is decided from keep their first hits.
    pub fn uses_geometry(self) -> bool {
        matches!(self, Metric::Geometry | Metric::Both)
    }

    /// Traced samples of the levels a finer one is decided from carry their texture detail.
    pub fn uses_texture_detail(self) -> bool {
        self == Metric::Texture
    }
}

/// Coverage for thin features : a feature thinner than a level's spacing can
/// fall between its samples, so no decision ever sees it. `Thin` adds, after each decision, a
/// pass over the scene's triangles that flags the samples within one spacing of every projected
/// sliver (a triangle narrower than the spacing: shaders/cover.comp), so their finer samples are
/// traced.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Coverage {
    Off,
    Thin,
}

impl Coverage {
    pub const ALL: [Coverage; 2] = [Coverage::Off, Coverage::Thin];

    /// The CLI's default: thin for quad and tri, off otherwise. On the suite (256², quad and tri
    /// rgss, L = 3) it turns the thin features from never reaching rgss's quality (FLIP 1.7×
    /// rgss's at τ 0.005) into a tie with it, within the reference's floor, at 42–43 % of rgss's rays, removes a 0.1–0.5 dB PSNR
    /// loss on the checker and the highlights, and changes nothing on the Cornell box and the
    /// stripes, for 2–6 % of rgss's rays at equal τ; on a dense real mesh (DamagedHelmet) the same
    /// quality costs about 5 % more rays (docs/performance/quality.md, "Defaults: coverage for
    /// thin features on, tri on the rotated grid").
    pub fn default_for(method: Method) -> Coverage {
        if method.is_adaptive() {
            Coverage::Thin
        } else {
            Coverage::Off
        }
    }

    pub const fn name(self) -> &'static str {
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

    pub const fn name(self) -> &'static str {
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
    pub const ALL: [Rule; 3] = [Rule::Parent, Rule::Support, Rule::Straddle];

    pub const fn name(self) -> &'static str {
        match self {
            Rule::Parent => "parent",
            Rule::Support => "support",
            Rule::Straddle => "straddle",
        }
    }
}

impl Lattice {
    pub const ALL: [Lattice; 2] = [Lattice::Centred, Lattice::Nested];

    pub const fn name(self) -> &'static str {
        match self {
            Lattice::Centred => "centred",
            Lattice::Nested => "nested",
        }
    }
}

impl TraceMode {
    pub const ALL: [TraceMode; 2] = [TraceMode::List, TraceMode::Flags];

    pub const fn name(self) -> &'static str {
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
