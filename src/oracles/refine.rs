//! Host twin of shaders/refine.comp: each fine sample's fate under the decision rule (reused,
//! traced or interpolated), and the interpolated values as the refinement stores them.

use crate::sampling::lattice::{coincident, support, Ij, Support};
use crate::sampling::pack::quantize;
use crate::sampling::{Lattice, Level, Rule};
use crate::tonemap::display;

/// What refinement does with a fine sample.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Fate {
    Reused,
    Traced,
    Interpolated,
}

impl Fate {
    /// The STATE_* value the GPU records for a sample of this fate (`LevelCapture::state`).
    pub fn state(self) -> u32 {
        match self {
            Fate::Reused => crate::layout::STATE_REUSED,
            Fate::Traced => crate::layout::STATE_TRACED,
            Fate::Interpolated => crate::layout::STATE_INTERPOLATED,
        }
    }
}

/// What the straddle rule reads of the coarse level beside its flags.
#[derive(Clone, Copy, Debug)]
pub struct Straddle<'a> {
    /// Per sample, the forced bit (a flag no colour contrast set), row-major.
    pub forced: &'a [bool],
    /// The coarse level's colours as stored (`LevelCapture::color`), row-major.
    pub color: &'a [[f32; 4]],
    /// Its texture detail as stored (`LevelCapture::detail`; 0 where untextured), row-major.
    pub detail: &'a [f32],
    /// τ: the colour range from which a support disagrees.
    pub threshold: f32,
}

/// The fate of every sample of `fine` given the coarse level's flags, under the parent or the
/// support rule.
pub fn refine(fine: &Level, coarse: &Level, flags: &[bool], rule: Rule, lattice: Lattice) -> Vec<Fate> {
    refine_with(fine, coarse, flags, rule, lattice, None)
}

/// `refine` under any rule: the straddle rule needs `straddle`.
pub fn refine_with(
    fine: &Level,
    coarse: &Level,
    flags: &[bool],
    rule: Rule,
    lattice: Lattice,
    straddle: Option<Straddle>,
) -> Vec<Fate> {
    let index = |(i, j): (i32, i32)| (j as u32 * coarse.width + i as u32) as usize;
    let flagged = |ij: (i32, i32)| flags[index(ij)];
    let mut fates = Vec::with_capacity(fine.samples() as usize);
    for j in 0..fine.height as i32 {
        for i in 0..fine.width as i32 {
            if lattice == Lattice::Nested && coincident(fine, coarse, i, j).is_some() {
                fates.push(Fate::Reused);
                continue;
            }
            let s = support(fine, coarse, i, j);
            let by_support = || flagged(s.parent) || s.contributing().any(flagged);
            let traced = fine.holds(i, j)
                && match rule {
                    Rule::Parent => flagged(s.parent),
                    Rule::Support => by_support(),
                    Rule::Straddle => {
                        let st = straddle.expect("the straddle rule needs the coarse level's forced bits and colours");
                        by_support() && (s.contributing().all(flagged) || straddled(&s, &st, index))
                    }
                };
            fates.push(if traced { Fate::Traced } else { Fate::Interpolated });
        }
    }
    fates
}

/// The straddle rule for a sample the support rule traces whose taps are not all flagged
/// (refine.comp `straddled`): a forced tap, or the taps' display colours' range, summed over the
/// channels, plus their largest texture detail, at least τ.
fn straddled(s: &Support, st: &Straddle, index: impl Fn(Ij) -> usize) -> bool {
    let mut lo = [f32::INFINITY; 3];
    let mut hi = [f32::NEG_INFINITY; 3];
    let mut detail = 0.0f32;
    for ij in s.contributing() {
        let k = index(ij);
        if st.forced[k] {
            return true;
        }
        detail = detail.max(st.detail[k]);
        for c in 0..3 {
            let f = display(st.color[k][c], 1.0);
            lo[c] = lo[c].min(f);
            hi[c] = hi[c].max(f);
        }
    }
    (hi[0] - lo[0]) + (hi[1] - lo[1]) + (hi[2] - lo[2]) + detail >= st.threshold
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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::oracles::decide::decide;
    use crate::sampling::levels::plan_levels;

    /// A vertical edge, black left of x = 20.3 px and white right of it, on both lattices: the
    /// straddle rule traces a strict subset of what the support rule traces, every fine sample it
    /// leaves out has a support on one side of the edge (all black or all white), and each sample
    /// whose support holds both colours is traced. A forced flag on every sample gives back the
    /// support rule's set.
    #[test]
    fn straddle_traces_only_the_cells_an_edge_crosses() {
        for tri in [false, true] {
            let levels = plan_levels(48, 16, 2, 2, tri, Lattice::Nested).unwrap();
            let (coarse, fine) = (&levels[0], &levels[1]);
            let color: Vec<[f32; 4]> = (0..coarse.height as i32)
                .flat_map(|j| (0..coarse.width as i32).map(move |i| (i, j)))
                .map(|(i, j)| {
                    if crate::sampling::lattice::position(coarse, i, j)[0] < 20.3 {
                        [0.0, 0.0, 0.0, 1.0]
                    } else {
                        [1.0, 1.0, 1.0, 1.0]
                    }
                })
                .collect();
            let flags: Vec<bool> = decide(coarse, &color, 0.05).iter().map(|d| d.1).collect();
            let none = vec![false; flags.len()];
            let flat = vec![0.0; flags.len()];
            let st = Straddle { forced: &none, color: &color, detail: &flat, threshold: 0.05 };
            let by_support = refine(fine, coarse, &flags, Rule::Support, Lattice::Nested);
            let straddle = refine_with(fine, coarse, &flags, Rule::Straddle, Lattice::Nested, Some(st));
            let traced = |f: &[Fate]| f.iter().filter(|&&x| x == Fate::Traced).count();
            assert!(traced(&straddle) > 0 && traced(&straddle) < traced(&by_support), "tri {tri}");
            let at = |ij: Ij| color[(ij.1 as u32 * coarse.width + ij.0 as u32) as usize][0];
            for j in 0..fine.height as i32 {
                for i in 0..fine.width as i32 {
                    let k = (j as u32 * fine.width + i as u32) as usize;
                    let s = support(fine, coarse, i, j);
                    let mixed = s.contributing().any(|ij| at(ij) == 0.0) && s.contributing().any(|ij| at(ij) == 1.0);
                    if by_support[k] == Fate::Traced && straddle[k] != Fate::Traced {
                        assert!(!mixed, "tri {tri}: ({i}, {j}) left out with both colours in its support");
                    }
                    if mixed && by_support[k] == Fate::Traced {
                        assert_eq!(straddle[k], Fate::Traced, "tri {tri}: ({i}, {j}) straddles the edge");
                    }
                }
            }
            let all = vec![true; flags.len()];
            let forced = Straddle { forced: &all, ..st };
            assert_eq!(refine_with(fine, coarse, &flags, Rule::Straddle, Lattice::Nested, Some(forced)), by_support);
        }
    }
}
