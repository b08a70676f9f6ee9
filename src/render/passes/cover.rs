//! The coverage pass (`cover.comp`, `--coverage thin`): after a level's decision, every projected
//! triangle narrower than the level's spacing flags the samples around it.

use super::{begin, block_map_of, max_groups_x, FrameContext};
use crate::gpu::Recorder;
use crate::layout::CoverPush;
use crate::sampling::Step;
use anyhow::{Context, Result};

pub(super) fn record(rec: &mut Recorder, f: &FrameContext, step: Step, level: usize) -> Result<()> {
    let (p, t) = (f.pipelines, f.targets);
    let lv = &t.plan.levels[level];
    let (reach, fine_blocks) = block_map_of(f, level);
    let push = CoverPush {
        dims: [lv.width, lv.height],
        origin: lv.origin,
        spacing: lv.spacing,
        tri: lv.is_tri() as u32,
        reach,
        fine_blocks,
        ..Default::default()
    };
    let set = t.levels[level].cover_set.as_ref().context("cover set")?;
    begin(rec, step)?;
    let groups = triangle_groups(f.triangle_count, max_groups_x(rec));
    rec.dispatch(&p.cover, set, bytemuck::bytes_of(&push), groups);
    Ok(())
}

/// Workgroups of 64 for one invocation a triangle: along x up to the device's limit, then rows of
/// them (cover.comp numbers them row-major), so millions of triangles stay one dispatch.
pub(in crate::render) fn triangle_groups(triangles: u32, max_x: u32) -> [u32; 3] {
    let groups = triangles.div_ceil(64).max(1);
    let x = groups.min(max_x);
    [x, groups.div_ceil(x), 1]
}

#[cfg(test)]
mod tests {
    use super::triangle_groups;

    #[test]
    fn triangle_groups_cover_every_triangle_within_the_device_limit() {
        assert_eq!(triangle_groups(0, 65535), [1, 1, 1]);
        assert_eq!(triangle_groups(64, 65535), [1, 1, 1]);
        assert_eq!(triangle_groups(65, 65535), [2, 1, 1]);
        // 10M triangles: 156 250 groups, in rows of the limit.
        let [x, y, _] = triangle_groups(10_000_000, 65535);
        assert!(x <= 65535 && u64::from(x) * u64::from(y) * 64 >= 10_000_000);
        assert!(u64::from(x) * u64::from(y - 1) * 64 < 10_000_000);
    }
}
