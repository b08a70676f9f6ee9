//! The lattices of docs/ALGORITHM.md §2 on the host: neighbour pairs of the quad and tri grids, the
//! contrast metric, and the interpolation support (and parent) of a fine sample in the coarser
//! level. shaders/lattice.glsl is the GPU twin, written to the same formulas in the same order;
//! tests compare them on random textures.

use super::levels::{nrooks16_sample, nrooks8_sample, Level, Pattern, RGSS_OFFSETS};

/// A sample index (i, j) in a level; i along the row.
pub type Ij = (i32, i32);

/// The opposite neighbour pairs of sample (i, j): quad (W,E), (N,S), (NW,SE), (NE,SW); tri
/// (W,E), (NW,SE), (NE,SW) with the offset-row indexing of §2 (odd rows shifted right).
pub fn neighbour_pairs(tri: bool, i: i32, j: i32) -> Vec<(Ij, Ij)> {
    if !tri {
        return vec![
            ((i - 1, j), (i + 1, j)),
            ((i, j - 1), (i, j + 1)),
            ((i - 1, j - 1), (i + 1, j + 1)),
            ((i + 1, j - 1), (i - 1, j + 1)),
        ];
    }
    // Even rows: NW (i−1, j−1), NE (i, j−1), SW (i−1, j+1), SE (i, j+1); odd rows one to the right.
    let o = j & 1;
    let nw = (i - 1 + o, j - 1);
    let ne = (i + o, j - 1);
    let sw = (i - 1 + o, j + 1);
    let se = (i + o, j + 1);
    vec![((i - 1, j), (i + 1, j)), (nw, se), (ne, sw)]
}

fn inside((i, j): Ij, w: u32, h: u32) -> bool {
    i >= 0 && j >= 0 && (i as u32) < w && (j as u32) < h
}

/// d(c) = (1/P)·Σ_pairs ‖f(c) − (f(a)+f(b))/2‖₁ over the pairs with at least one sample in the
/// level, a missing one standing in as c itself (so a border sample still sees an edge to its one
/// neighbour across it, at half weight: docs/ALGORITHM.md §2 used only complete pairs, which left the
/// pair perpendicular to the border blind); 0 when no pair has a sample. `f` is the feature
/// vector of every sample, row-major.
pub fn contrast(tri: bool, f: &[[f32; 3]], w: u32, h: u32, i: i32, j: i32) -> f32 {
    let at = |(x, y): Ij| f[(y as u32 * w + x as u32) as usize];
    let c = at((i, j));
    let or_c = |p: Ij| if inside(p, w, h) { at(p) } else { c };
    let mut sum = 0.0f32;
    let mut pairs = 0u32;
    for (a, b) in neighbour_pairs(tri, i, j) {
        if !(inside(a, w, h) || inside(b, w, h)) {
            continue;
        }
        let (fa, fb) = (or_c(a), or_c(b));
        let mut l1 = 0.0f32;
        for k in 0..3 {
            l1 += (c[k] - 0.5 * (fa[k] + fb[k])).abs();
        }
        sum += l1;
        pairs += 1;
    }
    if pairs == 0 {
        0.0
    } else {
        sum / pairs as f32
    }
}

/// Where a fine sample takes its interpolated value from in the coarser level.
#[derive(Clone, Debug, PartialEq)]
pub struct Support {
    /// (clamped coarse sample, weight); weights sum to 1. Quad: 4 bilinear taps; tri: the 3
    /// corners of the coarse triangle that holds the sample.
    pub taps: Vec<(Ij, f32)>,
    /// The tap of largest weight, the first listed on ties: the sample's parent.
    pub parent: Ij,
}

impl Support {
    /// The taps that really contribute (weight > 0): the support of the `support` rule.
    pub fn contributing(&self) -> impl Iterator<Item = Ij> + '_ {
        self.taps.iter().filter(|(_, w)| *w > 0.0).map(|(ij, _)| *ij)
    }
}

/// Supersample k of n of a pixel as an offset from its centre (lattice.glsl
/// `supersample_offset`, selective supersampling's patterns): the rotated grid at n = 4, else the
/// N-rooks rank-1 lattice ((k + ½)/n, ((g·k mod n) + ½)/n) − ½ with g = 3 (n = 8), 5 (n = 16).
pub fn supersample_offset(k: u32, n: u32) -> [f32; 2] {
    if n == 4 {
        return RGSS_OFFSETS[k as usize].map(|o| o / 16.0);
    }
    let g = if n == 8 { 3 } else { 5 };
    [(k as f32 + 0.5) / n as f32 - 0.5, (((g * k) % n) as f32 + 0.5) / n as f32 - 0.5]
}

/// Screen position of sample (i, j) of a level.
pub fn position(level: &Level, i: i32, j: i32) -> [f32; 2] {
    if level.pattern == Pattern::Rgss {
        // As camera.glsl sums it: origin + pixel centre + offset.
        let o = RGSS_OFFSETS[((i & 1) + 2 * (j & 1)) as usize];
        let centre = [(i >> 1) as f32 + 0.5, (j >> 1) as f32 + 0.5];
        return [level.origin[0] + centre[0] + o[0] / 16.0, level.origin[1] + centre[1] + o[1] / 16.0];
    }
    if level.pattern == Pattern::NRooks16 {
        let o = supersample_offset(nrooks16_sample((i & 3) as u32, (j & 3) as u32), 16);
        let centre = [(i >> 2) as f32 + 0.5, (j >> 2) as f32 + 0.5];
        return [level.origin[0] + centre[0] + o[0], level.origin[1] + centre[1] + o[1]];
    }
    if let Some(k) = nrooks8_at(level, i, j) {
        let o = supersample_offset(k, 8);
        let centre = [(i >> 2) as f32 + 0.5, (j >> 2) as f32 + 0.5];
        return [level.origin[0] + centre[0] + o[0], level.origin[1] + centre[1] + o[1]];
    }
    // (A cell of an N-rooks 8 pixel that holds no sample keeps its cell centre: it is neither
    // traced nor resolved.)
    let shift = if level.is_tri() && (j & 1) == 1 { 0.5 } else { 0.0 };
    [level.origin[0] + (i as f32 + 0.5 + shift) * level.spacing, level.origin[1] + (j as f32 + 0.5) * level.spacing]
}

/// The N-rooks 8 sample at (i, j) of an N-rooks 8 level, if its cell holds one.
fn nrooks8_at(level: &Level, i: i32, j: i32) -> Option<u32> {
    (level.pattern == Pattern::NRooks8).then(|| nrooks8_sample((i & 3) as u32, (j & 3) as u32))?
}

/// The fine sample's position in the coarse level's index space, where coarse sample (I, J)
/// sits at (I + ½·(J mod 2)·tri, J).
pub fn coarse_coords(fine: &Level, coarse: &Level, i: i32, j: i32) -> [f32; 2] {
    let p = position(fine, i, j);
    [(p[0] - coarse.origin[0]) / coarse.spacing - 0.5, (p[1] - coarse.origin[1]) / coarse.spacing - 0.5]
}

fn clamp_ij((i, j): Ij, level: &Level) -> Ij {
    (i.clamp(0, level.width as i32 - 1), j.clamp(0, level.height as i32 - 1))
}

fn with_parent(taps: Vec<(Ij, f32)>) -> Support {
    let mut best = 0;
    for (k, t) in taps.iter().enumerate() {
        if t.1 > taps[best].1 {
            best = k;
        }
    }
    Support { parent: taps[best].0, taps }
}

/// The interpolation support of fine sample (i, j): bilinear for quad, barycentric in the
/// coarse triangle for tri; indices outside the coarse level clamp to its edge.
pub fn support(fine: &Level, coarse: &Level, i: i32, j: i32) -> Support {
    let [s, v] = coarse_coords(fine, coarse, i, j);
    let j0 = v.floor();
    let t = v - j0;
    let j0 = j0 as i32;
    let taps = if !coarse.is_tri() {
        let i0 = s.floor();
        let f = s - i0;
        let i0 = i0 as i32;
        vec![
            ((i0, j0), (1.0 - f) * (1.0 - t)),
            ((i0 + 1, j0), f * (1.0 - t)),
            ((i0, j0 + 1), (1.0 - f) * t),
            ((i0 + 1, j0 + 1), f * t),
        ]
    } else if j0 < 0 || j0 + 1 >= coarse.height as i32 {
        tri_row_taps(coarse, s, v)
    } else {
        tri_taps(s, j0, t)
    };
    with_parent(taps.into_iter().map(|(ij, w)| (clamp_ij(ij, coarse), w)).collect())
}

/// A tri sample whose coarse triangle would need a row outside the level: linear along the
/// nearest row of the level, at the sample's own x in that row's index space (that row's samples
/// sit half a spacing from the missing row's: clamping the missing row's index onto it, as a
/// square grid may, would put the tap h/2 off).
pub fn tri_row_taps(coarse: &Level, s: f32, v: f32) -> Vec<(Ij, f32)> {
    let row = ((v + 0.5).floor() as i32).clamp(0, coarse.height as i32 - 1);
    let x = s - 0.5 * (row & 1) as f32;
    let i0 = x.floor();
    let f = x - i0;
    let i0 = i0 as i32;
    vec![((i0, row), 1.0 - f), ((i0 + 1, row), f), ((i0, row), 0.0)]
}

/// Barycentric taps of the point (s, j0 + t) in the offset-row lattice: rows j0 (A) and j0+1 (B).
fn tri_taps(s: f32, j0: i32, t: f32) -> Vec<(Ij, f32)> {
    let o0 = 0.5 * (j0 & 1) as f32;
    let xa = s - o0;
    let a0 = xa.floor();
    let fa = xa - a0;
    let a0 = a0 as i32;
    let j1 = j0 + 1;
    // The B-row vertex half-way between A0 and A1.
    let bm = if (j0 & 1) == 0 { a0 } else { a0 + 1 };
    if fa < 0.5 * t {
        vec![((a0, j0), 1.0 - t), ((bm - 1, j1), 0.5 * t - fa), ((bm, j1), 0.5 * t + fa)]
    } else if fa > 1.0 - 0.5 * t {
        let g = fa - 1.0;
        vec![((a0 + 1, j0), 1.0 - t), ((bm, j1), 0.5 * t - g), ((bm + 1, j1), 0.5 * t + g)]
    } else {
        vec![((a0, j0), 1.0 - fa - 0.5 * t), ((a0 + 1, j0), fa - 0.5 * t), ((bm, j1), t)]
    }
}

/// Classes of fine samples whose supports are alike: sample (i, j) is class (i mod 4) + 4·(j mod 4).
/// common.glsl's `SUPPORT_CLASSES` (generated into `crate::layout`), as a length.
pub const SUPPORT_CLASSES: usize = crate::layout::SUPPORT_CLASSES as usize;

/// The support of every fine sample of one class, relative to the sample's base coarse sample
/// (i >> 1, j >> 1): levels are a factor 2 apart and every sample position is dyadic, so the
/// geometry of `support` repeats with period 4 along rows and across them (the tri lattice
/// alternates its row shift every coarse row, two fine rows; the finest patterns repeat every
/// pixel, 2 or 4 fine samples). The refinement pass reads this
/// table instead of redoing the float geometry for each sample (shaders/refine.comp).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SupportClass {
    /// Offsets of the four taps from the base (tri uses three; its fourth repeats the first
    /// with weight 0).
    pub taps: [Ij; 4],
    pub weights: [f32; 4],
    /// The tap of largest weight, the first on ties.
    pub parent: usize,
    /// Nested lattice: the offset of the coarse sample at the very position, if any.
    pub coincident: Option<Ij>,
    /// Tri: the two taps (and weights) of `tri_row_taps`, taken when a tap of the triangle lies
    /// on a row outside the level (the first and last rows of a centred lattice).
    pub row_taps: [Ij; 2],
    pub row_weights: [f32; 2],
    /// The fine level's pattern holds no sample in this class (a cell of an N-rooks 8 pixel
    /// without one, `Level::holds`): never traced.
    pub empty: bool,
}

/// The class of fine sample (i, j).
pub fn support_class(i: i32, j: i32) -> usize {
    ((i & 3) | ((j & 3) << 2)) as usize
}

/// The support table of `fine` refined from `coarse`, derived from `support` and `coincident`
/// at one sample of each class far from the borders, on copies of the levels that keep only the
/// difference of their origins (a sub-pixel offset shared by both levels cancels exactly: the
/// offsets trisample uses are dyadic). `table_matches_the_float_geometry` checks it against
/// `support` at every sample, border and parity.
pub fn support_table(fine: &Level, coarse: &Level) -> [SupportClass; SUPPORT_CLASSES] {
    let big = 1 << 12;
    let c = Level { origin: [0.0, 0.0], width: big, height: big, ..*coarse };
    let d = [fine.origin[0] - coarse.origin[0], fine.origin[1] - coarse.origin[1]];
    let f = Level { origin: d, width: 2 * big, height: 2 * big, ..*fine };
    std::array::from_fn(|k| {
        let (i, j) = (64 + (k as i32 & 3), 64 + (k as i32 >> 2));
        let base = (i >> 1, j >> 1);
        let rel = |(ti, tj): Ij| (ti - base.0, tj - base.1);
        let s = support(&f, &c, i, j);
        let mut taps = [rel(s.taps[0].0); 4];
        let mut weights = [0.0; 4];
        for (n, (tap, w)) in s.taps.iter().enumerate() {
            taps[n] = rel(*tap);
            weights[n] = *w;
        }
        let parent = s.taps.iter().position(|(tap, _)| *tap == s.parent).expect("the parent is a tap");
        let [cs, cv] = coarse_coords(&f, &c, i, j);
        let row = tri_row_taps(&c, cs, cv);
        SupportClass {
            taps,
            weights,
            parent,
            coincident: coincident(&f, &c, i, j).map(rel),
            row_taps: [rel(row[0].0), rel(row[1].0)],
            row_weights: [row[0].1, row[1].1],
            empty: !f.holds(i, j),
        }
    })
}

/// The largest |offset| from its base of any tap a table's classes name (taps, row taps,
/// coincident sample): how far a fine sample's support reaches into the coarse level.
pub fn reach(table: &[SupportClass; SUPPORT_CLASSES]) -> i32 {
    let far = |(di, dj): Ij| di.abs().max(dj.abs());
    table.iter().flat_map(|c| c.taps.iter().chain(&c.row_taps).chain(&c.coincident).map(|&o| far(o))).max().unwrap_or(0)
}

/// The coarse samples [lo, hi] (inclusive, clamped to the level) that the supports of the 8×8
/// block of fine samples from `p0` can read: what the refinement of a lazy finest level checks
/// for flags before it skips the block (refine.comp `block_flagged`).
pub fn block_footprint(p0: Ij, reach: i32, coarse: &Level) -> (Ij, Ij) {
    let last = (coarse.width as i32 - 1, coarse.height as i32 - 1);
    let c = |v: i32, l: i32| v.clamp(0, l);
    let lo = (c((p0.0 >> 1) - reach, last.0), c((p0.1 >> 1) - reach, last.1));
    let hi = (c(((p0.0 + 7) >> 1) + reach, last.0), c(((p0.1 + 7) >> 1) + reach, last.1));
    (lo, hi)
}

/// The support of fine sample (i, j) from a table (taps clamped to the coarse level; a tri
/// sample whose triangle leaves the level's rows takes `tri_row_taps`): what the refinement pass
/// computes.
pub fn support_from_table(table: &[SupportClass; SUPPORT_CLASSES], coarse: &Level, i: i32, j: i32) -> Support {
    let class = &table[support_class(i, j)];
    let base = (i >> 1, j >> 1);
    let row_out = |k: usize| {
        let r = base.1 + class.taps[k].1;
        r < 0 || r >= coarse.height as i32
    };
    let at = |(di, dj): Ij| clamp_ij((base.0 + di, base.1 + dj), coarse);
    if coarse.is_tri() && (0..4).any(row_out) {
        let [a, b] = class.row_taps.map(at);
        let [wa, wb] = class.row_weights;
        let parent = if wb > wa { b } else { a };
        return Support { taps: vec![(a, wa), (b, wb), (a, 0.0), (a, 0.0)], parent };
    }
    let taps = (0..4).map(|k| (at(class.taps[k]), class.weights[k])).collect();
    Support { taps, parent: at(class.taps[class.parent]) }
}

/// The coincident coarse sample of fine sample (i, j) from a table, if it exists in the level.
pub fn coincident_from_table(table: &[SupportClass; SUPPORT_CLASSES], coarse: &Level, i: i32, j: i32) -> Option<Ij> {
    let (di, dj) = table[support_class(i, j)].coincident?;
    let c = ((i >> 1) + di, (j >> 1) + dj);
    inside(c, coarse.width, coarse.height).then_some(c)
}

/// In a nested lattice, the coarse sample at exactly the fine sample's position, if any.
pub fn coincident(fine: &Level, coarse: &Level, i: i32, j: i32) -> Option<Ij> {
    let [s, v] = coarse_coords(fine, coarse, i, j);
    let jj = v.round();
    if v != jj {
        return None;
    }
    let shift = if coarse.is_tri() && (jj as i32 & 1) == 1 { 0.5 } else { 0.0 };
    let ii = s - shift;
    if ii != ii.round() {
        return None;
    }
    let ij = (ii as i32, jj as i32);
    inside(ij, coarse.width, coarse.height).then_some(ij)
}

impl SupportClass {
    /// The class as the refine and resolve passes read it (`GpuSupportClass` in common.glsl).
    pub fn gpu(&self) -> crate::layout::GpuSupportClass {
        let (c, t) = (self, self.taps);
        crate::layout::GpuSupportClass {
            taps01: [t[0].0, t[0].1, t[1].0, t[1].1],
            taps23: [t[2].0, t[2].1, t[3].0, t[3].1],
            weights: c.weights,
            parent: c.parent as i32,
            has_coincident: c.coincident.is_some() as i32,
            coincident: c.coincident.map_or([0, 0], |(i, j)| [i, j]),
            row_taps: [c.row_taps[0].0, c.row_taps[0].1, c.row_taps[1].0, c.row_taps[1].1],
            row_weights: c.row_weights,
            empty: c.empty as u32,
            pad: 0,
        }
    }
}

#[cfg(test)]
#[path = "lattice_tests.rs"]
mod tests;
