//! The paper's figure 2: the screen image tinted, pixel by pixel, by the finest level at which
//! new rays were shot there. A traced sample marks the pixels its cell (h×h around it) covers;
//! below one pixel per cell, the pixel that holds it.

use super::lattice::position;
use super::levels::Level;
use crate::image_io::Rgba8Image;
use crate::layout::STATE_TRACED;

/// One level of a frame as the sample map needs it: its geometry and each sample's STATE_*.
#[derive(Clone, Copy, Debug)]
pub struct LevelStates<'a> {
    pub level: &'a Level,
    pub state: &'a [u32],
}

/// Tints, coarsest level first (README legend): blue, cyan, green, yellow, orange, red, …
pub const LEVEL_TINTS: [[u8; 3]; 8] = [
    [40, 80, 255],
    [0, 200, 220],
    [40, 210, 40],
    [240, 220, 0],
    [255, 130, 0],
    [230, 20, 20],
    [230, 0, 200],
    [255, 255, 255],
];

/// For each screen pixel, the finest level that shot rays there.
pub fn finest_levels(levels: &[LevelStates], width: u32, height: u32) -> Vec<u8> {
    let mut finest = vec![0u8; (width * height) as usize];
    for lc in levels {
        let lv = lc.level;
        let half = 0.5 * lv.spacing.max(1.0);
        for (k, &state) in lc.state.iter().enumerate() {
            if state != STATE_TRACED {
                continue;
            }
            let (i, j) = ((k as u32 % lv.width) as i32, (k as u32 / lv.width) as i32);
            let [x, y] = position(lv, i, j);
            // Pixels whose centres lie within the sample's cell (at least the pixel holding it).
            let x0 = ((x - half).ceil() as i64 - 1).max(0);
            let x1 = ((x + half).floor() as i64).min(i64::from(width) - 1);
            let y0 = ((y - half).ceil() as i64 - 1).max(0);
            let y1 = ((y + half).floor() as i64).min(i64::from(height) - 1);
            for py in y0..=y1 {
                for px in x0..=x1 {
                    let centre = (px as f32 + 0.5, py as f32 + 0.5);
                    let holds = (x as i64 == px) && (y as i64 == py);
                    let covers = (centre.0 - x).abs() <= half && (centre.1 - y).abs() <= half;
                    if holds || covers {
                        let cell = &mut finest[(py as u32 * width + px as u32) as usize];
                        *cell = (*cell).max(lv.index as u8);
                    }
                }
            }
        }
    }
    finest
}

/// The image, darkened to its luminance and tinted by `finest_levels`.
pub fn render_map(image: &Rgba8Image, levels: &[LevelStates]) -> Rgba8Image {
    let finest = finest_levels(levels, image.width, image.height);
    let pixels = image
        .pixels
        .iter()
        .zip(&finest)
        .map(|(p, &l)| {
            let luma = 0.2126 * f32::from(p[0]) + 0.7152 * f32::from(p[1]) + 0.0722 * f32::from(p[2]);
            let tint = LEVEL_TINTS[(l as usize).min(LEVEL_TINTS.len() - 1)];
            let mix = |t: u8| (0.35 * luma + 0.65 * f32::from(t)).round().clamp(0.0, 255.0) as u8;
            [mix(tint[0]), mix(tint[1]), mix(tint[2]), 255]
        })
        .collect();
    Rgba8Image { width: image.width, height: image.height, pixels }
}
