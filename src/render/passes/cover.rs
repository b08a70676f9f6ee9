//! The coverage pass (`cover.comp`, `--coverage thin`): after a level's decision, every projected
//! triangle narrower than the level's spacing flags the samples around it. Its sets are made for
//! every decided level (a descriptor set, no memory), so coverage needs no targets of its own and
//! does not change a frame's shape.

use super::{block_map_of, max_groups_x, not_mine, FrameContext, Groups, PassModule};
use crate::gpu::{Binding, Recorder};
use crate::layout::CoverPush;
use crate::render::pass::PassKind;
use crate::render::pipelines::{PipelineContext, PipelineEntry};
use crate::render::sets::{SetKey, Sets};
use crate::render::targets::{Shared, Targets};
use crate::sampling::Step;
use crate::shaders;
use anyhow::{Context, Result};

pub(super) const MODULE: PassModule = PassModule { kinds: &[PassKind::Cover], pipelines, sets, record };

fn pipelines(ctx: &PipelineContext) -> Vec<PipelineEntry> {
    vec![ctx.create::<CoverPush>(PassKind::Cover, "cover", shaders::COVER, &[])]
}

fn sets(sh: &Shared, t: &Targets, sets: &mut Sets) -> Result<()> {
    let pipeline = sh.pipelines.get(PassKind::Cover)?;
    let decided = t.levels.len() - 1;
    for (l, lt) in t.levels[..decided].iter().enumerate() {
        let flags = lt.flags.as_ref().context("a decided level without its flags")?;
        let blocks = lt.block_bits.as_ref().context("a decided level without its block map")?;
        let set = sh.gpu.create_descriptor_set(
            &format!("level{l}.cover"),
            pipeline,
            &[
                ("FrameBlock", Binding::Uniform(sh.frame_ubo)),
                ("Triangles", Binding::Storage(&sh.scene.triangles)),
                ("Flags", Binding::Storage(flags)),
                ("BlockBits", Binding::Storage(blocks)),
                ("history_frames", Binding::Image(t.temporal.as_ref().map_or(&t.unused.image, |t| &t.frames))),
            ],
        )?;
        sets.add(SetKey::at(PassKind::Cover, l), set)?;
    }
    Ok(())
}

fn record(rec: &mut Recorder, f: &FrameContext, step: Step) -> Result<()> {
    let Step::Cover { level } = step else { return not_mine("coverage", step) };
    let lv = &f.targets.plan.levels[level];
    let (reach, fine_blocks) = block_map_of(f, level);
    let push = CoverPush {
        dims: [lv.width, lv.height],
        origin: lv.origin,
        spacing: lv.spacing,
        tri: lv.is_tri() as u32,
        reach,
        history: f.history_push(),
        fine_blocks,
    };
    let groups = Groups::Grid(triangle_groups(f.triangle_count, max_groups_x(rec)));
    f.dispatch(rec, step, (PassKind::Cover, level), bytemuck::bytes_of(&push), groups)
}

/// Workgroups of 64 for one invocation a triangle: along x up to the device's limit, then rows of
/// them (cover.comp numbers them row-major), so millions of triangles stay one dispatch.
fn triangle_groups(triangles: u32, max_x: u32) -> [u32; 3] {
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
