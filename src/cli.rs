//! The command line: info, render, bench, perf, scene-info, view. Flag groups shared between
//! commands live in `cli/args.rs`; each command's code in its own file.

mod args;
mod bench;
mod render;
mod scene;
mod view;

pub use args::{FrameArgs, GpuArgs, PathArgs, SamplingArgs, TimingArgs, DEFAULT_PATH_FRAMES};
pub use bench::{BenchArgs, PerfArgs, PerfWhat};
pub use render::{frame_json, threshold_json, RenderArgs};
pub use scene::SceneArgs;
pub use view::ViewArgs;

use anyhow::Result;
use clap::{Args, Parser, Subcommand};
use std::path::PathBuf;

#[derive(Parser, Debug)]
#[command(
    name = "trisample",
    version,
    about = "Adaptive supersampling on a triangular sample grid, ray traced with Vulkan"
)]
pub struct Cli {
    #[command(subcommand)]
    pub command: Command,
}

#[derive(Subcommand, Debug)]
pub enum Command {
    /// Vulkan devices, driver, ray-query / acceleration-structure support, chosen back-end.
    Info(GpuArgs),
    /// Render one frame to a PNG.
    Render(RenderArgs),
    /// Measure the speed/accuracy trade: all methods, a τ sweep, error against a reference.
    Bench(BenchArgs),
    /// Side-by-side measurements of implementation choices (back-ends, scaling, specialisation,
    /// list vs flag tracing), each ratio from one run.
    Perf(PerfArgs),
    /// What a scene holds: meshes, triangles, materials, lights, features used and ignored.
    SceneInfo(SceneInfoArgs),
    /// Real-time viewer (keys: 1-4 method, +/- τ, [ ] levels, M sample map, B back-end, P path,
    /// F12 screenshot, Esc quit; drag orbits, wheel zooms).
    View(ViewArgs),
}

#[derive(Args, Debug, Clone)]
pub struct SceneInfoArgs {
    /// The glTF file (default: the built-in Cornell box).
    pub path: Option<PathBuf>,
    #[arg(long)]
    pub camera: Option<usize>,
    #[arg(long)]
    pub json: bool,
}

pub fn run(cli: Cli) -> Result<()> {
    match cli.command {
        Command::Info(args) => render::info(&args),
        Command::Render(args) => render::render(&args),
        Command::Bench(args) => bench::bench(&args),
        Command::Perf(args) => bench::perf(&args),
        Command::SceneInfo(a) => {
            let args = SceneArgs { scene: a.path.clone(), camera: a.camera, ..Default::default() };
            scene::scene_info(&args, a.json)
        }
        Command::View(args) => view::view(&args),
    }
}
