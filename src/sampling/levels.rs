//! Level geometry (docs/ALGORITHM.md §2). Screen W×H, supersampling S = 2^s, levels l = 0 … L−1 with
//! spacing h_l = 2^(L−1−l) / S screen pixels. The finest level L−1 has W·S × H·S samples. Each
//! coarser one reaches past the finer level's outermost samples, so no finer sample is
//! extrapolated (the specification's ⌈W/h_l⌉ left a band up to one coarse spacing wide at
//! the right and bottom borders clamped to a constant): ⌊h/2⌋ + 1 rows for a finer level of h
//! rows; ⌊w/2⌋ + 1 columns on the square grid; on the tri grid, whose odd rows start half a spacing
//! further right, one more column on the left (the level's origin moved one spacing left) and
//! ⌈w/2⌉ + 2 columns in all. Level 0 is traced in full.

use super::Lattice;
use crate::setting::{Setting, SettingError};
use anyhow::{bail, Result};

/// One level of the multi-resolution lattice.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize)]
pub struct Level {
    pub index: u32,
    pub width: u32,
    pub height: u32,
    /// h: distance between neighbouring samples, in screen pixels.
    pub spacing: f32,
    pub pattern: Pattern,
    /// Screen position of sample (0, 0) before any row shift is (origin + h/2, origin + h/2).
    pub origin: [f32; 2],
}

/// How a level's samples are arranged.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Pattern {
    /// The square grid.
    Quad,
    /// Offset rows: odd rows shifted right by h/2, each sample with 6 neighbours.
    Tri,
    /// Rotated-grid 4× supersampling: four samples per pixel at the standard offsets (h = ½).
    Rgss,
    /// N-rooks 16 (h = ¼): selective supersampling's 16 positions a pixel, one in each of its
    /// 4×4 cells (`nrooks16_sample`), so sample (i, j) still names a cell of the S = 4 grid.
    #[serde(rename = "nrooks16")]
    NRooks16,
    /// N-rooks 8 (h = ¼): selective supersampling's 8 positions a pixel on the S = 4 grid, one in
    /// each of 8 of its 4×4 cells (`nrooks8_cell`); the other 8 cells hold no sample of the
    /// pattern (`Level::holds`): never traced, never resolved.
    #[serde(rename = "nrooks8")]
    NRooks8,
}

impl Level {
    pub fn is_tri(&self) -> bool {
        self.pattern == Pattern::Tri
    }

    pub fn samples(&self) -> u64 {
        u64::from(self.width) * u64::from(self.height)
    }

    /// Whether sample (i, j) is one of the level's pattern: every sample but the cells of an
    /// N-rooks 8 pixel that hold none of its 8.
    pub fn holds(&self, i: i32, j: i32) -> bool {
        self.pattern != Pattern::NRooks8 || nrooks8_sample((i & 3) as u32, (j & 3) as u32).is_some()
    }

    /// The samples of its pattern (`holds`): all of them but an N-rooks 8 level's empty cells.
    pub fn held_samples(&self) -> u64 {
        if self.pattern != Pattern::NRooks8 {
            return self.samples();
        }
        // Samples along each axis in each residue mod 4, paired over the cells that hold one.
        let along = |n: u32, c: u32| u64::from(n.saturating_sub(c).div_ceil(4));
        (0..8).map(nrooks8_cell).map(|(c, r)| along(self.width, c) * along(self.height, r)).sum()
    }

    /// The ray-cone width its samples take for textures, in pixels: the spacing, but for N-rooks
    /// 8, whose 8 samples a pixel each stand for an eighth of it, 1/√8 as selective's do.
    pub fn footprint(&self) -> f32 {
        if self.pattern == Pattern::NRooks8 {
            1.0 / 8f32.sqrt()
        } else {
            self.spacing
        }
    }
}

/// The rotated grid's offsets from the pixel centre in 1/16 pixel, sample (i mod 2) + 2·(j mod 2)
/// of a pixel (camera.glsl's RGSS_OFFSETS: the standard 4× MSAA positions).
pub const RGSS_OFFSETS: [[f32; 2]; 4] = [[-2.0, -6.0], [6.0, -2.0], [-6.0, 2.0], [2.0, 6.0]];

/// The N-rooks 16 sample (lattice.glsl `nrooks16_sample`, g = 5) in cell (c, r) of a pixel's
/// 4×4 cells: sample k lies in cell (k / 4, (k / 4 + k mod 4) mod 4), since 5k = 4k + k.
pub fn nrooks16_sample(c: u32, r: u32) -> u32 {
    4 * c + (r.wrapping_sub(c) & 3)
}

/// The cell (c, r) of N-rooks 16 sample k: the inverse of `nrooks16_sample` (lattice.glsl
/// `nrooks16_cell`), the order a pixel's samples are summed in.
pub fn nrooks16_cell(k: u32) -> (u32, u32) {
    (k >> 2, ((k >> 2) + (k & 3)) & 3)
}

/// The cell (c, r) of a pixel's 4×4 that N-rooks 8 sample k (g = 3: ((k + ½)/8, ((3k mod 8) + ½)/8))
/// lies in: (k / 2, (3k mod 8) / 2). The 8 cells are distinct, two in every row and column of
/// cells (lattice.glsl `nrooks8_cell`).
pub fn nrooks8_cell(k: u32) -> (u32, u32) {
    (k >> 1, ((3 * k) & 7) >> 1)
}

/// The N-rooks 8 sample in cell (c, r) of a pixel's 4×4 cells, if the cell holds one: the inverse
/// of `nrooks8_cell` (lattice.glsl `nrooks8_sample`).
pub fn nrooks8_sample(c: u32, r: u32) -> Option<u32> {
    (2 * c..2 * c + 2).find(|&k| nrooks8_cell(k) == (c, r))
}

/// A frame's finest level on another pattern than its lattice's: the rotated grid (S = 2) or
/// N-rooks 16 (S = 4), so sample (i, j) is a sample of pixel (i/S, j/S). Nested coarser levels
/// move by the step from the lattice's first finest sample to the pattern's, so each coarse sample
/// that was on the pattern's first sample of a pixel still is (tri keeps its extra left column).
pub fn with_finest_pattern(levels: &mut [Level], pattern: Pattern, lattice: Lattice) {
    let n = levels.len();
    let before = super::lattice::position(&levels[n - 1], 0, 0);
    levels[n - 1].pattern = pattern;
    if lattice == Lattice::Nested {
        let after = super::lattice::position(&levels[n - 1], 0, 0);
        for l in &mut levels[..n - 1] {
            l.origin = [l.origin[0] + after[0] - before[0], l.origin[1] + after[1] - before[1]];
        }
    }
}

/// Samples of a coarser level along an axis where the finer has `n`: ⌊n/2⌋ + 1, or for the tri
/// grid's rows (the x axis), whose coarse level also has a column left of the finer one's first
/// sample, ⌈n/2⌉ + 2.
fn coarser(n: u64, tri_rows: bool) -> u64 {
    if tri_rows {
        n.div_ceil(2) + 2
    } else {
        n / 2 + 1
    }
}

/// Samples along an axis of `screen` pixels at spacing 2^k / S: W·S for the finest level (k = 0),
/// then `coarser` at each step.
fn samples_along(screen: u32, ss: u32, k: u32, tri_rows: bool) -> u32 {
    let mut n = u64::from(screen) * u64::from(ss);
    for _ in 0..k {
        n = coarser(n, tri_rows);
    }
    n.min(u64::from(u32::MAX)) as u32
}

/// The levels, coarsest first. `Centred`: every level's samples sit at the centres of its own
/// cells, (i + ½)·h. `Nested`: every level shares the finest level's first sample position ½/S,
/// so each coarse sample is also a fine sample and its ray is reused.
pub fn plan_levels(width: u32, height: u32, ss: u32, levels: u32, tri: bool, lattice: Lattice) -> Result<Vec<Level>> {
    if width == 0 || height == 0 {
        bail!("image size {width}x{height} is empty");
    }
    if levels == 0 {
        return Err(SettingError::new(Setting::Levels, 0, "at least one level is needed").into());
    }
    let max = max_levels(width, height, ss, tri);
    if levels > max {
        let problem = format!("at {width}x{height} with S = {ss} the coarsest grid stops shrinking at {max} levels");
        return Err(SettingError::new(Setting::Levels, levels, problem).into());
    }
    Ok((0..levels)
        .map(|l| {
            let k = levels - 1 - l;
            let spacing = (1u64 << k) as f32 / ss as f32;
            let o = match lattice {
                Lattice::Centred => 0.0,
                Lattice::Nested => 0.5 / ss as f32 - 0.5 * spacing,
            };
            // The tri grid's coarser levels: one column more on the left.
            let left = if tri && k > 0 { spacing } else { 0.0 };
            Level {
                index: l,
                width: samples_along(width, ss, k, tri),
                height: samples_along(height, ss, k, false),
                spacing,
                pattern: if tri { Pattern::Tri } else { Pattern::Quad },
                origin: [o - left, o],
            }
        })
        .collect())
}

/// `--levels auto`: level 0's spacing in screen pixels, where S ≥ 2. Measured on the suite
/// (lavapipe, 2026-12-25; docs/performance/quality.md, "Levels: level 0 two pixels apart"): at
/// S = 2, 2 px (L = 3) reached rgss's and ssaa's quality with the fewest rays, or within 13 % of
/// them, on every scene at 128², 256² and 512², where 1 px traced up to 11 % more at 128² and
/// 4 px 9 % more on the Cornell box at 256² at rgss's quality (22 % at ssaa's, within the
/// reference's floor); at S = 4 (N-rooks), where L = 3 puts level 0 1 px
/// apart, L = 4 (2 px) halved the Cornell box's rays.
pub const AUTO_LEVEL0_SPACING: u32 = 2;

/// `--levels auto`: the fewest levels, level 0 and two refined ones. At S = 1, where 2 px would
/// leave one refined level, L = 3 (4 px) traced fewer rays than L = 2 on all five scenes (the
/// Cornell box 20 % of ssaa S = 1's rays against 29 %) and than L = 4 on the Cornell box and the
/// thin features.
pub const AUTO_MIN_LEVELS: u32 = 3;

/// `--levels auto`: the L that puts level 0 [`AUTO_LEVEL0_SPACING`] pixels apart at S = `ss`
/// (a power of two), at least [`AUTO_MIN_LEVELS`]: 1 + log2(2·S), so 3 at S = 1 and 2, 4 at S = 4.
pub fn auto_levels(ss: u32) -> u32 {
    (1 + (AUTO_LEVEL0_SPACING * ss.max(1)).ilog2()).max(AUTO_MIN_LEVELS)
}

/// The most levels for which every coarser level is smaller than the one below it along one
/// axis at least (the coarsening stops shrinking at 2 samples on the square grid, at 5 along tri
/// rows).
pub fn max_levels(width: u32, height: u32, ss: u32, tri: bool) -> u32 {
    let (mut w, mut h) = (u64::from(width) * u64::from(ss), u64::from(height) * u64::from(ss));
    let mut levels = 1;
    loop {
        let (cw, ch) = (coarser(w, tri), coarser(h, false));
        if cw >= w && ch >= h {
            return levels;
        }
        (w, h) = (cw, ch);
        levels += 1;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn finest_level_is_screen_times_s_and_each_coarser_one_reaches_past_it() {
        let l = plan_levels(333, 197, 2, 3, false, Lattice::Centred).unwrap();
        assert_eq!(l.len(), 3);
        assert_eq!((l[2].width, l[2].height), (666, 394));
        assert_eq!((l[1].width, l[1].height), (334, 198));
        assert_eq!((l[0].width, l[0].height), (168, 100));
        assert_eq!(l[0].spacing, 2.0);
        let t = plan_levels(333, 197, 2, 3, true, Lattice::Centred).unwrap();
        assert_eq!((t[1].width, t[1].height, t[1].origin), (335, 198, [-1.0, 0.0]));
        assert_eq!((t[0].width, t[0].origin), (170, [-2.0, 0.0]));
    }

    #[test]
    fn the_levels_flag_reads_auto_or_a_number_and_json_writes_the_number() {
        use crate::sampling::Levels;
        assert_eq!(Levels::parse("auto"), Ok(Levels::Auto));
        assert_eq!(Levels::parse("4"), Ok(Levels::Given(4)));
        assert!(Levels::parse("four").unwrap_err().contains("or auto"));
        assert!(Levels::parse("-1").is_err());
        assert_eq!((Levels::Auto.at(4), Levels::Given(2).at(4)), (4, 2));
        assert_eq!(serde_json::to_string(&Levels::Given(3)).unwrap(), "3");
        // A frame's settings hold the number it used, whatever was given.
        let p = crate::sampling::SamplingParams {
            method: crate::sampling::Method::Quad,
            ss: 4,
            finest: Some(crate::sampling::Finest::NRooks8),
            levels: Levels::Auto,
            ..Default::default()
        };
        let v = serde_json::to_value(p.settings().unwrap()).unwrap();
        assert_eq!(v["levels"], 4);
    }

    #[test]
    fn auto_levels_put_level_0_two_pixels_apart_with_two_refined_levels() {
        for (ss, levels) in [(2, 3), (4, 4), (8, 5), (16, 6)] {
            assert_eq!(auto_levels(ss), levels, "S = {ss}");
            let l = plan_levels(64, 64, ss, levels, false, Lattice::Nested).unwrap();
            assert_eq!(l[0].spacing, AUTO_LEVEL0_SPACING as f32, "S = {ss}");
        }
        // S = 1 keeps two refined levels: level 0 4 px apart.
        assert_eq!(auto_levels(1), AUTO_MIN_LEVELS);
        assert_eq!(plan_levels(64, 64, 1, auto_levels(1), false, Lattice::Nested).unwrap()[0].spacing, 4.0);
    }

    #[test]
    fn levels_stop_where_the_coarsest_stops_shrinking() {
        let max = max_levels(512, 512, 2, false);
        let l = plan_levels(512, 512, 2, max, false, Lattice::Nested).unwrap();
        // 1024 → 513 → 257 → 129 → 65 → 33 → 17 → 9 → 5 → 3 → 2.
        assert_eq!(max, 11);
        assert_eq!((l[0].width, l[0].height), (2, 2));
        assert!(plan_levels(512, 512, 2, max + 1, false, Lattice::Centred).is_err());
        // Tri rows: 1024 → 514 → 259 → 132 → 68 → 36 → 20 → 12 → 8 → 6 → 5 (rows keep shrinking).
        let t = plan_levels(512, 512, 2, max, true, Lattice::Nested).unwrap();
        assert_eq!((t[0].width, t[0].height), (5, 2));
        assert_eq!(max_levels(1, 1, 1, false), 1);
        assert_eq!(max_levels(1, 1, 2, false), 1, "2 → 2: nothing coarser is smaller");
        assert_eq!(max_levels(3, 1, 1, false), 2);
        assert!(plan_levels(0, 5, 1, 1, false, Lattice::Centred).is_err());
    }
}
