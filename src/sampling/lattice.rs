//! The lattices of docs/ALGORITHM.md §2 on the host: neighbour pairs of the quad and tri grids, the
//! contrast metric, and the interpolation support (and parent) of a fine sample in the coarser
//! level. shaders/lattice.glsl is the GPU twin, written to the same formulas in the same order;
//! tests compare them on random textures.

use super::levels::{nrooks16_sample, Level, Pattern, RGSS_OFFSETS};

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
    let shift = if level.is_tri() && (j & 1) == 1 { 0.5 } else { 0.0 };
    [level.origin[0] + (i as f32 + 0.5 + shift) * level.spacing, level.origin[1] + (j as f32 + 0.5) * level.spacing]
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
            pad: [0; 2],
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sampling::levels::{plan_levels, with_finest_pattern};
    use crate::sampling::{Finest, Lattice};

    fn levels(tri: bool, lattice: Lattice) -> Vec<Level> {
        plan_levels(13, 9, 2, 3, tri, lattice).unwrap()
    }

    #[test]
    fn weights_sum_to_one_and_reproduce_position() {
        for tri in [false, true] {
            for lattice in [Lattice::Centred, Lattice::Nested] {
                let l = levels(tri, lattice);
                for j in 1..l[2].height as i32 - 2 {
                    for i in 1..l[2].width as i32 - 2 {
                        let s = support(&l[2], &l[1], i, j);
                        let total: f32 = s.taps.iter().map(|t| t.1).sum();
                        assert!((total - 1.0).abs() < 1e-6);
                        assert!(s.taps.iter().all(|t| t.1 >= -1e-6), "{tri} {lattice:?} {i},{j}: {s:?}");
                        // Away from the border (no clamping), the weights reproduce the position.
                        let p = position(&l[2], i, j);
                        let mut q = [0.0f32; 2];
                        for ((ci, cj), w) in &s.taps {
                            let c = position(&l[1], *ci, *cj);
                            q[0] += w * c[0];
                            q[1] += w * c[1];
                        }
                        if s.taps.iter().all(|((ci, cj), _)| {
                            *ci > 0 && *cj > 0 && *ci < l[1].width as i32 - 1 && *cj < l[1].height as i32 - 1
                        }) {
                            assert!(
                                (p[0] - q[0]).abs() < 1e-4 && (p[1] - q[1]).abs() < 1e-4,
                                "{tri} {lattice:?} ({i},{j}): {p:?} vs {q:?}"
                            );
                        }
                    }
                }
            }
        }
    }

    #[test]
    fn nested_coarse_samples_are_fine_samples() {
        for tri in [false, true] {
            let l = levels(tri, Lattice::Nested);
            let mut hits = 0;
            for j in 0..l[2].height as i32 {
                for i in 0..l[2].width as i32 {
                    if let Some((ci, cj)) = coincident(&l[2], &l[1], i, j) {
                        assert_eq!(position(&l[2], i, j), position(&l[1], ci, cj));
                        hits += 1;
                    }
                }
            }
            // Every coarse sample inside the fine level's extent is reused once; the extra ones past
            // its last sample (levels.rs) are not.
            let (fw, fh) = (l[2].width as i32, l[2].height as i32);
            let first = position(&l[2], 0, 0);
            let last = [
                position(&l[2], fw - 1, 0)[0].max(position(&l[2], fw - 1, 1.min(fh - 1))[0]),
                position(&l[2], 0, fh - 1)[1],
            ];
            let inside_fine = (0..l[1].height as i32)
                .flat_map(|cj| (0..l[1].width as i32).map(move |ci| (ci, cj)))
                .filter(|&(ci, cj)| {
                    let p = position(&l[1], ci, cj);
                    p[0] >= first[0] && p[0] <= last[0] && p[1] <= last[1]
                })
                .count() as u32;
            assert_eq!(hits, inside_fine, "tri={tri}: every coarse sample within the fine level reused once");
            assert!(inside_fine < l[1].width * l[1].height, "tri={tri}: the extra coarse samples lie outside");
            let c = levels(tri, Lattice::Centred);
            assert!((0..c[2].width as i32).all(|i| coincident(&c[2], &c[1], i, 0).is_none()));
        }
    }

    #[test]
    fn nested_coarse_samples_sit_on_each_pixels_first_rotated_grid_sample() {
        let mut l = plan_levels(13, 9, 2, 3, false, Lattice::Nested).unwrap();
        with_finest_pattern(&mut l, Pattern::Rgss, Lattice::Nested);
        let (fine, coarse) = (&l[2], &l[1]);
        for j in 0..fine.height as i32 {
            for i in 0..fine.width as i32 {
                let expect = (i % 2 == 0 && j % 2 == 0).then_some((i / 2, j / 2));
                assert_eq!(coincident(fine, coarse, i, j), expect, "({i},{j})");
            }
        }
        // Level 0 on level 1's even samples, as on the square nested lattice.
        assert_eq!(coincident(coarse, &l[0], 2, 4), Some((1, 2)));
        assert_eq!(position(fine, 0, 0), [0.375, 0.125]);
        assert_eq!(position(fine, 3, 1), [1.625, 0.875]);
    }

    /// The levels of a frame whose finest level has `finest`, or None where the pattern needs
    /// another S.
    fn frame_levels(shape: (u32, u32, u32, u32), tri: bool, lattice: Lattice, finest: Finest) -> Option<Vec<Level>> {
        let (w, h, ss, n) = shape;
        let mut l = plan_levels(w, h, ss, n, tri, lattice).ok()?;
        match finest.pattern() {
            None => Some(l),
            Some((p, s)) if s == ss => {
                with_finest_pattern(&mut l, p, lattice);
                Some(l)
            }
            Some(_) => None,
        }
    }

    /// Every shape of level pair: both grids and lattices, every finest pattern, odd and even
    /// sizes, 1-wide levels.
    fn level_pairs() -> Vec<(Level, Level)> {
        let mut pairs = Vec::new();
        for (tri, lattice, finest) in grids_lattices_finests() {
            for shape in [(13, 9, 2, 3), (7, 5, 1, 3), (33, 17, 4, 4), (9, 31, 2, 2), (1, 3, 2, 2), (6, 6, 1, 3)] {
                let Some(l) = frame_levels(shape, tri, lattice, finest) else { continue };
                for k in 1..l.len() {
                    pairs.push((l[k], l[k - 1]));
                }
            }
        }
        pairs
    }

    fn grids_lattices_finests() -> impl Iterator<Item = (bool, Lattice, Finest)> {
        [false, true].into_iter().flat_map(|tri| {
            [Lattice::Centred, Lattice::Nested]
                .into_iter()
                .flat_map(move |lattice| Finest::ALL.into_iter().map(move |f| (tri, lattice, f)))
        })
    }

    #[test]
    fn nrooks16_finest_holds_one_sample_a_cell_at_selectives_positions() {
        for (tri, lattice) in [(false, Lattice::Nested), (true, Lattice::Centred)] {
            let l = frame_levels((5, 3, 4, 3), tri, lattice, Finest::NRooks16).unwrap();
            let fine = l[2];
            for (pi, pj) in [(0, 0), (3, 2)] {
                let mut ks: Vec<u32> = Vec::new();
                for (c, r) in (0..4).flat_map(|r| (0..4).map(move |c| (c, r))) {
                    let k = nrooks16_sample(c, r);
                    let p = position(&fine, 4 * pi + c as i32, 4 * pj + r as i32);
                    let o = supersample_offset(k, 16);
                    let expect = [pi as f32 + 0.5 + o[0], pj as f32 + 0.5 + o[1]];
                    assert_eq!(p, expect, "pixel ({pi},{pj}) cell ({c},{r})");
                    // Within its cell of the pixel's 4×4.
                    assert_eq!(((p[0] - pi as f32) * 4.0).floor() as u32, c);
                    assert_eq!(((p[1] - pj as f32) * 4.0).floor() as u32, r);
                    ks.push(k);
                }
                ks.sort();
                assert_eq!(ks, (0..16).collect::<Vec<_>>(), "every sample once");
            }
        }
        // Nested: the coarser level's even samples sit on each pixel's sample in cell (0, 0).
        let l = frame_levels((5, 3, 4, 3), false, Lattice::Nested, Finest::NRooks16).unwrap();
        assert_eq!(coincident(&l[2], &l[1], 4, 8), Some((2, 4)));
        assert_eq!(coincident(&l[2], &l[1], 6, 10), Some((3, 5)), "and on its sample in cell (2, 2), half a pixel on");
        assert_eq!(coincident(&l[2], &l[1], 2, 0), None, "the pattern's other cells are off the lattice");
        assert_eq!(coincident(&l[1], &l[0], 2, 4), Some((1, 2)));
    }

    #[test]
    fn every_neighbour_pair_is_centred_on_its_sample() {
        for (_, coarse) in level_pairs() {
            for j in 0..coarse.height as i32 {
                for i in 0..coarse.width as i32 {
                    let p = position(&coarse, i, j);
                    for (a, b) in neighbour_pairs(coarse.is_tri(), i, j) {
                        let (pa, pb) = (position(&coarse, a.0, a.1), position(&coarse, b.0, b.1));
                        let mid = [0.5 * (pa[0] + pb[0]), 0.5 * (pa[1] + pb[1])];
                        assert_eq!(mid, p, "{coarse:?} ({i},{j}) pair {a:?} {b:?}");
                        // Neighbours are one spacing away (tri: the six of a triangular lattice).
                        let d = ((pa[0] - p[0]).powi(2) + (pa[1] - p[1]).powi(2)).sqrt();
                        let h = coarse.spacing;
                        let expect = if coarse.is_tri() || a.0 == i || a.1 == j { h } else { h * 2f32.sqrt() };
                        assert!(
                            (d - expect).abs() < 1e-5 * h
                                || (coarse.is_tri() && a.1 != j && (d - h * 1.25f32.sqrt()).abs() < 1e-5 * h),
                            "{coarse:?} ({i},{j}) to {a:?}: {d}"
                        );
                    }
                }
            }
        }
    }

    #[test]
    fn every_interpolation_tap_lies_within_one_coarse_spacing() {
        for (fine, coarse) in level_pairs() {
            let h = coarse.spacing;
            // A lattice's fine sample lies on an edge's midpoint or a triangle's centre, within h
            // of its taps; a finest pattern's may lie anywhere in the coarse triangle, within its
            // longest edge of each vertex: the diagonal, √(½² + 1)·h.
            let reach = if fine.pattern == Pattern::Tri || fine.pattern == Pattern::Quad { 1.0001 } else { 1.1181 };
            for j in 0..fine.height as i32 {
                for i in 0..fine.width as i32 {
                    let p = position(&fine, i, j);
                    let s = support(&fine, &coarse, i, j);
                    for (ci, cj) in s.contributing() {
                        let q = position(&coarse, ci, cj);
                        let (dx, dy) = ((q[0] - p[0]).abs(), (q[1] - p[1]).abs());
                        let ok =
                            if coarse.is_tri() { (dx * dx + dy * dy).sqrt() <= h * reach } else { dx <= h && dy <= h };
                        assert!(
                            ok,
                            "{fine:?} ({i},{j}) at {p:?}: tap ({ci},{cj}) at {q:?} is ({dx}, {dy}) away, spacing {h}"
                        );
                    }
                }
            }
        }
    }

    #[test]
    fn table_matches_the_float_geometry() {
        for (tri, lattice, finest) in grids_lattices_finests() {
            {
                for (w, h, ss, n) in [(13, 9, 2, 3), (7, 5, 1, 2), (33, 17, 4, 4), (9, 31, 2, 2), (1, 3, 2, 2)] {
                    let Some(mut l) = frame_levels((w, h, ss, n), tri, lattice, finest) else { continue };
                    // The reference's sub-frame offsets, (k + ½)/8 − ¼: dyadic.
                    for offset in [[0.0, 0.0], [0.0625, -0.1875], [0.1875, 0.3125]] {
                        for lv in &mut l {
                            lv.origin = [lv.origin[0] + offset[0], lv.origin[1] + offset[1]];
                        }
                        for k in 1..l.len() {
                            let (fine, coarse) = (&l[k], &l[k - 1]);
                            let table = support_table(fine, coarse);
                            for j in 0..fine.height as i32 {
                                for i in 0..fine.width as i32 {
                                    let (a, b) =
                                        (support(fine, coarse, i, j), support_from_table(&table, coarse, i, j));
                                    let what = format!(
                                        "{tri} {lattice:?} {finest:?} {w}x{h} S={ss} L={n} {offset:?} level {k} ({i},{j})"
                                    );
                                    assert_eq!(a.parent, b.parent, "{what}");
                                    for (t, (tap, wt)) in a.taps.iter().enumerate() {
                                        assert_eq!(
                                            (*tap, wt.to_bits()),
                                            (b.taps[t].0, b.taps[t].1.to_bits()),
                                            "{what}"
                                        );
                                    }
                                    assert!(b.taps[a.taps.len()..].iter().all(|t| t.1 == 0.0), "{what}");
                                    assert_eq!(
                                        coincident(fine, coarse, i, j),
                                        coincident_from_table(&table, coarse, i, j),
                                        "{what}"
                                    );
                                    let (lo, hi) = block_footprint((i & !7, j & !7), reach(&table), coarse);
                                    let within = |(a, b): Ij| lo.0 <= a && a <= hi.0 && lo.1 <= b && b <= hi.1;
                                    assert!(b.taps.iter().all(|t| within(t.0)) && within(b.parent), "{what}");
                                    assert!(coincident(fine, coarse, i, j).is_none_or(within), "{what}");
                                }
                            }
                        }
                    }
                }
            }
        }
    }

    #[test]
    fn contrast_of_a_flat_field_is_zero_and_of_a_spike_is_positive() {
        let w = 5;
        let h = 4;
        let mut f = vec![[0.25f32; 3]; (w * h) as usize];
        for tri in [false, true] {
            assert_eq!(contrast(tri, &f, w, h, 2, 2), 0.0);
        }
        f[(2 * w + 2) as usize] = [1.0, 0.0, 0.25];
        // |1 − 0.25| + |0 − 0.25| + 0 for every pair.
        assert!((contrast(false, &f, w, h, 2, 2) - 1.0).abs() < 1e-6);
        assert!((contrast(true, &f, w, h, 2, 2) - 1.0).abs() < 1e-6);
        // A 1-pixel-wide level has no W–E pair; a 1×1 level has no pair at all.
        assert_eq!(contrast(false, &f[..1], 1, 1, 0, 0), 0.0);
    }
}
