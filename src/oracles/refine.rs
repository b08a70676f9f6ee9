//! Host twin of shaders/refine.comp: each fine sample's fate under the decision rule (reused,
//! traced or interpolated), and the interpolated values as the refinement stores them.

use crate::sampling::lattice::{coincident, support};
use crate::sampling::pack::quantize;
use crate::sampling::{Lattice, Level, Rule};

/// What refinement does with a fine sample.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Fate {
    Reused,
    Traced,
    Interpolated,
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
            let traced = fine.holds(i, j)
                && match rule {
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
