//! Host twins of the GPU passes that need no rays: the decision (contrast ≥ τ), the refinement
//! rule, interpolation from the coarser level, and the resolve to the screen. Tests run them on
//! what the GPU left in its level images and compare. Colours here are what level images store:
//! exposure-scaled radiance, RGB9E5-quantized (`pack.rs`).

use super::geometry::{has_geometric_edge, PackedGeo};
use super::lattice::{coincident, contrast, support};
use super::levels::Level;
use super::pack::quantize;
use super::{Lattice, Metric, Rule};
use crate::tonemap::display;

/// What refinement does with a fine sample.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Fate {
    Reused,
    Traced,
    Interpolated,
}

/// Contrast and flag of every sample of a level (f = the display RGB of the stored colour, which
/// is exposure-scaled already).
pub fn decide(level: &Level, color: &[[f32; 4]], threshold: f32) -> Vec<(f32, bool)> {
    decide_with(level, color, None, Metric::Colour, threshold)
}

/// `decide` under any metric: `geo` is the level's packed first hits (needed unless the metric is
/// colour); a geometric edge counts as contrast 1 (at least, with both).
pub fn decide_with(
    level: &Level,
    color: &[[f32; 4]],
    geo: Option<&[PackedGeo]>,
    metric: Metric,
    threshold: f32,
) -> Vec<(f32, bool)> {
    let f: Vec<[f32; 3]> = color.iter().map(|c| [0, 1, 2].map(|k| display(c[k], 1.0))).collect();
    let (w, h) = (level.width, level.height);
    (0..h as i32)
        .flat_map(|j| (0..w as i32).map(move |i| (i, j)))
        .map(|(i, j)| {
            let colour = if metric == Metric::Geometry { 0.0 } else { contrast(level.is_tri(), &f, w, h, i, j) };
            let edge = metric.uses_geometry()
                && has_geometric_edge(level, geo.expect("geometry-aware decisions need the level's hits"), i, j);
            let d = if edge { colour.max(1.0) } else { colour };
            (d, d >= threshold)
        })
        .collect()
}

/// The fate of every sample of `fine` given the coarse level's flags.
pub fn refine(fine: &Level, coarse: &Level, flags: &[bool], rule: Rule, lattice: Lattice) -> Vec<Fate> {
    let flagged = |(i, j): (i32, i32)| flags[(j as u32 * coarse.width + i as u32) as usize];
    let mut fates = Vec::with_capacity(fine.samples() as usize);
    for j in 0..fine.height as i32 {
        for i in 0..fine.width as i32 {
            if lattice == Lattice::Nested && coincident(fine, coarse, i, j).is_some() {
                fates.push(Fate::Reused);
                continue;
            }
            let s = support(fine, coarse, i, j);
            let traced = match rule {
                Rule::Parent => flagged(s.parent),
                Rule::Support => flagged(s.parent) || s.contributing().any(flagged),
            };
            fates.push(if traced { Fate::Traced } else { Fate::Interpolated });
        }
    }
    fates
}

/// Every sample of `fine` interpolated (or, nested, copied) from `coarse`, as stored (summed in
/// the GPU's order without fused multiply-adds, then quantized).
pub fn interpolate(fine: &Level, coarse: &Level, coarse_color: &[[f32; 4]], lattice: Lattice) -> Vec<[f32; 4]> {
    let at = |(i, j): (i32, i32)| coarse_color[(j as u32 * coarse.width + i as u32) as usize];
    let mut out = Vec::with_capacity(fine.samples() as usize);
    for j in 0..fine.height as i32 {
        for i in 0..fine.width as i32 {
            if lattice == Lattice::Nested {
                if let Some(c) = coincident(fine, coarse, i, j) {
                    out.push(at(c));
                    continue;
                }
            }
            let mut sum = [0.0f32; 4];
            for (ij, w) in support(fine, coarse, i, j).taps {
                let c = at(ij);
                for k in 0..4 {
                    sum[k] += w * c[k];
                }
            }
            out.push(quantize(sum));
        }
    }
    out
}

/// The finest level to the screen's linear radiance: tri rows mapped to the square grid (odd rows
/// average the two samples either side, one-sided at the left edge), then an S×S box in a fixed
/// order, then the exposure divided out.
pub fn resolve(fine: &Level, color: &[[f32; 4]], width: u32, height: u32, ss: u32, exposure: f32) -> Vec<[f32; 3]> {
    let square = |i: u32, j: u32| -> [f32; 3] {
        let c = color[(j * fine.width + i) as usize];
        if !fine.is_tri() || j.is_multiple_of(2) || i == 0 {
            return [c[0], c[1], c[2]];
        }
        let l = color[(j * fine.width + i - 1) as usize];
        [0.5 * (l[0] + c[0]), 0.5 * (l[1] + c[1]), 0.5 * (l[2] + c[2])]
    };
    let mut out = Vec::with_capacity((width * height) as usize);
    for y in 0..height {
        for x in 0..width {
            let mut sum = [0.0f32; 3];
            let mut n = 0u32;
            for b in 0..ss {
                for a in 0..ss {
                    let (i, j) = (x * ss + a, y * ss + b);
                    if i < fine.width && j < fine.height {
                        let s = square(i, j);
                        for k in 0..3 {
                            sum[k] += s[k];
                        }
                        n += 1;
                    }
                }
            }
            out.push(sum.map(|v| v / n.max(1) as f32 / exposure));
        }
    }
    out
}
