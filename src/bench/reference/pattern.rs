//! Where the reference's samples sit in a pixel: four sheared grids, each of G×G samples
//! (G = F/2), translated by the four offsets of a rotated grid, so that the F² samples of the
//! union fall in F² different columns and F² different rows of the pixel. An axis-aligned edge
//! is resolved to 1/F² of a pixel (a regular F×F grid resolves it to 1/F only).
//!
//! Every position is an exact rational whose reduced denominator holds a factor 3. Every
//! position a method samples is a dyadic rational (f32 values, sums and products of them, and
//! sub-pixel offsets that are powers of two apart), so no method can ever sit on a reference
//! sample, at any S, level or pattern: a method cannot match the reference by coincidence of its
//! sample positions (as N-rooks 8 did with the old regular 8×8 grid).
//!
//! Each quarter is itself a good reference at half the density: the reference's floor compares
//! it with its quarters (`floor.rs`).

/// An exact position along one axis, in pixels: `num / den`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct Exact {
    pub num: i64,
    pub den: i64,
}

impl Exact {
    /// Reduced (den > 0, gcd(num, den) = 1), so equal values compare equal.
    pub fn new(num: i64, den: i64) -> Exact {
        assert!(den != 0, "Exact with a zero denominator");
        let g = gcd(num.unsigned_abs(), den.unsigned_abs()) as i64;
        let s = if den < 0 { -1 } else { 1 };
        Exact { num: s * num / g, den: s * den / g }
    }

    /// The exact value of a finite f32 (every f32 is m·2^e).
    pub fn of_f32(v: f32) -> Exact {
        assert!(v.is_finite(), "Exact::of_f32({v})");
        if v == 0.0 {
            return Exact::new(0, 1);
        }
        let bits = v.to_bits();
        let sign = if bits >> 31 == 1 { -1i64 } else { 1 };
        let exp = ((bits >> 23) & 0xff) as i32;
        let frac = i64::from(bits & 0x7f_ffff);
        let (m, e) = if exp == 0 { (frac, -149) } else { (frac | 0x80_0000, exp - 150) };
        if e >= 0 {
            Exact::new(sign * (m << e), 1)
        } else {
            // |e| ≤ 149 but m has at most 24 bits: strip the factors of two first.
            let tz = m.trailing_zeros().min(e.unsigned_abs());
            let (m, e) = (m >> tz, e + tz as i32);
            assert!(e > -62, "Exact::of_f32({v}): below the range this type holds");
            Exact::new(sign * m, 1i64 << (-e))
        }
    }

    /// The fractional part in [0, 1): a position inside its pixel.
    pub fn fract(self) -> Exact {
        Exact::new(self.num.rem_euclid(self.den), self.den)
    }

    pub fn to_f64(self) -> f64 {
        self.num as f64 / self.den as f64
    }

    /// Whether the reduced denominator is a power of two.
    pub fn is_dyadic(self) -> bool {
        self.den.count_ones() == 1
    }
}

fn gcd(mut a: u64, mut b: u64) -> u64 {
    while b != 0 {
        (a, b) = (b, a % b);
    }
    a.max(1)
}

/// The quarters' translations, in 1/48 of a cell of their sheared grid: a rotated grid's
/// (q + ½)/4 along x and (σ(q) + ½)/4 along y (σ = 2, 0, 3, 1), each moved by ±1/48 so that no
/// numerator is a multiple of 3 (the factor 3 of the denominators) with the signs summing to
/// zero (the pattern stays centred on the pixel).
const QUARTER_X: [i64; 4] = [7, 19, 29, 41];
const QUARTER_Y: [i64; 4] = [31, 5, 43, 17];

/// The reference's pattern at factor F (F×F samples a pixel, F even).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct ReferencePattern {
    pub factor: u32,
}

impl ReferencePattern {
    pub fn new(factor: u32) -> ReferencePattern {
        assert!(factor >= 2 && factor.is_multiple_of(2), "reference factor {factor}: an even number >= 2");
        ReferencePattern { factor }
    }

    /// G: each quarter is a G×G sheared grid.
    pub fn quarter_side(&self) -> u32 {
        self.factor / 2
    }

    /// Sample (i, j) of quarter q, in the pixel ([0, 1)²): x = (G·i + j + u_q)/G²,
    /// y = (G·j + i + v_q)/G² (a G×G grid sheared by 1/G, so its G² samples have G² distinct x
    /// and y), u_q = QUARTER_X[q]/48, v_q = QUARTER_Y[q]/48.
    pub fn position(&self, q: usize, i: u32, j: u32) -> [Exact; 2] {
        let g = i64::from(self.quarter_side());
        let (i, j) = (i64::from(i), i64::from(j));
        let den = 48 * g * g;
        [Exact::new(48 * (g * i + j) + QUARTER_X[q], den), Exact::new(48 * (g * j + i) + QUARTER_Y[q], den)]
    }

    /// The samples of quarter q, in the order the sub-frames are rendered.
    pub fn quarter(&self, q: usize) -> impl Iterator<Item = [Exact; 2]> + '_ {
        let g = self.quarter_side();
        (0..g).flat_map(move |j| (0..g).map(move |i| self.position(q, i, j)))
    }

    /// The widest frame (pixels a side) whose sample positions stay off every method's: the GPU
    /// adds the offset to the pixel index in f32 (origin + (i + ½)), rounding by half an ulp of
    /// the index, and a reference coordinate is d = 1/(3·max(256, 4F²)) or more from the
    /// 1/256-pixel grid that holds every method position (see the test below); the rounding must
    /// stay below d: ulp(side) < 2d. F ≤ 8: 32767; F = 16: 8191; F = 32: 2047; F = 64: 511.
    pub fn max_side(&self) -> u32 {
        let d = 1.0 / (3.0 * 256f64.max(4.0 * f64::from(self.factor).powi(2)));
        // ulp of values in [2^k, 2^(k+1)) is 2^(k−23).
        let k = (0..31).take_while(|&k| 2f64.powi(k - 23) < 2.0 * d).last();
        k.map_or(0, |k| (1u32 << (k + 1)) - 1)
    }

    /// All F² samples, quarter by quarter.
    pub fn positions(&self) -> impl Iterator<Item = [Exact; 2]> + '_ {
        (0..4).flat_map(move |q| self.quarter(q))
    }
}

/// The `offset` of a classic sub-frame that puts its one sample a pixel at `p` (classic samples
/// the pixel centre plus the offset). The f32 rounding moves a sample by at most 2⁻²⁵ of a pixel
/// here, and by half an ulp of the pixel index where the GPU adds it ([`ReferencePattern::max_side`]).
pub fn sub_frame_offset(p: [Exact; 2]) -> [f32; 2] {
    p.map(|c| (c.to_f64() - 0.5) as f32)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn exact_values_of_f32() {
        assert_eq!(Exact::of_f32(0.375), Exact::new(3, 8));
        assert_eq!(Exact::of_f32(0.0), Exact::new(0, 1));
        assert_eq!(Exact::of_f32(-0.0), Exact::new(0, 1));
        assert_eq!(Exact::of_f32(-2.5), Exact::new(-5, 2));
        assert_eq!(Exact::of_f32(1.0 / 16.0 + 3.0), Exact::new(49, 16));
        assert_eq!(Exact::of_f32(1e-3).to_f64(), f64::from(1e-3f32));
        assert_eq!(Exact::new(5, 2).fract(), Exact::new(1, 2));
        assert_eq!(Exact::new(-1, 4).fract(), Exact::new(3, 4));
    }

    #[test]
    fn f_squared_rooks_never_dyadic_and_centred() {
        for f in [2u32, 4, 8, 16, 32] {
            let p = ReferencePattern::new(f);
            let all: Vec<_> = p.positions().collect();
            assert_eq!(all.len() as u32, f * f);
            for axis in 0..2 {
                // One sample in each of the F² columns (rows) of the pixel.
                let mut cells: Vec<i64> = all.iter().map(|s| (s[axis].to_f64() * f64::from(f * f)) as i64).collect();
                cells.sort_unstable();
                assert_eq!(cells, (0..i64::from(f * f)).collect::<Vec<_>>(), "F={f} axis {axis}");
                let mean = all.iter().map(|s| s[axis].to_f64()).sum::<f64>() / all.len() as f64;
                assert!((mean - 0.5).abs() < 1e-12, "F={f} axis {axis}: mean {mean}");
            }
            assert!(all.iter().all(|s| s.iter().all(|c| !c.is_dyadic() && c.den % 3 == 0)), "F={f}");
            let sides = [(2, 32767), (8, 32767), (16, 8191), (32, 2047), (64, 511)];
            assert!(sides.iter().all(|&(f, side)| ReferencePattern::new(f).max_side() == side));
        }
    }

    #[test]
    fn sub_frame_offsets_stay_off_every_dyadic_grid() {
        // The f32 offsets the GPU gets are dyadic themselves; what matters is that they stay far,
        // compared with their rounding (2⁻²⁵), from the grid of 1/D pixel that holds every method
        // position (D = 256 holds S ≤ 16 with the temporal jitter). p = n/(12F²) with n not a
        // multiple of 3, so p·3D is an integer that is not a multiple of 3: p is at least 1/(3D)
        // from the grid.
        for f in [2u32, 4, 8, 16] {
            let d = 256u32.max(4 * f * f);
            for s in ReferencePattern::new(f).positions() {
                for (c, o) in s.iter().zip(sub_frame_offset(s)) {
                    let x = (f64::from(o) + 0.5) * f64::from(d);
                    let dist = (x - x.round()).abs() / f64::from(d);
                    assert!(dist >= 1.0 / (3.0 * f64::from(d)) - 1e-7, "F={f} {c:?}: {dist} from the 1/{d} grid");
                }
            }
        }
    }
}
