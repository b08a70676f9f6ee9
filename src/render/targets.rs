//! The textures and buffers of one frame shape (resolution + sampling settings): per level a
//! colour and a hit texture (offset-row layout for tri), the decision, state, sample-list and
//! indirect-argument buffers, and the descriptor sets that bind them.

use super::pipelines::Pipelines;
use super::scene_gpu::SceneBuffers;
use crate::accel::SceneAccel;
use crate::gpu::{vk, Binding, Buffer, BufferDesc, DescriptorSet, Gpu, Image, ImageDesc, MemoryLocation};
use crate::layout::DispatchArgs;
use crate::sampling::{FramePlan, Level};
use anyhow::Result;

/// What a level owns on the GPU.
pub(crate) struct LevelTargets {
    pub color: Image,
    pub hit: Image,
    /// (contrast bits, flag) per sample, when a finer level is decided from this one.
    pub decision: Option<Buffer>,
    /// Per sample: interpolated, traced or reused (levels ≥ 1).
    pub state: Option<Buffer>,
    /// Packed (i, j) of the samples to trace, and the indirect dispatch for them (levels ≥ 1).
    pub list: Option<Buffer>,
    pub args: Option<Buffer>,
    pub trace_set: DescriptorSet,
    pub decide_set: Option<DescriptorSet>,
    pub refine_set: Option<DescriptorSet>,
}

pub(crate) struct Targets {
    pub plan: FramePlan,
    pub levels: Vec<LevelTargets>,
    _screen: Image,
    pub ldr: Buffer,
    pub hdr: Buffer,
    pub resolve_set: DescriptorSet,
    pub tonemap_set: DescriptorSet,
    /// Bytes of GPU memory held by the level textures and their buffers.
    pub level_bytes: u64,
    _dummy: Buffer,
}

/// The shared per-frame resources a trace set binds besides the level's own.
pub(crate) struct Shared<'a> {
    pub gpu: &'a Gpu,
    pub pipelines: &'a Pipelines,
    pub scene: &'a SceneBuffers,
    pub accel: &'a SceneAccel,
    pub frame_ubo: &'a Buffer,
    pub counters: &'a Buffer,
}

fn storage_buffer(gpu: &Gpu, name: &str, bytes: u64, location: MemoryLocation) -> Result<Buffer> {
    // Indirect usage for the dispatch arguments; transfers for clearing and capture read-back.
    let usage = vk::BufferUsageFlags::STORAGE_BUFFER
        | vk::BufferUsageFlags::INDIRECT_BUFFER
        | vk::BufferUsageFlags::TRANSFER_SRC
        | vk::BufferUsageFlags::TRANSFER_DST;
    gpu.create_buffer(&BufferDesc::new(name, bytes.max(16), usage, location))
}

fn level_image(gpu: &Gpu, name: &str, w: u32, h: u32) -> Result<Image> {
    gpu.create_image(&ImageDesc {
        mip_levels: 1,
        name,
        width: w,
        height: h,
        format: vk::Format::R32G32B32A32_SFLOAT,
        usage: vk::ImageUsageFlags::STORAGE,
    })
}

impl Targets {
    pub fn new(sh: &Shared, width: u32, height: u32, plan: FramePlan) -> Result<Targets> {
        let gpu = sh.gpu;
        let dummy = storage_buffer(gpu, "frame.unused", 16, MemoryLocation::GpuOnly)?;
        let n = plan.levels.len();
        let mut levels: Vec<LevelTargets> = Vec::with_capacity(n);
        let mut level_bytes = 0;
        for (l, level) in plan.levels.iter().enumerate() {
            let lt = create_level(sh, &dummy, level, l > 0, l + 1 < n, levels.last())?;
            level_bytes += level.samples() * (16 + 16) + lt.buffer_bytes();
            levels.push(lt);
        }
        let screen = level_image(gpu, "screen.color", width, height)?;
        let pixels = u64::from(width) * u64::from(height);
        let ldr = storage_buffer(gpu, "screen.ldr", pixels * 4, MemoryLocation::GpuToCpu)?;
        let hdr = storage_buffer(gpu, "screen.hdr", pixels * 16, MemoryLocation::GpuToCpu)?;
        let finest = &levels[n - 1].color;
        let resolve_set = gpu.create_descriptor_set(
            "resolve",
            &sh.pipelines.resolve,
            &[(0, Binding::Image(finest)), (1, Binding::Image(&screen))],
        )?;
        let tonemap_set = gpu.create_descriptor_set(
            "tonemap",
            &sh.pipelines.tonemap,
            &[(0, Binding::Image(&screen)), (1, Binding::Storage(&ldr)), (2, Binding::Storage(&hdr))],
        )?;
        Ok(Targets { plan, levels, _screen: screen, ldr, hdr, resolve_set, tonemap_set, level_bytes, _dummy: dummy })
    }
}

impl LevelTargets {
    fn buffer_bytes(&self) -> u64 {
        [&self.decision, &self.state, &self.list, &self.args].iter().filter_map(|b| b.as_ref()).map(|b| b.size).sum()
    }
}

fn create_level(
    sh: &Shared,
    dummy: &Buffer,
    level: &Level,
    refined: bool,
    decided: bool,
    coarse: Option<&LevelTargets>,
) -> Result<LevelTargets> {
    let gpu = sh.gpu;
    let l = level.index;
    let samples = level.samples();
    let color = level_image(gpu, &format!("level{l}.color"), level.width, level.height)?;
    let hit = level_image(gpu, &format!("level{l}.hit"), level.width, level.height)?;
    let buffer =
        |what: &str, bytes: u64| storage_buffer(gpu, &format!("level{l}.{what}"), bytes, MemoryLocation::GpuOnly);
    let decision = decided.then(|| buffer("decision", samples * 8)).transpose()?;
    let state = refined.then(|| buffer("state", samples * 4)).transpose()?;
    let list = refined.then(|| buffer("list", samples * 4)).transpose()?;
    let args = refined.then(|| buffer("args", std::mem::size_of::<DispatchArgs>() as u64)).transpose()?;
    // Level 0 and single-level frames trace every sample: their list bindings are never read.
    let (li, ar, st) =
        (list.as_ref().unwrap_or(dummy), args.as_ref().unwrap_or(dummy), state.as_ref().unwrap_or(dummy));
    let trace_set = trace_set(sh, &format!("level{l}.trace"), &color, &hit, li, ar, st)?;
    let decide_set = match &decision {
        Some(d) => Some(gpu.create_descriptor_set(
            &format!("level{l}.decide"),
            &sh.pipelines.decide,
            &[(0, Binding::Image(&color)), (1, Binding::Storage(d))],
        )?),
        None => None,
    };
    let refine_set = match (coarse, &state, &list, &args) {
        (Some(c), Some(st), Some(li), Some(ar)) => {
            let decision = c.decision.as_ref().expect("a refined level's coarse level is decided");
            Some(gpu.create_descriptor_set(
                &format!("level{l}.refine"),
                &sh.pipelines.refine,
                &[
                    (0, Binding::Image(&c.color)),
                    (1, Binding::Image(&c.hit)),
                    (2, Binding::Image(&color)),
                    (3, Binding::Image(&hit)),
                    (4, Binding::Storage(decision)),
                    (5, Binding::Storage(st)),
                    (6, Binding::Storage(li)),
                    (7, Binding::Storage(ar)),
                ],
            )?)
        }
        _ => None,
    };
    Ok(LevelTargets { color, hit, decision, state, list, args, trace_set, decide_set, refine_set })
}

fn trace_set(
    sh: &Shared,
    name: &str,
    color: &Image,
    hit: &Image,
    list: &Buffer,
    args: &Buffer,
    state: &Buffer,
) -> Result<DescriptorSet> {
    let sb = sh.scene;
    let textures = sb.texture_slots();
    let mut bindings = vec![
        (0, Binding::Uniform(sh.frame_ubo)),
        (5, Binding::Storage(sh.counters)),
        (6, Binding::Image(color)),
        (7, Binding::Image(hit)),
        (10, Binding::Storage(list)),
        (11, Binding::Storage(args)),
        (12, Binding::Storage(state)),
    ];
    bindings.extend(sb.bindings(&textures));
    bindings.extend(sh.accel.bindings());
    sh.gpu.create_descriptor_set(name, &sh.pipelines.trace, &bindings)
}
