//! `trisample view`: the command line of the real-time viewer (`viewer/`).

use super::args::{FrameArgs, PathArgs, SamplingArgs};
use super::scene::SceneArgs;
use crate::gpu::DeviceSelector;
use crate::render::{RenderSettings, View};
use crate::viewer::ViewConfig;
use anyhow::Result;
use clap::Args;
use std::path::PathBuf;

/// `trisample view` options.
#[derive(Args, Debug, Clone)]
pub struct ViewArgs {
    #[command(flatten)]
    pub scene: SceneArgs,
    /// GPU to use: an index from `trisample info`, or part of its name.
    #[arg(long, default_value = "auto")]
    pub device: DeviceSelector,
    /// Enable VK_LAYER_KHRONOS_validation (with synchronization validation); exit non-zero if it
    /// reports anything.
    #[arg(long)]
    pub validate: bool,
    /// Back-end at start (B switches), initial window size (frames render at the window's size).
    #[command(flatten)]
    pub frame: FrameArgs,
    /// Sampling at start (1–4 switch the method, + and − τ, [ and ] the levels).
    #[command(flatten)]
    pub sampling: SamplingArgs,
    /// What the window shows at start: the image, or the traced-samples view (V switches;
    /// `render --view`).
    #[arg(long, value_enum, default_value_t = View::Image)]
    pub view: View,
    /// Quit after this many presented frames.
    #[arg(long)]
    pub frames: Option<u64>,
    /// Write the last frame shown to this PNG on exit.
    #[arg(long)]
    pub screenshot: Option<PathBuf>,
    /// Test hook: resize the window a few times during the run.
    #[arg(long, hide = true)]
    pub resize_test: bool,
    /// Play a camera path, looping (P pauses and resumes; dragging or the wheel pauses).
    #[command(flatten)]
    pub path: PathArgs,
}

/// Frames `view` plays a path file over when `--path-frames` is not given.
pub const VIEW_PATH_FILE_FRAMES: usize = 120;

pub fn view(args: &ViewArgs) -> Result<()> {
    let scene = args.scene.load_scene(args.frame.exposure)?;
    let sampling = args.sampling.clone().fit_levels(args.frame.width, args.frame.height);
    let mut settings = RenderSettings { view: args.view, ..args.frame.settings(sampling.settings()?) };
    settings.exposure = super::scene::choose_exposure(args.frame.exposure, &scene);
    let path = match args.path.camera_path(&scene.camera, |p| p.period().unwrap_or(VIEW_PATH_FILE_FRAMES))? {
        Some((path, frames)) => Some(path.poses(frames)?),
        None => None,
    };
    let config = ViewConfig {
        scene,
        device: args.device.clone(),
        validate: args.validate,
        backend: args.frame.backend,
        settings,
        levels: args.sampling.levels,
        frames: args.frames,
        screenshot: args.screenshot.clone(),
        resize_test: args.resize_test,
        path,
    };
    crate::viewer::run_view(config)
}
