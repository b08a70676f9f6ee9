//! Reading a frame's level images and buffers back to the host, for tests and sample maps.
//! Never part of a timed frame: a captured frame is rendered with the finest level as one strip
//! (so all of it is still there afterwards) into capture targets, whose refinement also records
//! every coarse sample's decision and whose trace passes record first hits.

use super::{groups, targets::Targets, Frame, Readback, RenderSettings, Renderer};
use crate::gpu::{Binding, Buffer, BufferDesc, BufferUsage, Format, Gpu, ImageDesc, ImageUsage, MemoryLocation};
use crate::layout::{DecidePush, STATE_INTERPOLATED, STATE_REUSED, STATE_TRACED};
use crate::sampling::geometry::{PackedGeo, MISS};
use crate::sampling::lattice::coincident;
use crate::sampling::pack::{level_detail, pack_level, unpack_level};
use crate::sampling::sample_map::LevelStates;
use crate::sampling::{bits, Lattice, Level, Metric};
use anyhow::{ensure, Context, Result};

/// One level as the frame left it.
#[derive(Clone, Debug)]
pub struct LevelCapture {
    pub level: Level,
    /// What the level image stores per sample (exposure-scaled radiance, quantized as `sampling::pack` stores it;
    /// alpha 1), row-major.
    pub color: Vec<[f32; 4]>,
    /// The texture metric: each sample's texture detail as its level image stores it (0 for
    /// untraced samples, the finest level and the other metrics), row-major.
    pub detail: Vec<f32>,
    /// First-hit data of every sample traced at this level: (distance, octahedral normal x, y,
    /// material; -1 on a miss); zeros where the sample was not traced here.
    pub hit: Vec<[f32; 4]>,
    /// Per sample STATE_* (level 0: all traced).
    pub state: Vec<u32>,
    /// Per sample (contrast, flag) when a finer level was decided from this one.
    pub decision: Option<Vec<(f32, bool)>>,
    /// Per sample, the flag bit the refinement read (the decision's, ORed with coverage's), for
    /// the levels a finer one is decided from.
    pub flags: Option<Vec<bool>>,
    /// Per sample, the forced bit beside it (a flag no colour contrast set: coverage, lost
    /// history, a geometric edge, texture detail; the straddle rule follows it), for the same
    /// levels.
    pub forced: Option<Vec<bool>>,
    /// Geometry-aware decisions: every sample's packed first hit (`sampling::geometry`), for the
    /// levels a finer one is decided from.
    pub geo: Option<Vec<PackedGeo>>,
    /// Texture detail, nested, on a textured scene: every sample's colour at the level's own
    /// texture footprint (what the finer level interpolates), as `color` is stored, for the
    /// levels a finer one is refined from.
    pub prefiltered: Option<Vec<[f32; 4]>>,
    /// The levels a finer one is decided from: the words of the finer level's block map, the 8×8
    /// blocks this level's flags reach (`sampling::bits::block_set`).
    pub block_map: Option<Vec<u32>>,
}

impl LevelCapture {
    pub fn traced(&self) -> usize {
        self.state.iter().filter(|&&s| s == STATE_TRACED).count()
    }
}

/// Every level of a frame, coarsest first.
#[derive(Clone, Debug)]
pub struct Capture {
    pub levels: Vec<LevelCapture>,
}

impl Capture {
    /// The levels as the sample map reads them.
    pub fn level_states(&self) -> Vec<LevelStates<'_>> {
        self.levels.iter().map(|l| LevelStates { level: &l.level, state: &l.state }).collect()
    }
}

fn readback(gpu: &Gpu, name: &str, bytes: u64) -> Result<Buffer> {
    gpu.create_buffer(&BufferDesc::new(name, bytes.max(16), BufferUsage::TRANSFER_DST, MemoryLocation::GpuToCpu))
}

/// Host copies of one level's GPU stores.
struct LevelReadback {
    color: Option<Buffer>,
    traced: Option<Buffer>,
    decisions: Option<Buffer>,
    flags: Option<Buffer>,
    hits: Option<Buffer>,
    geo: Option<Buffer>,
    block_map: Option<Buffer>,
    prefiltered: Option<Buffer>,
}

fn decisions_of(words: &[[u32; 2]]) -> Vec<(f32, bool)> {
    words.iter().map(|d| (f32::from_bits(d[0]), d[1] != 0)).collect()
}

impl Renderer {
    /// Renders a frame and reads back every level: colours, states, decisions and first hits.
    pub fn render_captured(&mut self, settings: &RenderSettings) -> Result<(Frame, Capture)> {
        ensure!(self.in_flight() == 0, "render_captured: {} frame(s) still in flight", self.in_flight());
        // The finest level as one strip, so it is whole after the frame.
        let mut s = settings.clone();
        s.sampling.strip_samples = u64::MAX;
        self.submit_with(&s, Readback::ALL, None, true, None)?;
        let frame = self.finish()?.into_frame()?;
        let (_, _, t) = self.targets.as_ref().context("render targets")?;
        ensure!(t.plan.direct || t.plan.strip_rows == t.plan.finest().height, "a captured frame is one strip");
        // Classic at S = 1 keeps no level image: its one level is the screen (at its exposure).
        let direct: Vec<[f32; 4]> = frame
            .hdr
            .iter()
            .map(|p| [p[0], p[1], p[2]].map(|c| c * s.exposure))
            .map(|[r, g, b]| [r, g, b, 1.0])
            .collect();
        let capture = self.capture(t, settings.sampling.lattice(), &direct)?;
        Ok((frame, capture))
    }

    fn capture(&self, t: &Targets, lattice: Lattice, direct: &[[f32; 4]]) -> Result<Capture> {
        let gpu = &self.gpu;
        let mut copies = Vec::new();
        gpu.run_once("capture", |rec| {
            rec.barrier();
            for (l, lt) in t.levels.iter().enumerate() {
                let level = &t.plan.levels[l];
                let name = |what: &str| format!("capture.level{l}.{what}");
                let image =
                    |image: Option<&crate::gpu::Image>, what: &str, texel: u64, rec: &mut crate::gpu::Recorder| {
                        image
                            .map(|image| -> Result<Buffer> {
                                let b = readback(gpu, &name(what), level.samples() * texel)?;
                                rec.copy_image_to_buffer(image, &b);
                                Ok(b)
                            })
                            .transpose()
                    };
                let color = image(lt.color.as_ref(), "color", 8, rec)?;
                let geo = image(lt.geo.as_ref(), "geo", 8, rec)?;
                let prefiltered = image(lt.prefiltered.as_ref(), "prefiltered", 8, rec)?;
                let copy =
                    |src: Option<&Buffer>, what: &str, rec: &mut crate::gpu::Recorder| -> Result<Option<Buffer>> {
                        let Some(src) = src else { return Ok(None) };
                        let dst = readback(gpu, &name(what), src.size)?;
                        rec.copy_buffer(src, &dst, src.size);
                        Ok(Some(dst))
                    };
                let traced = copy(lt.traced.as_ref(), "traced", rec)?;
                let decisions = copy(lt.decisions.as_ref(), "decisions", rec)?;
                let flags = copy(lt.flags.as_ref(), "flags", rec)?;
                let hits = copy(lt.hits.as_ref(), "hits", rec)?;
                let block_map = copy(lt.block_bits.as_ref(), "block_map", rec)?;
                copies.push(LevelReadback { color, traced, decisions, flags, hits, geo, block_map, prefiltered });
            }
            rec.barrier_to_host();
            Ok(())
        })?;
        let mut levels = Vec::new();
        for (l, (level, rb)) in t.plan.levels.iter().zip(&copies).enumerate() {
            let n = level.samples() as usize;
            let (color, detail) = match &rb.color {
                Some(b) => {
                    let words = &b.read::<[u32; 2]>()?[..n];
                    (words.iter().map(|&v| unpack_rgba(v)).collect(), words.iter().map(|&v| level_detail(v)).collect())
                }
                // Classic at S = 1 has no level image: its samples are the screen's pixels.
                None => (direct.to_vec(), vec![0.0; n]),
            };
            let hit = match &rb.hits {
                Some(b) => b.read::<[f32; 4]>()?[..n].to_vec(),
                None => vec![[0.0; 4]; n],
            };
            let state = match &rb.traced {
                Some(b) => states(level, l, &t.plan.levels, &b.read::<u32>()?, lattice),
                // Traced in full: every sample of the pattern (not an N-rooks 8 pixel's empty cells).
                None => held_states(level),
            };
            let decision = match &rb.decisions {
                Some(b) => Some(decisions_of(&b.read::<[u32; 2]>()?[..n])),
                None => None,
            };
            let (flags, forced) = match &rb.flags {
                Some(b) => {
                    let words = b.read::<u32>()?;
                    let plane = bits::words(level.width, level.height) as usize;
                    (Some(flag_states(level, &words[..plane])), Some(flag_states(level, &words[plane..])))
                }
                None => (None, None),
            };
            let geo = match &rb.geo {
                Some(b) => Some(b.read::<PackedGeo>()?[..n].to_vec()),
                None => None,
            };
            let block_map = rb.block_map.as_ref().map(|b| b.read::<u32>()).transpose()?;
            let prefiltered = match &rb.prefiltered {
                Some(b) => Some(b.read::<[u32; 2]>()?[..n].iter().map(|&v| unpack_rgba(v)).collect()),
                None => None,
            };
            levels.push(LevelCapture {
                level: *level,
                color,
                detail,
                hit,
                state,
                decision,
                flags,
                forced,
                geo,
                block_map,
                prefiltered,
            });
        }
        Ok(Capture { levels })
    }

    /// Runs the decision pass alone on a given coarse level (`colors` as level images store
    /// them: they are packed as a level on the way, so compare against `sampling::pack::quantize` of
    /// them; `geo` its packed first hits, needed for geometry and both; texture, whose detail only
    /// the trace pass writes, is refused): returns (contrast, flagged) per sample.
    pub fn gpu_decide(&self, input: &DecideInput, threshold: f32) -> Result<Vec<(f32, bool)>> {
        let DecideInput { tri, width, height, colors, geo, metric } = *input;
        let n = u64::from(width) * u64::from(height);
        ensure!(colors.len() as u64 == n, "{} colours for a {width}x{height} texture", colors.len());
        ensure!(geo.is_some() || !metric.uses_geometry(), "metric {} without hits", metric.name());
        // Texture detail comes from the trace pass; colours given here carry none.
        ensure!(!metric.uses_texture_detail(), "metric {}: the decision check takes no texture detail", metric.name());
        let gpu = &self.gpu;
        let image = |name: &str, format: Format| {
            let usage = ImageUsage::STORAGE | ImageUsage::TRANSFER_DST;
            gpu.create_image(&ImageDesc { mip_levels: 1, name, width, height, format, usage })
        };
        let coarse = image("decide_check.coarse", Format::Rg32Uint)?;
        let coarse_geo = image("decide_check.geo", Format::Rg32Uint)?;
        let mut geo_input = staging(gpu, "decide_check.geo_input", n * 8)?;
        geo_input.write(geo.unwrap_or(&vec![[MISS, 0]; n as usize]))?;
        let storage = |name: &str, bytes: u64| {
            let usage = BufferUsage::STORAGE | BufferUsage::TRANSFER_SRC | BufferUsage::TRANSFER_DST;
            gpu.create_buffer(&BufferDesc::new(name, bytes.max(16), usage, MemoryLocation::GpuOnly))
        };
        let flags = storage("decide_check.flags", 4 * bits::flag_words(width, height))?;
        // No finer level here (push.fine_blocks = 0): its block map is never written.
        let no_blocks = storage("decide_check.block_map", 16)?;
        let decisions = storage("decide_check.decisions", n * 8)?;
        let mut input = staging(gpu, "decide_check.input", n * 8)?;
        input.write(&colors.iter().map(|c| pack_level([c[0], c[1], c[2]])).collect::<Vec<[u32; 2]>>())?;
        let out = readback(gpu, "decide_check.out", n * 8)?;
        let flags_out = readback(gpu, "decide_check.flags_out", flags.size)?;
        let set = gpu.create_descriptor_set(
            "decide_check",
            self.pipelines.get(super::PassKind::Decide)?,
            &[
                ("coarse_color", Binding::Image(&coarse)),
                ("Flags", Binding::Storage(&flags)),
                ("Decisions", Binding::Storage(&decisions)),
                ("coarse_geo", Binding::Image(&coarse_geo)),
                // Read only with temporal reuse (push.history = 0 here): any R32UI image will do.
                ("history_frames", Binding::Image(&coarse)),
                // Read only with hysteresis (push.hysteresis = 0 here).
                ("FlagsBefore", Binding::Storage(&flags)),
                ("BlockBits", Binding::Storage(&no_blocks)),
            ],
        )?;
        let push = DecidePush {
            dims: [width, height],
            tri: tri as u32,
            threshold,
            record_decisions: 1,
            metric: super::metric_code(metric),
            ..Default::default()
        };
        gpu.run_once("decide_check", |rec| {
            rec.copy_buffer_to_image(&input, &coarse);
            rec.copy_buffer_to_image(&geo_input, &coarse_geo);
            rec.fill(&flags, 0);
            rec.barrier();
            rec.dispatch(
                self.pipelines.get(super::PassKind::Decide)?,
                &set,
                bytemuck::bytes_of(&push),
                groups(width, height),
            );
            rec.barrier();
            rec.copy_buffer(&decisions, &out, n * 8);
            rec.copy_buffer(&flags, &flags_out, flags.size);
            rec.barrier_to_host();
            Ok(())
        })?;
        let decided = decisions_of(&out.read::<[u32; 2]>()?[..n as usize]);
        // The flags the refinement reads agree with the recorded decisions.
        check_flags_agree(&flags_out.read::<u32>()?, &decided, width, height)?;
        Ok(decided)
    }
}

/// A coarse level for `Renderer::gpu_decide`.
#[derive(Clone, Copy)]
pub struct DecideInput<'a> {
    pub tri: bool,
    pub width: u32,
    pub height: u32,
    pub colors: &'a [[f32; 4]],
    pub geo: Option<&'a [PackedGeo]>,
    pub metric: Metric,
}

/// A host-written buffer that a pass's inputs are copied from.
fn staging(gpu: &Gpu, name: &str, bytes: u64) -> Result<Buffer> {
    gpu.create_buffer(&BufferDesc::new(name, bytes, BufferUsage::TRANSFER_SRC, MemoryLocation::CpuToGpu))
}

/// Fails at the first sample whose bit in the flag words `bits` is not its decision's flag.
fn check_flags_agree(bits: &[u32], decided: &[(f32, bool)], width: u32, height: u32) -> Result<()> {
    for j in 0..height {
        for i in 0..width {
            let k = (j * width + i) as usize;
            ensure!(
                bits::traced(bits, i, j, width) == decided[k].1,
                "flag bit of ({i}, {j}) disagrees with its decision"
            );
        }
    }
    Ok(())
}

/// Every sample's bit of a level's flag words, row-major.
fn flag_states(level: &Level, words: &[u32]) -> Vec<bool> {
    (0..level.height).flat_map(|j| (0..level.width).map(move |i| bits::traced(words, i, j, level.width))).collect()
}

fn unpack_rgba(v: [u32; 2]) -> [f32; 4] {
    let [r, g, b] = unpack_level(v);
    [r, g, b, 1.0]
}

/// STATE_* of every sample of level `l` from its traced bits; reused where a nested lattice puts
/// a coarse sample at the very position.
fn held_states(level: &Level) -> Vec<u32> {
    let held = |i: u32, j: u32| level.holds(i as i32, j as i32);
    (0..level.height)
        .flat_map(|j| (0..level.width).map(move |i| (i, j)))
        .map(|(i, j)| if held(i, j) { STATE_TRACED } else { STATE_INTERPOLATED })
        .collect()
}

fn states(level: &Level, l: usize, levels: &[Level], traced: &[u32], lattice: Lattice) -> Vec<u32> {
    let mut out = Vec::with_capacity(level.samples() as usize);
    for j in 0..level.height {
        for i in 0..level.width {
            let s = if bits::traced(traced, i, j, level.width) {
                STATE_TRACED
            } else if lattice == Lattice::Nested
                && l > 0
                && coincident(level, &levels[l - 1], i as i32, j as i32).is_some()
            {
                STATE_REUSED
            } else {
                STATE_INTERPOLATED
            };
            out.push(s);
        }
    }
    out
}
