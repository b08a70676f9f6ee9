//! Host twin of shaders/decide.comp: every sample's contrast against τ under each metric, with
//! the geometric edges of geometry.glsl. Colours are what level images store: exposure-scaled
//! radiance, quantized as a level stores it (`sampling::pack`), so the twin decides on what the GPU decided on.

use super::geometry::has_geometric_edge;
use crate::sampling::geometry::PackedGeo;
use crate::sampling::lattice::contrast;
use crate::sampling::{Level, Metric};
use crate::tonemap::display;

/// Contrast and flag of every sample of a level (f = the display RGB of the stored colour, which
/// is exposure-scaled already).
pub fn decide(level: &Level, color: &[[f32; 4]], threshold: f32) -> Vec<(f32, bool)> {
    decide_with(level, color, None, Metric::Colour, threshold)
}

/// `decide` under any metric but texture: `geo` is the level's packed first hits (needed for
/// geometry and both); a geometric edge counts as contrast 1 (at least, with both).
pub fn decide_with(
    level: &Level,
    color: &[[f32; 4]],
    geo: Option<&[PackedGeo]>,
    metric: Metric,
    threshold: f32,
) -> Vec<(f32, bool)> {
    decide_detailed(level, color, geo, None, metric, threshold)
}

/// `decide_with` with each sample's texture detail (`LevelCapture::detail`, needed for the
/// texture metric), which counts as contrast at least.
pub fn decide_detailed(
    level: &Level,
    color: &[[f32; 4]],
    geo: Option<&[PackedGeo]>,
    detail: Option<&[f32]>,
    metric: Metric,
    threshold: f32,
) -> Vec<(f32, bool)> {
    let detail = metric.uses_texture_detail().then(|| detail.expect("texture decisions need the level's detail"));
    let f: Vec<[f32; 3]> = color.iter().map(|c| [0, 1, 2].map(|k| display(c[k], 1.0))).collect();
    let (w, h) = (level.width, level.height);
    (0..h as i32)
        .flat_map(|j| (0..w as i32).map(move |i| (i, j)))
        .map(|(i, j)| {
            let colour = if metric == Metric::Geometry { 0.0 } else { contrast(level.is_tri(), &f, w, h, i, j) };
            let edge = metric.uses_geometry()
                && has_geometric_edge(level, geo.expect("geometry-aware decisions need the level's hits"), i, j);
            let d = if edge { colour.max(1.0) } else { colour };
            let d = detail.map_or(d, |t| d.max(t[(j as u32 * w + i as u32) as usize]));
            (d, d >= threshold)
        })
        .collect()
}
