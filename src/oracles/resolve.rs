//! Host twin of shaders/resolve.comp: the finest level to the screen's linear radiance.

use crate::sampling::levels::{nrooks16_cell, nrooks8_cell};
use crate::sampling::{Level, Pattern};

/// The order a pixel's S×S samples are summed in: rows then columns, or an N-rooks 16 level's
/// pattern order (sample k in cell (k / 4, (k / 4 + k mod 4) mod 4)), or an N-rooks 8 level's
/// 8 cells in its order, as selective sums them.
fn box_order(fine: &Level, ss: u32) -> Vec<(u32, u32)> {
    if fine.pattern == Pattern::NRooks16 {
        return (0..16).map(nrooks16_cell).collect();
    }
    if fine.pattern == Pattern::NRooks8 {
        return (0..8).map(nrooks8_cell).collect();
    }
    (0..ss).flat_map(|b| (0..ss).map(move |a| (a, b))).collect()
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
            for (a, b) in box_order(fine, ss) {
                let (i, j) = (x * ss + a, y * ss + b);
                if i < fine.width && j < fine.height {
                    let s = square(i, j);
                    for k in 0..3 {
                        sum[k] += s[k];
                    }
                    n += 1;
                }
            }
            out.push(sum.map(|v| v / n.max(1) as f32 / exposure));
        }
    }
    out
}
