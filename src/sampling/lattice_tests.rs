//! Tests of sampling/lattice.rs: the lattices' geometry, the support table against the float
//! geometry, the finest patterns' positions.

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
fn nrooks8_finest_holds_selectives_eight_positions_in_half_the_cells() {
    use crate::sampling::levels::{nrooks8_cell, nrooks8_sample};
    let (mut rows, mut cols) = ([0; 4], [0; 4]);
    for k in 0..8 {
        let (c, r) = nrooks8_cell(k);
        assert_eq!(nrooks8_sample(c, r), Some(k), "the inverse");
        rows[r as usize] += 1;
        cols[c as usize] += 1;
    }
    assert_eq!((rows, cols), ([2; 4], [2; 4]), "two samples in every row and column of cells");
    for (tri, lattice) in [(false, Lattice::Nested), (true, Lattice::Centred)] {
        let l = frame_levels((5, 3, 4, 3), tri, lattice, Finest::NRooks8).unwrap();
        let (fine, coarse) = (l[2], l[1]);
        let table = support_table(&fine, &coarse);
        // Written out: the cells of selective's ((k + ½)/8, ((3k mod 8) + ½)/8) that hold no sample.
        let empty = [(2, 0), (3, 0), (1, 1), (2, 1), (0, 2), (1, 2), (0, 3), (3, 3)];
        for (c, r) in (0..4).flat_map(|r| (0..4).map(move |c| (c, r))) {
            let (i, j) = (4 * 3 + c as i32, 4 * 2 + r as i32);
            let is_empty = empty.contains(&(c, r));
            assert_eq!((table[support_class(i, j)].empty, fine.holds(i, j)), (is_empty, !is_empty), "cell ({c},{r})");
            let Some(k) = nrooks8_sample(c, r) else { continue };
            let o = supersample_offset(k, 8);
            let p = position(&fine, i, j);
            assert_eq!(p, [3.5 + o[0], 2.5 + o[1]], "cell ({c},{r})");
            // Within its cell of the pixel's 4×4.
            assert_eq!((((p[0] - 3.0) * 4.0).floor() as u32, ((p[1] - 2.0) * 4.0).floor() as u32), (c, r));
        }
        assert_eq!(fine.held_samples() * 2, fine.samples(), "half the cells hold a sample");
    }
    assert_eq!(
        frame_levels((5, 3, 4, 3), false, Lattice::Nested, Finest::NRooks8).unwrap()[2].footprint(),
        1.0 / 8f32.sqrt()
    );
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
                    let ok = if coarse.is_tri() { (dx * dx + dy * dy).sqrt() <= h * reach } else { dx <= h && dy <= h };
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
                                let (a, b) = (support(fine, coarse, i, j), support_from_table(&table, coarse, i, j));
                                let what = format!(
                                    "{tri} {lattice:?} {finest:?} {w}x{h} S={ss} L={n} {offset:?} level {k} ({i},{j})"
                                );
                                assert_eq!(a.parent, b.parent, "{what}");
                                for (t, (tap, wt)) in a.taps.iter().enumerate() {
                                    assert_eq!((*tap, wt.to_bits()), (b.taps[t].0, b.taps[t].1.to_bits()), "{what}");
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
