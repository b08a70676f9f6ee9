//! The lattices of ALGORITHM.md §2 on the host: neighbour pairs of the quad and tri grids, the
//! contrast metric, and the interpolation support (and parent) of a fine sample in the coarser
//! level. shaders/lattice.glsl is the GPU twin, written to the same formulas in the same order;
//! tests compare them on random textures.

use super::levels::Level;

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

/// d(c) = (1/P)·Σ_pairs ‖f(c) − (f(a)+f(b))/2‖₁ over the pairs whose both samples exist;
/// 0 when none does. `f` is the feature vector of every sample, row-major.
pub fn contrast(tri: bool, f: &[[f32; 3]], w: u32, h: u32, i: i32, j: i32) -> f32 {
    let at = |(x, y): Ij| f[(y as u32 * w + x as u32) as usize];
    let c = at((i, j));
    let mut sum = 0.0f32;
    let mut pairs = 0u32;
    for (a, b) in neighbour_pairs(tri, i, j) {
        if !(inside(a, w, h) && inside(b, w, h)) {
            continue;
        }
        let (fa, fb) = (at(a), at(b));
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

/// Screen position of sample (i, j) of a level.
pub fn position(level: &Level, i: i32, j: i32) -> [f32; 2] {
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
    } else {
        tri_taps(s, j0, t)
    };
    with_parent(taps.into_iter().map(|(ij, w)| (clamp_ij(ij, coarse), w)).collect())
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

/// Classes of fine samples whose supports are alike: sample (i, j) is class (i mod 2) + 2·(j mod 4).
pub const SUPPORT_CLASSES: usize = 8;

/// The support of every fine sample of one class, relative to the sample's base coarse sample
/// (i >> 1, j >> 1): levels are a factor 2 apart and every sample position is dyadic, so the
/// geometry of `support` repeats with period 2 along rows and 4 across them (the tri lattice
/// alternates its row shift every coarse row, two fine rows). The refinement pass reads this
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
}

/// The class of fine sample (i, j).
pub fn support_class(i: i32, j: i32) -> usize {
    ((i & 1) | ((j & 3) << 1)) as usize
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
        let (i, j) = (64 + (k as i32 & 1), 64 + (k as i32 >> 1));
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
        SupportClass { taps, weights, parent, coincident: coincident(&f, &c, i, j).map(rel) }
    })
}

/// The support of fine sample (i, j) from a table (taps clamped to the coarse level): what the
/// refinement pass computes.
pub fn support_from_table(table: &[SupportClass; SUPPORT_CLASSES], coarse: &Level, i: i32, j: i32) -> Support {
    let class = &table[support_class(i, j)];
    let base = (i >> 1, j >> 1);
    let at = |(di, dj): Ij| clamp_ij((base.0 + di, base.1 + dj), coarse);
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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sampling::levels::plan_levels;
    use crate::sampling::Lattice;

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
            assert_eq!(hits, l[1].width * l[1].height, "tri={tri}: every coarse sample reused once");
            let c = levels(tri, Lattice::Centred);
            assert!((0..c[2].width as i32).all(|i| coincident(&c[2], &c[1], i, 0).is_none()));
        }
    }

    #[test]
    fn table_matches_the_float_geometry() {
        for tri in [false, true] {
            for lattice in [Lattice::Centred, Lattice::Nested] {
                for (w, h, ss, n) in [(13, 9, 2, 3), (7, 5, 1, 2), (33, 17, 4, 4), (9, 31, 2, 2), (1, 3, 2, 2)] {
                    let Ok(mut l) = plan_levels(w, h, ss, n, tri, lattice) else { continue };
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
                                        "{tri} {lattice:?} {w}x{h} S={ss} L={n} {offset:?} level {k} ({i},{j})"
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
