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

/// Coarse samples along each side of the tile a refinement workgroup decides on.
pub const REFINE_TILE: i32 = 10;

/// The first coarse sample of the tile the refinement workgroup of 8×8 fine block (bx, by) reads
/// (shaders/lattice.glsl `refine_tile_origin`): interior cells 1..8 hold every support tap of
/// the block's samples and every coarse sample it owns; the ring 0 and 9 their contrast
/// neighbours.
pub fn refine_tile_origin(fine: &Level, coarse: &Level, bx: i32, by: i32) -> Ij {
    let [s, v] = coarse_coords(fine, coarse, 8 * bx, 8 * by);
    (s.floor() as i32 - 3, v.floor() as i32 - 2)
}

/// The refinement workgroup that decides (and, in captures, records) coarse sample (i, j).
pub fn owner_block((i, j): Ij) -> Ij {
    (i >> 2, j >> 2)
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

    /// Every configuration the refinement pass meets: patterns, lattices, odd sizes, offsets.
    fn all_level_pairs() -> Vec<(Level, Level)> {
        let mut pairs = Vec::new();
        for tri in [false, true] {
            for lattice in [Lattice::Centred, Lattice::Nested] {
                for (w, h, ss, levels) in [(13, 9, 2, 3), (1, 1, 1, 1), (7, 5, 1, 2), (33, 17, 4, 4), (9, 31, 2, 2)] {
                    let Ok(mut l) = plan_levels(w, h, ss, levels.max(2), tri, lattice) else { continue };
                    for offset in [[0.0, 0.0], [0.3, -0.2]] {
                        for lv in &mut l {
                            lv.origin = [lv.origin[0] + offset[0], lv.origin[1] + offset[1]];
                        }
                        for k in 1..l.len() {
                            pairs.push((l[k], l[k - 1]));
                        }
                    }
                }
            }
        }
        pairs
    }

    #[test]
    fn refinement_tiles_hold_every_tap_and_every_owned_coarse_sample() {
        let inside_interior = |(ci, cj): Ij, (ox, oy): Ij| (1..=8).contains(&(ci - ox)) && (1..=8).contains(&(cj - oy));
        for (fine, coarse) in all_level_pairs() {
            let blocks = |n: u32| n.div_ceil(8) as i32;
            for j in 0..fine.height as i32 {
                for i in 0..fine.width as i32 {
                    let origin = refine_tile_origin(&fine, &coarse, i / 8, j / 8);
                    for (tap, _) in support(&fine, &coarse, i, j).taps {
                        assert!(
                            inside_interior(tap, origin),
                            "{fine:?} ({i},{j}): tap {tap:?} outside tile {origin:?}"
                        );
                    }
                }
            }
            for cj in 0..coarse.height as i32 {
                for ci in 0..coarse.width as i32 {
                    let (bx, by) = owner_block((ci, cj));
                    assert!(bx < blocks(fine.width) && by < blocks(fine.height), "{coarse:?} ({ci},{cj}) has no owner");
                    let origin = refine_tile_origin(&fine, &coarse, bx, by);
                    assert!(inside_interior((ci, cj), origin), "{coarse:?} ({ci},{cj}) outside its owner's tile");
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
