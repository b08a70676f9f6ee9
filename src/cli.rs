//! The command line: info, render, bench, perf, scene-info, view, generate. Flag groups shared between
//! commands live in `cli/args.rs`; each command's code in its own file.

mod args;
mod bench;
mod errors;
mod render;
pub mod render_json;
mod scene;
mod view;

pub use args::{FrameArgs, GpuArgs, PathArgs, SamplingArgs, TimingArgs, DEFAULT_PATH_FRAMES};
pub use bench::{BenchArgs, PerfArgs, PerfWhat};
pub use errors::{describe_error, flag};
pub use render::RenderArgs;
pub use render_json::FrameRecord;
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
    /// Boxed: its sweep lists make it much the largest variant.
    Bench(Box<BenchArgs>),
    /// Side-by-side measurements of implementation choices (back-ends, scaling, specialisation,
    /// list vs flag tracing), each ratio from one run.
    Perf(PerfArgs),
    /// What a scene holds: meshes, triangles, materials, lights, features used and ignored.
    SceneInfo(SceneInfoArgs),
    /// Real-time viewer (keys: 1-4 method, +/- τ, [ ] levels, M sample map, B back-end, P path,
    /// F12 screenshot, Esc quit; drag orbits, wheel zooms).
    View(ViewArgs),
    /// Write a generated scene as glTF (.gltf or .glb).
    Generate(GenerateArgs),
}

/// Scenes `trisample generate` writes.
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub enum GeneratedScene {
    /// The Cornell box.
    Cornell,
    /// The paper's figure 2: checkerboard, mirror and glass spheres, glossy cube, sky.
    Checker,
    /// A scaling scene of --triangles triangles.
    Heavy,
    /// The Sponza-class benchmark interior: ~262k triangles, textures, a normal map,
    /// alpha-masked foliage, a sun and five lanterns.
    Interior,
}

#[derive(Args, Debug, Clone)]
pub struct GenerateArgs {
    pub which: GeneratedScene,
    /// Triangles of the heavy scene.
    #[arg(long, default_value_t = 1_000_000)]
    pub triangles: usize,
    /// Output file (.glb: binary; .gltf: JSON with its buffer embedded or beside it).
    #[arg(long)]
    pub out: PathBuf,
}

#[derive(Args, Debug, Clone)]
pub struct SceneInfoArgs {
    /// The glTF file (default: the built-in Cornell box).
    pub path: Option<PathBuf>,
    #[arg(long)]
    pub camera: Option<usize>,
    /// The file's scene to describe (glTF `scenes[N]`).
    #[arg(long)]
    pub scene_index: Option<usize>,
    /// Lights the description assumes (as `render --lights`).
    #[arg(long, value_enum, default_value = "auto")]
    pub lights: crate::scene::LightsChoice,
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
            let args = SceneArgs {
                scene: a.path.clone(),
                camera: a.camera,
                scene_index: a.scene_index,
                lights: a.lights,
                ..Default::default()
            };
            scene::scene_info(&args, a.json)
        }
        Command::View(args) => view::view(&args),
        Command::Generate(a) => {
            use crate::scene;
            let s = match a.which {
                GeneratedScene::Cornell => scene::cornell_box(),
                GeneratedScene::Checker => scene::checker_scene(),
                GeneratedScene::Heavy => scene::heavy_scene(a.triangles),
                GeneratedScene::Interior => scene::interior_scene(),
            };
            scene::write_gltf(&s, &a.out)?;
            let info = scene::scene_info(&s, &[]);
            eprintln!("wrote {} ({} triangles, {} textures)", a.out.display(), info.triangles, s.textures.len());
            Ok(())
        }
    }
}
