//! The images and buffers of one frame shape (resolution + sampling settings), laid out as
//! `sampling/memory.rs` counts them: the screen's radiance and display images; a packed colour
//! image per level above the finest; the finest level's strip; traced bits per refined level; one
//! trace list and its dispatch arguments shared by every refinement; and the descriptor sets that
//! bind them, each made by its pass's module (`passes::sets`). Capture targets (tests, sample
//! maps) add per-level decision and first-hit buffers.

use super::passes;
use super::pipelines::Pipelines;
use super::post_targets::PostTargets;
use super::scene_gpu::SceneBuffers;
use super::sets::Sets;
use super::temporal::TemporalTargets;
use crate::accel::SceneAccel;
use crate::gpu::{
    Buffer, BufferDesc, BufferUsage, DeviceLimits, Format, Gpu, Image, ImageDesc, ImageUsage, MemoryLocation,
};
use crate::layout::GpuSupportClass;
use crate::sampling::lattice::SUPPORT_CLASSES;
use crate::sampling::{bits, memory, FramePlan, Level};
use crate::setting::{LimitError, Setting};
use anyhow::{bail, Result};

/// What a level owns on the GPU.
pub(crate) struct LevelTargets {
    /// Packed colour: the whole level above the finest, the strip for the finest (None when the
    /// trace writes the screen directly).
    pub color: Option<Image>,
    /// One bit a sample: traced at this level (levels ≥ 1).
    pub traced: Option<Buffer>,
    /// One bit a sample: contrast ≥ τ (levels a finer one is decided from).
    pub flags: Option<Buffer>,
    /// One bit an 8×8 block of the finer level: a flag of this level reaches its supports
    /// (shaders/flags.glsl; levels a finer one is decided from).
    pub block_bits: Option<Buffer>,
    /// Hysteresis: the flags of the frame before (levels the plan remembers).
    pub flags_before: Option<Buffer>,
    /// Captures: (contrast bits, flag) of every sample, for levels a finer one is decided from.
    pub decisions: Option<Buffer>,
    /// Captures: first-hit data of every traced sample.
    pub hits: Option<Buffer>,
    /// Geometry-aware decisions: every sample's packed first hit (levels a finer one is decided
    /// from).
    pub geo: Option<Image>,
    /// Texture detail, nested: every sample's colour at the level's own texture footprint, which
    /// the finer level interpolates (levels a finer one is refined from).
    pub prefiltered: Option<Image>,
}

pub(crate) struct Targets {
    pub plan: FramePlan,
    pub levels: Vec<LevelTargets>,
    pub radiance: Image,
    pub display: Image,
    pub list: Option<Buffer>,
    pub args: Option<Buffer>,
    /// SUPPORT_CLASSES support classes a level (`sampling::lattice::support_table`), written at
    /// the start of each frame.
    pub support: Option<Buffer>,
    /// The baselines' own images and buffers.
    pub post: PostTargets,
    /// Temporal reuse's images.
    pub temporal: Option<TemporalTargets>,
    /// Every pass's descriptor sets for this shape.
    pub sets: Sets,
    /// Bytes of every sample store (`sampling::memory::level_bytes`).
    pub level_bytes: u64,
    /// The finest level keeps only its traced samples; the resolve computes the others from the
    /// coarser level (frames with one: all but captures, which read the whole level back).
    pub lazy_finest: bool,
    pub unused: Unused,
}

/// Bound where a pass has nothing to bind (never read or written there), one of each kind of
/// binding the passes declare.
pub(crate) struct Unused {
    pub buffer: Buffer,
    /// R32UI.
    pub image: Image,
    /// RG32UI, as a level's first hits.
    pub geo: Image,
    /// RGBA32UI, as the pixel hits.
    pub hits: Image,
}

/// What the pass modules make their sets with besides the targets: the device, the pipelines and
/// the renderer's resources that outlive a frame shape (scene, acceleration structure, uniforms,
/// counters, object keys).
pub(crate) struct Shared<'a> {
    pub gpu: &'a Gpu,
    pub pipelines: &'a Pipelines,
    pub scene: &'a SceneBuffers,
    pub accel: &'a SceneAccel,
    pub frame_ubo: &'a Buffer,
    pub counters: &'a Buffer,
    pub object_keys: &'a Buffer,
}

fn storage_buffer(gpu: &Gpu, name: &str, bytes: u64) -> Result<Buffer> {
    // Indirect usage for the dispatch arguments; transfers for resets and capture read-back.
    let usage = BufferUsage::STORAGE | BufferUsage::INDIRECT | BufferUsage::TRANSFER_SRC | BufferUsage::TRANSFER_DST;
    gpu.create_buffer(&BufferDesc::new(name, memory::buffer_bytes(bytes), usage, MemoryLocation::GpuOnly))
}

fn storage_image(gpu: &Gpu, name: &str, w: u32, h: u32, format: Format) -> Result<Image> {
    gpu.create_image(&ImageDesc {
        mip_levels: 1,
        name,
        width: w,
        height: h,
        format,
        usage: ImageUsage::STORAGE | ImageUsage::TRANSFER_SRC | ImageUsage::TRANSFER_DST,
    })
}

/// Refuses a frame the device cannot hold, naming the resource and the limit, before anything
/// is allocated.
pub(crate) fn check_limits(plan: &FramePlan, width: u32, height: u32, limits: &DeviceLimits) -> Result<()> {
    let max_side = limits.max_image_dimension_2d;
    let image = |what: String, w: u32, h: u32, texel: u64| -> Result<()> {
        if w > max_side || h > max_side {
            let problem = format!("{what} is {w}x{h}: more than this device's maxImageDimension2D ({max_side})");
            return Err(LimitError::new(problem, &[Setting::ImageSize, Setting::Supersampling]).into());
        }
        let bytes = u64::from(w) * u64::from(h) * texel;
        if bytes > limits.max_memory_allocation_size {
            bail!(
                "{what} needs {bytes} bytes: more than this device's maxMemoryAllocationSize ({})",
                limits.max_memory_allocation_size
            );
        }
        Ok(())
    };
    image("the screen".into(), width, height, 16)?;
    let n = plan.levels.len();
    for (l, level) in plan.levels.iter().enumerate() {
        // The trace list packs a sample's (i, j) into 16 bits each.
        if level.width > 65536 || level.height > 65536 {
            let problem = format!("level {l} is {}x{} samples: at most 65536 a side", level.width, level.height);
            return Err(LimitError::new(problem, &[Setting::Supersampling]).into());
        }
        if l + 1 < n {
            image(format!("level {l}"), level.width, level.height, memory::COLOR_BYTES)?;
        }
    }
    if !plan.direct {
        let what = format!("the finest level's strip (level {})", n - 1);
        image(what, plan.finest().width, plan.strip_rows, memory::COLOR_BYTES)?;
    }
    let buffer = |what: &str, bytes: u64| -> Result<()> {
        let limit = limits.max_storage_buffer_range.min(limits.max_memory_allocation_size);
        if bytes > limit {
            let problem = format!("the {what} needs {bytes} bytes: more than this device's maxStorageBufferRange / maxMemoryAllocationSize ({limit})");
            let lower = [Setting::StripSamples, Setting::Supersampling, Setting::ImageSize];
            return Err(LimitError::new(problem, &lower).into());
        }
        Ok(())
    };
    buffer("trace list", 4 * memory::list_entries(plan))?;
    for level in &plan.levels {
        buffer("traced-bit or flag buffer", 4 * bits::flag_words(level.width, level.height))?;
    }
    Ok(())
}

impl Targets {
    pub fn new(sh: &Shared, width: u32, height: u32, plan: FramePlan, capture: bool) -> Result<Targets> {
        let gpu = sh.gpu;
        check_limits(&plan, width, height, &gpu.limits)?;
        let unused = Unused {
            buffer: storage_buffer(gpu, "frame.unused", 16)?,
            image: storage_image(gpu, "frame.unused_image", 1, 1, Format::R32Uint)?,
            geo: storage_image(gpu, "frame.unused_geo", 1, 1, Format::Rg32Uint)?,
            hits: storage_image(gpu, "frame.unused_hits", 1, 1, Format::Rgba32Uint)?,
        };
        let radiance = storage_image(gpu, "screen.radiance", width, height, Format::Rgba32Float)?;
        let display = storage_image(gpu, "screen.display", width, height, Format::R32Uint)?;
        let entries = memory::list_entries(&plan);
        let list = (entries > 0).then(|| storage_buffer(gpu, "frame.trace_list", 4 * entries)).transpose()?;
        let args_bytes = memory::args_bytes(&plan);
        let args = (args_bytes > 0).then(|| storage_buffer(gpu, "frame.trace_args", args_bytes)).transpose()?;
        let refined = plan.levels.len() > 1;
        let table_bytes = (plan.levels.len() * SUPPORT_CLASSES * std::mem::size_of::<GpuSupportClass>()) as u64;
        let support = refined.then(|| storage_buffer(gpu, "frame.support_table", table_bytes)).transpose()?;
        let image = |name: &str, w: u32, h: u32, f: Format| storage_image(gpu, name, w, h, f);
        let buffer = |name: &str, bytes: u64| storage_buffer(gpu, name, bytes);
        let post = PostTargets::new(&plan, width, height, &image, &buffer)?;
        let temporal = plan.temporal.then(|| TemporalTargets::new(width, height, image)).transpose()?;
        let mut t = Targets {
            levels: Vec::new(),
            radiance,
            display,
            list,
            args,
            support,
            post,
            temporal,
            sets: Sets::default(),
            level_bytes: memory::level_bytes(&plan, width, height),
            lazy_finest: !capture && plan.lazy_finest(),
            plan,
            unused,
        };
        let n = t.plan.levels.len();
        for (l, level) in t.plan.levels.clone().iter().enumerate() {
            let lt = t.create_level(gpu, level, l + 1 == n, capture)?;
            t.levels.push(lt);
        }
        t.sets = passes::sets(sh, &t)?;
        debug_assert_eq!(t.level_bytes, t.allocated_bytes(), "level_bytes formula vs what was allocated");
        Ok(t)
    }

    /// The bytes of the sample stores as created (what `level_bytes` must equal).
    fn allocated_bytes(&self) -> u64 {
        let image = |i: &Image| u64::from(i.width) * u64::from(i.height) * i.format.texel_bytes();
        let mut bytes = image(&self.radiance) + image(&self.display);
        for lt in &self.levels {
            bytes += lt.color.as_ref().map_or(0, image) + lt.geo.as_ref().map_or(0, image);
            bytes += lt.prefiltered.as_ref().map_or(0, image);
            bytes += lt.traced.as_ref().map_or(0, |b| b.size) + lt.flags.as_ref().map_or(0, |b| b.size);
            bytes += lt.flags_before.as_ref().map_or(0, |b| b.size) + lt.block_bits.as_ref().map_or(0, |b| b.size);
        }
        bytes += self.temporal.as_ref().map_or(0, TemporalTargets::bytes);
        bytes + self.list.as_ref().map_or(0, |b| b.size) + self.args.as_ref().map_or(0, |b| b.size) + self.post.bytes()
    }

    fn create_level(&self, gpu: &Gpu, level: &Level, finest: bool, capture: bool) -> Result<LevelTargets> {
        let l = level.index;
        let samples = level.samples();
        let color = match (finest, self.plan.direct) {
            (_, true) => None,
            (true, false) => Some(storage_image(
                gpu,
                &format!("level{l}.strip"),
                level.width,
                self.plan.strip_rows,
                Format::Rg32Uint,
            )?),
            (false, false) => {
                Some(storage_image(gpu, &format!("level{l}.color"), level.width, level.height, Format::Rg32Uint)?)
            }
        };
        let bit_words = 4 * bits::words(level.width, level.height);
        let traced = (l > 0).then(|| storage_buffer(gpu, &format!("level{l}.traced"), bit_words)).transpose()?;
        let flag_bytes = 4 * bits::flag_words(level.width, level.height);
        let flags = (!finest).then(|| storage_buffer(gpu, &format!("level{l}.flags"), flag_bytes)).transpose()?;
        // A decided level's map of the finer level's blocks.
        let finer = self.plan.levels.get(l as usize + 1);
        let map_bytes = |f: &Level| 4 * bits::block_words(f.width, f.height);
        let block_bits =
            finer.map(|f| storage_buffer(gpu, &format!("level{l}.block_bits"), map_bytes(f))).transpose()?;
        let remembered = self.plan.remembered_levels().any(|r| r == l as usize);
        let flags_before =
            remembered.then(|| storage_buffer(gpu, &format!("level{l}.flags_before"), bit_words)).transpose()?;
        let decisions = (capture && !finest)
            .then(|| storage_buffer(gpu, &format!("level{l}.decisions"), samples * 8))
            .transpose()?;
        let hits = capture.then(|| storage_buffer(gpu, &format!("level{l}.hits"), samples * 16)).transpose()?;
        let coarse_image = |on: bool, what: &str| {
            (on && !finest)
                .then(|| storage_image(gpu, &format!("level{l}.{what}"), level.width, level.height, Format::Rg32Uint))
                .transpose()
        };
        let geo = coarse_image(self.plan.geometry, "geo")?;
        let prefiltered = coarse_image(self.plan.prefiltered, "prefiltered")?;
        Ok(LevelTargets { color, traced, flags, block_bits, flags_before, decisions, hits, geo, prefiltered })
    }
}
