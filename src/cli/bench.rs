//! `trisample bench` (the speed/accuracy sweep) and `trisample perf` (side-by-side
//! measurements of implementation choices).

use super::args::{named, FrameArgs, GpuArgs, TimingArgs};
use super::scene::SceneArgs;
use crate::render::Renderer;
use crate::sampling::{Lattice, Rule, SamplingSettings, TraceMode};
use anyhow::Result;
use clap::Args;
use std::path::PathBuf;

#[derive(Args, Debug, Clone)]
pub struct BenchArgs {
    #[command(flatten)]
    pub gpu: GpuArgs,
    #[command(flatten)]
    pub scene: SceneArgs,
    #[command(flatten)]
    pub frame: FrameArgs,
    #[command(flatten)]
    pub timing: TimingArgs,
    /// S of ssaa and of the adaptive methods.
    #[arg(long, default_value_t = 2)]
    pub ss: u32,
    /// Supersampling factor of the reference (SSAA F×F).
    #[arg(long, default_value_t = 8)]
    pub reference_ss: u32,
    /// The τ sweep, comma-separated ("inf" allowed).
    #[arg(long, value_delimiter = ',', default_value = "0,0.005,0.01,0.02,0.05,0.1,0.2,inf")]
    pub thresholds: Vec<f32>,
    /// Levels of the adaptive methods, comma-separated.
    #[arg(long, value_delimiter = ',', default_value = "3")]
    pub levels: Vec<u32>,
    /// Decision rules to sweep, comma-separated.
    #[arg(long, value_parser = named(&Rule::ALL, Rule::name), value_delimiter = ',', default_value = "parent,support")]
    pub rules: Vec<Rule>,
    #[arg(long, value_parser = named(&Lattice::ALL, Lattice::name), default_value = "nested")]
    pub lattice: Lattice,
    #[arg(long, value_parser = named(&TraceMode::ALL, TraceMode::name), default_value = "list")]
    pub trace_mode: TraceMode,
    #[arg(long, default_value = "results")]
    pub out_dir: PathBuf,
    /// Where reference images are cached (default: $TRISAMPLE_CACHE or ~/.cache/trisample).
    #[arg(long)]
    pub cache_dir: Option<PathBuf>,
    /// No progress bar.
    #[arg(long)]
    pub quiet: bool,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub enum PerfWhat {
    /// Rays/s of the two trace back-ends on the Cornell box (classic).
    Backends,
    /// BVH/AS build time and trace rate at 10k, 100k and 1M triangles, both back-ends.
    Scaling,
    /// Pipelines specialised to the Cornell box's materials vs generic ones.
    Specialise,
    /// Refined levels traced from a compacted list vs a thread per sample.
    Compaction,
    /// Per-pass GPU time, non-trace share, level memory and sample-store traffic of classic,
    /// ssaa and quad/tri at τ = 0, 0.05, 0.2 (Cornell box).
    Overhead,
}

#[derive(Args, Debug, Clone)]
pub struct PerfArgs {
    #[arg(value_enum)]
    pub what: PerfWhat,
    #[command(flatten)]
    pub gpu: GpuArgs,
    #[command(flatten)]
    pub frame: FrameArgs,
    #[command(flatten)]
    pub timing: TimingArgs,
    /// Triangle counts for `scaling`.
    #[arg(long, value_delimiter = ',', default_value = "10000,100000,1000000")]
    pub triangles: Vec<usize>,
    /// τ values for `compaction`.
    #[arg(long, value_delimiter = ',', default_value = "0.01,0.05,0.2")]
    pub thresholds: Vec<f32>,
    #[arg(long, default_value_t = 3)]
    pub levels: u32,
}

pub fn bench(a: &BenchArgs) -> Result<()> {
    use crate::bench::{output, run_bench, BenchSettings};
    if a.thresholds.iter().any(|t| t.is_nan() || *t < 0.0) {
        anyhow::bail!("--thresholds {:?}: every τ must be >= 0 (inf allowed)", a.thresholds);
    }
    a.timing.validate()?;
    let frame = a.frame.settings(SamplingSettings {
        ss: a.ss,
        lattice: a.lattice,
        trace_mode: a.trace_mode,
        ..SamplingSettings::default()
    });
    frame.validate()?;
    let settings = BenchSettings {
        frame,
        frames: a.timing.frames,
        warmup: a.timing.warmup,
        reference_ss: a.reference_ss,
        thresholds: a.thresholds.clone(),
        levels: a.levels.clone(),
        rules: a.rules.clone(),
        lattice: a.lattice,
        out_dir: a.out_dir.clone(),
        cache_dir: a.cache_dir.clone().unwrap_or_else(crate::bench::reference::default_cache_dir),
    };
    let mut renderer = Renderer::new(&a.gpu.desc(), a.frame.backend, a.scene.load_scene()?)?;
    let report = run_bench(&mut renderer, &settings, !a.quiet && !a.gpu.json)?;
    if a.gpu.json {
        println!("{}", serde_json::to_string_pretty(&report)?);
    } else {
        println!(
            "{} ({}), back-end {}, {}x{}, {} frames after {} warm-up",
            report.device,
            report.driver,
            report.backend,
            a.frame.width,
            a.frame.height,
            a.timing.frames,
            a.timing.warmup
        );
        print!("{}", output::table(&report.runs));
        println!("\nequal quality against ssaa S={}:", a.ss);
        print!("{}", output::equal_quality_table(&report.equal_quality));
        println!("wrote {}/results.json, results.csv, tradeoff.png/svg, tradeoff_psnr.png/svg", a.out_dir.display());
    }
    Ok(())
}

pub fn perf(a: &PerfArgs) -> Result<()> {
    use crate::bench::perf;
    a.timing.validate()?;
    let s = a.frame.settings(SamplingSettings { levels: a.levels, ..SamplingSettings::default() });
    s.validate()?;
    let desc = a.gpu.desc();
    let rows = match a.what {
        PerfWhat::Overhead => return overhead(a, &s),
        PerfWhat::Backends => perf::backends(&desc, &s, a.timing.warmup, a.timing.frames)?,
        PerfWhat::Scaling => perf::scaling(&desc, &s, &a.triangles, a.timing.warmup, a.timing.frames)?,
        PerfWhat::Specialise => perf::specialise(&desc, &s, a.timing.warmup, a.timing.frames)?,
        PerfWhat::Compaction => perf::compaction(&desc, &s, &a.thresholds, a.timing.warmup, a.timing.frames)?,
    };
    if a.gpu.json {
        println!("{}", serde_json::to_string_pretty(&rows)?);
    } else {
        print!("{}", perf::table(&rows));
    }
    Ok(())
}

fn overhead(a: &PerfArgs, s: &crate::render::RenderSettings) -> Result<()> {
    use crate::bench::overhead;
    let rows = overhead::overhead(&a.gpu.desc(), s, a.timing.warmup, a.timing.frames)?;
    if a.gpu.json {
        println!("{}", serde_json::to_string_pretty(&rows)?);
    } else {
        print!("{}", overhead::table(&rows));
    }
    Ok(())
}
