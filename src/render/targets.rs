//! The images and buffers of one frame shape (resolution + sampling settings), laid out as
//! `sampling/memory.rs` counts them: the screen's radiance and display images; a packed colour
//! image per level above the finest; the finest level's strip; traced bits per refined level; one
//! trace list and its dispatch arguments shared by every refinement; and the descriptor sets that
//! bind them. Capture targets (tests, sample maps) add per-level decision and first-hit buffers.

use super::pipelines::Pipelines;
use super::post_targets::{PostTargets, Screen};
use super::scene_gpu::SceneBuffers;
use super::temporal::TemporalTargets;
use crate::accel::SceneAccel;
use crate::gpu::{
    Binding, Buffer, BufferDesc, BufferUsage, DescriptorSet, DeviceLimits, Format, Gpu, Image, ImageDesc, ImageUsage,
    MemoryLocation,
};
use crate::layout::GpuSupportClass;
use crate::sampling::lattice::SUPPORT_CLASSES;
use crate::sampling::{bits, memory, FramePlan, Level};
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
    pub trace_set: DescriptorSet,
    pub decide_set: Option<DescriptorSet>,
    /// Coverage for thin features: the scene's triangles and this level's flags.
    pub cover_set: Option<DescriptorSet>,
    pub refine_set: Option<DescriptorSet>,
    /// Captures: (contrast bits, flag) of every sample, for levels a finer one is decided from.
    pub decisions: Option<Buffer>,
    /// Captures: first-hit data of every traced sample.
    pub hits: Option<Buffer>,
    /// Geometry-aware decisions: every sample's packed first hit (levels a finer one is decided
    /// from).
    pub geo: Option<Image>,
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
    /// The baselines' own images, buffers and sets.
    pub post: PostTargets,
    /// Temporal reuse's images and set.
    pub temporal: Option<TemporalTargets>,
    pub resolve_set: Option<DescriptorSet>,
    /// Bytes of every sample store (`sampling::memory::level_bytes`).
    pub level_bytes: u64,
    /// The finest level keeps only its traced samples; the resolve computes the others from the
    /// coarser level (frames with one: all but captures, which read the whole level back).
    pub lazy_finest: bool,
    /// Bound where a pass has nothing to bind (never read or written there).
    _dummy_buffer: Buffer,
    _dummy_image: Image,
    _dummy_geo: Image,
    _dummy_hits: Image,
}

/// What one level's trace pass writes besides the screen.
struct TraceOutputs<'a> {
    color: Option<&'a Image>,
    traced: Option<&'a Buffer>,
    hits: Option<&'a Buffer>,
    geo: Option<&'a Image>,
}

/// The shared per-frame resources a trace set binds besides the level's own.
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
            bail!("{what} is {w}x{h}: more than this device's maxImageDimension2D ({max_side}); lower --width/--height or --ss");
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
            bail!("level {l} is {}x{} samples: at most 65536 a side; lower --ss", level.width, level.height);
        }
        if l + 1 < n {
            image(format!("level {l}"), level.width, level.height, 4)?;
        }
    }
    if !plan.direct {
        image(format!("the finest level's strip (level {})", n - 1), plan.finest().width, plan.strip_rows, 4)?;
    }
    let buffer = |what: &str, bytes: u64| -> Result<()> {
        let limit = limits.max_storage_buffer_range.min(limits.max_memory_allocation_size);
        if bytes > limit {
            bail!("the {what} needs {bytes} bytes: more than this device's maxStorageBufferRange / maxMemoryAllocationSize ({limit}); lower --strip-samples, --ss or the size");
        }
        Ok(())
    };
    buffer("trace list", 4 * memory::list_entries(plan))?;
    for level in &plan.levels {
        buffer("traced-bit or flag buffer", 4 * bits::words(level.width, level.height))?;
    }
    Ok(())
}

impl Targets {
    pub fn new(sh: &Shared, width: u32, height: u32, plan: FramePlan, capture: bool) -> Result<Targets> {
        let gpu = sh.gpu;
        check_limits(&plan, width, height, &gpu.limits)?;
        let dummy_buffer = storage_buffer(gpu, "frame.unused", 16)?;
        let dummy_image = storage_image(gpu, "frame.unused_image", 1, 1, Format::R32Uint)?;
        let dummy_geo = storage_image(gpu, "frame.unused_geo", 1, 1, Format::Rg32Uint)?;
        let dummy_hits = storage_image(gpu, "frame.unused_hits", 1, 1, Format::Rgba32Uint)?;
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
            resolve_set: None,
            level_bytes: memory::level_bytes(&plan, width, height),
            lazy_finest: !capture && plan.lazy_finest(),
            plan,
            _dummy_buffer: dummy_buffer,
            _dummy_image: dummy_image,
            _dummy_geo: dummy_geo,
            _dummy_hits: dummy_hits,
        };
        let n = t.plan.levels.len();
        for (l, level) in t.plan.levels.clone().iter().enumerate() {
            let lt = t.create_level(sh, level, l + 1 == n, capture)?;
            t.levels.push(lt);
        }
        t.make_level_sets(sh)?;
        let screen =
            Screen { radiance: &t.radiance, display: &t.display, list: t.list.as_ref(), args: t.args.as_ref() };
        let mut post = std::mem::replace(&mut t.post, PostTargets::empty());
        post.make_sets(gpu, sh.pipelines, &t.plan, &screen)?;
        t.post = post;
        if let Some(temporal) = t.temporal.as_mut() {
            temporal.make_set(gpu, sh.pipelines, sh.frame_ubo, &t.radiance, &t.display)?;
        }
        if !t.plan.direct {
            t.resolve_set = Some(t.make_resolve_set(sh)?);
        }
        debug_assert_eq!(t.level_bytes, t.allocated_bytes(), "level_bytes formula vs what was allocated");
        Ok(t)
    }

    /// The sets that tie neighbouring levels together, once every level exists: decision and
    /// coverage on each level a finer one is decided from, refinement on each finer one.
    fn make_level_sets(&mut self, sh: &Shared) -> Result<()> {
        let n = self.plan.levels.len();
        for l in 0..n - 1 {
            let set = self.decide_set(sh, l)?;
            self.levels[l].decide_set = Some(set);
            let set = self.cover_set(sh, l)?;
            self.levels[l].cover_set = Some(set);
        }
        for l in 1..n {
            let set = self.refine_set(sh, l)?;
            self.levels[l].refine_set = Some(set);
        }
        Ok(())
    }

    /// The resolve's set: the finest level's strip onto the screen (frames with a strip).
    fn make_resolve_set(&self, sh: &Shared) -> Result<DescriptorSet> {
        let n = self.levels.len();
        let strip = self.levels[n - 1].color.as_ref().expect("the finest level has a strip");
        // A lazy finest level's untraced samples come from the coarser level.
        let coarse = (n > 1).then(|| self.levels[n - 2].color.as_ref()).flatten();
        let traced = self.levels[n - 1].traced.as_ref();
        sh.gpu.create_descriptor_set(
            "resolve",
            &sh.pipelines.resolve,
            &[
                ("fine_color", Binding::Image(strip)),
                ("screen_radiance", Binding::Image(&self.radiance)),
                ("screen_display", Binding::Image(&self.display)),
                ("coarse_color", Binding::Image(coarse.unwrap_or(&self._dummy_image))),
                ("Traced", Binding::Storage(traced.unwrap_or(&self._dummy_buffer))),
                ("SupportTable", Binding::Storage(self.support.as_ref().unwrap_or(&self._dummy_buffer))),
            ],
        )
    }

    /// The bytes of the sample stores as created (what `level_bytes` must equal).
    fn allocated_bytes(&self) -> u64 {
        let image = |i: &Image| u64::from(i.width) * u64::from(i.height) * i.format.texel_bytes();
        let mut bytes = image(&self.radiance) + image(&self.display);
        for lt in &self.levels {
            bytes += lt.color.as_ref().map_or(0, image) + lt.geo.as_ref().map_or(0, image);
            bytes += lt.traced.as_ref().map_or(0, |b| b.size) + lt.flags.as_ref().map_or(0, |b| b.size);
            bytes += lt.flags_before.as_ref().map_or(0, |b| b.size) + lt.block_bits.as_ref().map_or(0, |b| b.size);
        }
        bytes += self.temporal.as_ref().map_or(0, TemporalTargets::bytes);
        bytes + self.list.as_ref().map_or(0, |b| b.size) + self.args.as_ref().map_or(0, |b| b.size) + self.post.bytes()
    }

    fn create_level(&self, sh: &Shared, level: &Level, finest: bool, capture: bool) -> Result<LevelTargets> {
        let gpu = sh.gpu;
        let l = level.index;
        let samples = level.samples();
        let color = match (finest, self.plan.direct) {
            (_, true) => None,
            (true, false) => Some(storage_image(
                gpu,
                &format!("level{l}.strip"),
                level.width,
                self.plan.strip_rows,
                Format::R32Uint,
            )?),
            (false, false) => {
                Some(storage_image(gpu, &format!("level{l}.color"), level.width, level.height, Format::R32Uint)?)
            }
        };
        let bit_words = 4 * bits::words(level.width, level.height);
        let traced = (l > 0).then(|| storage_buffer(gpu, &format!("level{l}.traced"), bit_words)).transpose()?;
        let flags = (!finest).then(|| storage_buffer(gpu, &format!("level{l}.flags"), bit_words)).transpose()?;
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
        let geo = (self.plan.geometry && !finest)
            .then(|| storage_image(gpu, &format!("level{l}.geo"), level.width, level.height, Format::Rg32Uint))
            .transpose()?;
        let outputs =
            TraceOutputs { color: color.as_ref(), traced: traced.as_ref(), hits: hits.as_ref(), geo: geo.as_ref() };
        let trace_set = self.trace_set(sh, l, &outputs)?;
        Ok(LevelTargets {
            color,
            traced,
            flags,
            block_bits,
            flags_before,
            trace_set,
            decide_set: None,
            cover_set: None,
            refine_set: None,
            decisions,
            hits,
            geo,
        })
    }

    fn trace_set(&self, sh: &Shared, l: u32, out: &TraceOutputs) -> Result<DescriptorSet> {
        let dummy = &self._dummy_buffer;
        let textures = sh.scene.texture_slots();
        let mut bindings = sh.scene.bindings(&textures);
        bindings.extend(sh.accel.bindings());
        let screen = Screen { radiance: &self.radiance, display: &self.display, list: None, args: None };
        let (out_radiance, out_display) = self.post.trace_outputs(&screen);
        bindings.extend([
            ("FrameBlock", Binding::Uniform(sh.frame_ubo)),
            ("CounterBlock", Binding::Storage(sh.counters)),
            ("level_color", Binding::Image(out.color.unwrap_or(&self._dummy_image))),
            ("level_geo", Binding::Image(out.geo.unwrap_or(&self._dummy_geo))),
            ("ObjectKeys", Binding::Storage(sh.object_keys)),
            ("pixel_hits", Binding::Image(self.temporal.as_ref().map_or(&self._dummy_hits, |t| &t.hits_now))),
            ("screen_radiance", Binding::Image(out_radiance)),
            ("screen_display", Binding::Image(out_display)),
            ("Samples", Binding::Storage(self.post.samples.as_ref().unwrap_or(dummy))),
            ("List", Binding::Storage(self.list.as_ref().unwrap_or(dummy))),
            ("Args", Binding::Storage(self.args.as_ref().unwrap_or(dummy))),
            ("Traced", Binding::Storage(out.traced.unwrap_or(dummy))),
            ("Hits", Binding::Storage(out.hits.unwrap_or(dummy))),
        ]);
        sh.gpu.create_descriptor_set(&format!("level{l}.trace"), &sh.pipelines.trace, &bindings)
    }

    fn decide_set(&self, sh: &Shared, l: usize) -> Result<DescriptorSet> {
        let lt = &self.levels[l];
        sh.gpu.create_descriptor_set(
            &format!("level{l}.decide"),
            &sh.pipelines.decide,
            &[
                ("coarse_color", Binding::Image(lt.color.as_ref().expect("a decided level has a colour image"))),
                ("Flags", Binding::Storage(lt.flags.as_ref().expect("a decided level has flags"))),
                ("Decisions", Binding::Storage(lt.decisions.as_ref().unwrap_or(&self._dummy_buffer))),
                ("coarse_geo", Binding::Image(lt.geo.as_ref().unwrap_or(&self._dummy_geo))),
                ("history_frames", Binding::Image(self.temporal.as_ref().map_or(&self._dummy_image, |t| &t.frames))),
                ("FlagsBefore", Binding::Storage(lt.flags_before.as_ref().unwrap_or(&self._dummy_buffer))),
                ("BlockBits", Binding::Storage(lt.block_bits.as_ref().expect("a decided level has a block map"))),
            ],
        )
    }

    /// Made for every decided level (a descriptor set, no memory), so `--coverage` needs no
    /// targets of its own and does not change a frame's shape.
    fn cover_set(&self, sh: &Shared, l: usize) -> Result<DescriptorSet> {
        let flags = self.levels[l].flags.as_ref().expect("a decided level has flags");
        let blocks = self.levels[l].block_bits.as_ref().expect("a decided level has a block map");
        sh.gpu.create_descriptor_set(
            &format!("level{l}.cover"),
            &sh.pipelines.cover,
            &[
                ("FrameBlock", Binding::Uniform(sh.frame_ubo)),
                ("Triangles", Binding::Storage(&sh.scene.triangles)),
                ("Flags", Binding::Storage(flags)),
                ("BlockBits", Binding::Storage(blocks)),
            ],
        )
    }

    fn refine_set(&self, sh: &Shared, l: usize) -> Result<DescriptorSet> {
        let (coarse, fine) = (&self.levels[l - 1], &self.levels[l]);
        fn need<'b>(b: Option<&'b Buffer>, l: usize, what: &str) -> Result<&'b Buffer> {
            b.ok_or_else(|| anyhow::anyhow!("level {l}: a refined level without its {what}"))
        }
        sh.gpu.create_descriptor_set(
            &format!("level{l}.refine"),
            &sh.pipelines.refine,
            &[
                ("coarse_color", Binding::Image(coarse.color.as_ref().expect("a coarse level has a colour image"))),
                ("fine_color", Binding::Image(fine.color.as_ref().expect("a refined level has a colour image"))),
                ("Flags", Binding::Storage(need(coarse.flags.as_ref(), l, "coarse level's flags")?)),
                ("Traced", Binding::Storage(need(fine.traced.as_ref(), l, "traced bits")?)),
                ("List", Binding::Storage(need(self.list.as_ref(), l, "trace list")?)),
                ("Args", Binding::Storage(need(self.args.as_ref(), l, "dispatch arguments")?)),
                ("SupportTable", Binding::Storage(need(self.support.as_ref(), l, "support table")?)),
                ("coarse_geo", Binding::Image(coarse.geo.as_ref().unwrap_or(&self._dummy_geo))),
                ("fine_geo", Binding::Image(fine.geo.as_ref().unwrap_or(&self._dummy_geo))),
                ("BlockBits", Binding::Storage(need(coarse.block_bits.as_ref(), l, "coarse level's block map")?)),
            ],
        )
    }
}
