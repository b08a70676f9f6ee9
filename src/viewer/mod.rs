//! `trisample view`: a scene in a window, re-rendered every frame by the full adaptive
//! pipeline (no caching), presented through a Vulkan swapchain.
//!
//! Keys: 1–4 classic / ssaa / quad / tri, +/− τ (×1.25 / ÷1.25, 0 below a floor), [ ] levels,
//! M sample-map overlay, V traced-samples view (a GPU pass, so at full frame rate), B back-end
//! (ray query ↔ BVH), P camera path on/off, T reuse across frames, F12 screenshot, Esc quit.
//! Dragging with the left button orbits the camera around its target; the wheel zooms.
//!
//! With a camera path (`view --path`), presented frame k shows pose k mod N: the path loops
//! until Esc or `--frames`; P pauses and resumes it, dragging or the wheel pauses it.
//!
//! Each frame is rendered at the swapchain's size and tone-mapped into a device-local display
//! image that the frame's own command buffer copies into the acquired swapchain image: no pixel
//! goes through the host. Two frames are in flight; each frame's statistics (for the title) are
//! read when the frame after it is submitted. The sample-map overlay is the exception: it is
//! drawn on the host from a captured frame and uploaded (a diagnostic, not a timed path).

mod input;
mod title;

pub use input::{map_key, threshold_down, threshold_up, Action, ViewKey, ViewState};
pub use title::{format_threshold, title_text, FrameCounter, TitleStats};

use crate::bench::timing::Spread;
use crate::gpu::{
    surface_instance_extensions, swapchain_device_extensions, DeviceSelector, GpuDesc, Swapchain, ValidationLog,
    FRAMES_IN_FLIGHT,
};
use crate::image_io::Rgba8Image;
use crate::render::{BackendChoice, Finished, Readback, RenderSettings, Renderer};
use crate::sampling::{sample_map, Levels};
use crate::scene::Scene;
use crate::shaders::Backend;
use anyhow::{bail, Context as _, Result};
use raw_window_handle::{HasDisplayHandle, HasWindowHandle};
use std::path::PathBuf;
use std::sync::Arc;
use std::time::Instant;
use winit::application::ApplicationHandler;
use winit::dpi::PhysicalSize;
use winit::event::{ElementState, MouseButton, MouseScrollDelta, WindowEvent};
use winit::event_loop::{ActiveEventLoop, ControlFlow, EventLoop};
use winit::window::{Window, WindowId};

/// What the viewer shows and how (the CLI's `trisample view` fills it).
#[derive(Clone, Debug)]
pub struct ViewConfig {
    pub scene: Scene,
    pub device: DeviceSelector,
    pub validate: bool,
    /// Back-end at start (B switches).
    pub backend: BackendChoice,
    /// The first frame's settings; the window opens at its size.
    pub settings: RenderSettings,
    /// `--levels` as given: auto follows the S of whichever method the keys switch to.
    pub levels: Levels,
    /// Quit after this many presented frames.
    pub frames: Option<u64>,
    /// Write the last frame shown to this PNG on exit.
    pub screenshot: Option<PathBuf>,
    /// Test hook: resize the window a few times during the run.
    pub resize_test: bool,
    /// A camera path's poses to play, looping (`--path`).
    pub path: Option<Vec<crate::scene::Camera>>,
}

/// Window sizes the hidden `--resize-test` asks for, in turn.
const RESIZE_TEST_SIZES: [[u32; 2]; 3] = [[120, 72], [64, 100], [80, 80]];
/// Frames shown at each size before the next request.
const RESIZE_TEST_HOLD: u32 = 3;
/// Frames to wait for the window to take a requested size before giving up.
const RESIZE_TEST_PATIENCE: u32 = 100;

/// Opens the window and runs until Esc, the window closing, or `frames`.
pub fn run_view(config: ViewConfig) -> Result<()> {
    config.settings.validate()?;
    if config.frames == Some(0) {
        bail!("--frames 0: at least one frame");
    }
    let event_loop = EventLoop::new()
        .context("opening a window: no X11 display (set DISPLAY, e.g. `Xvfb :99 & export DISPLAY=:99`)")?;
    event_loop.set_control_flow(ControlFlow::Poll);
    let mut app = App::new(&config);
    event_loop.run_app(&mut app).context("the window's event loop")?;
    app.shut_down();
    if let Some(e) = app.error.take() {
        return Err(e);
    }
    let messages: u64 = app.logs.iter().map(|l| l.count()).sum();
    println!(
        "view: {} frames shown, last {}",
        app.shown,
        app.last_image.as_ref().map(|i| format!("{}x{}", i.width, i.height)).unwrap_or_else(|| "none".into())
    );
    if let Some(line) = app.timing.summary() {
        println!("{line}");
    }
    if config.validate && messages > 0 {
        bail!("the validation layer reported {messages} message(s); see the log");
    }
    Ok(())
}

/// Host wall time between presented frames against the frames' GPU time, both medians: how much
/// the host adds to what the GPU spends (the first frames, which compile shaders, are left out).
#[derive(Default)]
struct ViewTiming {
    last: Option<Instant>,
    wall_ms: Vec<f64>,
    gpu_ms: Vec<f64>,
}

/// Frames at the start whose times are not counted.
const TIMING_WARMUP: usize = 3;

impl ViewTiming {
    fn presented(&mut self, now: Instant) {
        if let Some(last) = self.last.replace(now) {
            self.wall_ms.push((now - last).as_secs_f64() * 1e3);
        }
    }

    fn summary(&self) -> Option<String> {
        let wall = self.wall_ms.get(TIMING_WARMUP..).filter(|w| !w.is_empty())?;
        let gpu = self.gpu_ms.get(TIMING_WARMUP..).filter(|g| !g.is_empty())?;
        let (w, g) = (Spread::of(wall).median, Spread::of(gpu).median);
        Some(format!(
            "view timing: {} frames, wall {w:.2} ms a frame, GPU {g:.2} ms a frame (medians), wall / GPU = {:.3}",
            wall.len(),
            w / g.max(1e-9)
        ))
    }
}

/// The renderer and the swapchain that shows its frames; the swapchain goes first.
struct Live {
    swapchain: Swapchain,
    renderer: Renderer,
}

struct ResizeTest {
    next: usize,
    pending: Option<[u32; 2]>,
    frames: u32,
}

struct App<'a> {
    config: &'a ViewConfig,
    /// The scene as loaded (the camera moves in `state`).
    scene: Scene,
    state: ViewState,
    /// Declared before `window`: the surface goes before the window it is on.
    live: Option<Live>,
    window: Option<Window>,
    /// Every device's validation log (B opens a new device).
    logs: Vec<Arc<ValidationLog>>,
    error: Option<anyhow::Error>,
    shown: u64,
    last_image: Option<Rgba8Image>,
    last_size: Option<[u32; 2]>,
    /// A frame asked to read its image back (F12, or the last frame with `--screenshot`).
    screenshot_due: bool,
    /// Where F12 writes when the frame that carries its image finishes.
    f12: bool,
    timing: ViewTiming,
    counter: FrameCounter,
    stats: Option<TitleStats>,
    title_due: bool,
    resize_test: Option<ResizeTest>,
    finished: bool,
}

impl<'a> App<'a> {
    fn new(config: &'a ViewConfig) -> App<'a> {
        let scene = config.scene.clone();
        let mut state = ViewState::new(&config.settings, scene.camera.clone()).with_levels(config.levels);
        if let Some(poses) = config.path.clone().filter(|p| !p.is_empty()) {
            state = state.with_path(poses);
        }
        App {
            config,
            state,
            scene,
            live: None,
            window: None,
            logs: Vec::new(),
            error: None,
            shown: 0,
            last_image: None,
            last_size: None,
            screenshot_due: false,
            f12: false,
            timing: ViewTiming::default(),
            counter: FrameCounter::new(Instant::now()),
            stats: None,
            title_due: true,
            resize_test: config.resize_test.then_some(ResizeTest { next: 0, pending: None, frames: 0 }),
            finished: false,
        }
    }

    fn fail(&mut self, event_loop: &ActiveEventLoop, e: anyhow::Error) {
        if self.error.is_none() {
            self.error = Some(e);
        }
        self.shut_down();
        event_loop.exit();
    }

    /// Writes `--screenshot` and tears down the GPU and the window (while the event loop's
    /// display connection is still open). Runs once.
    fn shut_down(&mut self) {
        if self.finished {
            return;
        }
        self.finished = true;
        // The frames still in flight: their statistics and the last image.
        if let Err(e) = self.finish_all() {
            self.error.get_or_insert(e);
        }
        if self.error.is_some() {
            // Leave no screenshot of a failed run.
        } else if let (Some(path), Some(image)) = (&self.config.screenshot, &self.last_image) {
            match image.save_png(path) {
                Ok(()) => eprintln!("wrote {}", path.display()),
                Err(e) => self.error = Some(e.context(format!("writing {}", path.display()))),
            }
        } else if self.config.screenshot.is_some() {
            self.error = Some(anyhow::anyhow!("--screenshot: no frame was shown"));
        }
        self.live = None;
        self.window = None;
    }

    /// Opens a device with presentation, a renderer of `scene` and a swapchain on the window.
    fn open(&mut self, choice: BackendChoice, scene: Scene) -> Result<()> {
        let window = self.window.as_ref().context("no window")?;
        let display = window.display_handle().context("the window's display")?.as_raw();
        let handle = window.window_handle().context("the window's handle")?.as_raw();
        let desc = GpuDesc {
            device: self.config.device.clone(),
            validate: self.config.validate,
            validation_self_test: false,
            discrete_memory: false,
            want_ray_query: true,
            instance_extensions: surface_instance_extensions(display)?,
            device_extensions: swapchain_device_extensions(),
        };
        let renderer = Renderer::new(&desc, choice, scene)?;
        self.logs.push(renderer.gpu().validation_log());
        let size = window.inner_size();
        // SAFETY: the window outlives `live` (dropped first in `shut_down` and by field order).
        let swapchain = unsafe { Swapchain::new(renderer.gpu(), display, handle, [size.width, size.height]) }?;
        log::info!(
            "view: {} on {}, swapchain {} {}x{} with {} images",
            renderer.backend,
            renderer.gpu().info.name,
            swapchain.format_name(),
            swapchain.extent()[0],
            swapchain.extent()[1],
            swapchain.image_count()
        );
        self.live = Some(Live { swapchain, renderer });
        self.title_due = true;
        Ok(())
    }

    /// B: the other back-end on a new device, keeping the camera; stays if the device has no
    /// ray queries.
    fn switch_backend(&mut self) -> Result<()> {
        let Some(live) = &self.live else { return Ok(()) };
        let next = match live.renderer.backend {
            Backend::RayQuery => BackendChoice::Bvh,
            Backend::Bvh if live.renderer.gpu().info.ray_query => BackendChoice::RayQuery,
            Backend::Bvh => {
                log::warn!("B: device '{}' has no ray queries; staying on bvh", live.renderer.gpu().info.name);
                return Ok(());
            }
        };
        let mut scene = live.renderer.scene().clone();
        scene.camera = self.state.camera().clone();
        self.finish_all()?;
        // The old swapchain and device go before the new ones are made on the same window.
        self.live = None;
        self.open(next, scene)
    }

    fn screenshot(&self, image: &Rgba8Image) -> Result<()> {
        let path = (0..10000)
            .map(|i| PathBuf::from(format!("trisample-view-{i:03}.png")))
            .find(|p| !p.exists())
            .context("no free screenshot name")?;
        image.save_png(&path)?;
        eprintln!("wrote {}", path.display());
        Ok(())
    }

    fn on_key(&mut self, event_loop: &ActiveEventLoop, key: ViewKey) -> Result<()> {
        match self.state.key(key) {
            Action::None => {}
            Action::Changed => self.title_due = true,
            Action::SwitchBackend => self.switch_backend()?,
            Action::Screenshot => {
                self.f12 = true;
                self.screenshot_due = true;
            }
            Action::Quit => {
                self.shut_down();
                event_loop.exit();
            }
        }
        Ok(())
    }

    /// Takes the results of a finished frame: title statistics, GPU time, a requested image.
    fn took(&mut self, f: Finished) -> Result<()> {
        let gpu_ms = f.stats.gpu_ms();
        self.timing.gpu_ms.push(gpu_ms);
        let rays_per_pixel = f.stats.rays as f64 / (f64::from(f.stats.width) * f64::from(f.stats.height)).max(1.0);
        if let Some(s) = self.counter.frame(Instant::now(), gpu_ms, rays_per_pixel) {
            self.stats = Some(s);
            self.title_due = true;
        }
        if let Some(image) = f.image {
            if std::mem::take(&mut self.f12) {
                self.screenshot(&image)?;
            }
            self.last_image = Some(image);
        }
        Ok(())
    }

    /// Finishes every frame in flight.
    fn finish_all(&mut self) -> Result<()> {
        while let Some(live) = self.live.as_mut().filter(|l| l.renderer.in_flight() > 0) {
            let f = live.renderer.finish()?;
            self.took(f)?;
        }
        Ok(())
    }

    /// Renders at the swapchain's size and presents, keeping two frames in flight.
    fn frame(&mut self, event_loop: &ActiveEventLoop) -> Result<()> {
        let Some(window) = &self.window else { return Ok(()) };
        let inner = window.inner_size();
        // The frame that used this frame's acquire semaphore (two ago) must have run.
        if let Some(live) = self.live.as_mut().filter(|l| l.renderer.in_flight() >= FRAMES_IN_FLIGHT) {
            let f = live.renderer.finish()?;
            self.took(f)?;
        }
        let Some(live) = &mut self.live else { return Ok(()) };
        live.swapchain.resize([inner.width, inner.height]);
        if live.swapchain.refresh(live.renderer.gpu()).is_err() || live.swapchain.extent().contains(&0) {
            return Ok(());
        }
        if self.state.overlay && live.renderer.in_flight() > 0 {
            // The overlay renders synchronously: let the frames in flight finish first.
            return self.finish_all();
        }
        let Some(target) = live.swapchain.acquire(live.renderer.gpu())? else { return Ok(()) };
        let [w, h] = target.extent();
        self.state.resize(w, h);
        self.state.advance_path();
        if let Some(camera) = self.state.take_camera_change() {
            live.renderer.set_camera(camera);
        }
        let settings = self.state.settings();
        let last = self.config.frames.is_some_and(|n| self.shown + 1 >= n);
        let want_image = self.screenshot_due || (last && self.config.screenshot.is_some());
        self.screenshot_due = false;
        let overlay = if self.state.overlay {
            let (frame, capture) = live.renderer.render_captured(&settings)?;
            let map = sample_map::render_map(&frame.image, &capture.level_states());
            live.renderer.submit_image(&map, &target)?;
            Some((frame.stats, map))
        } else {
            let readback = if want_image { Readback::DISPLAY } else { Readback::NONE };
            live.renderer.submit_present(&settings, &target, readback)?;
            None
        };
        live.swapchain.present(target)?;
        self.timing.presented(Instant::now());
        self.shown += 1;
        if self.last_size != Some([w, h]) {
            // One line per size change (the resize test reads them).
            println!("view: frame {} is {w}x{h}", self.shown);
            self.last_size = Some([w, h]);
        }
        if let Some((stats, map)) = overlay {
            // The host-drawn image was submitted alone: finish it now, with the captured frame's
            // statistics for the title.
            let live = self.live.as_mut().context("renderer")?;
            live.renderer.finish()?;
            self.took(Finished { stats, image: Some(map), hdr: None, history_frames: Vec::new() })?;
        }
        if self.title_due {
            if let (Some(window), Some(live)) = (&self.window, &self.live) {
                let backend = live.renderer.backend.name();
                let mut title = title_text(&settings, backend, self.state.overlay, self.stats.as_ref());
                if let Some(p) = self.state.path() {
                    let (k, n) = p.position();
                    title.push_str(&format!(" | path {}/{n}{}", k + 1, if p.playing { "" } else { " (paused)" }));
                }
                window.set_title(&title);
            }
            self.title_due = false;
        }
        self.step_resize_test([w, h])?;
        if self.config.frames.is_some_and(|n| self.shown >= n) {
            if let Some(t) = &self.resize_test {
                if t.next < RESIZE_TEST_SIZES.len() || t.pending.is_some() {
                    bail!("--resize-test: {} frames ended before every resize was seen", self.shown);
                }
            }
            self.shut_down();
            event_loop.exit();
        }
        Ok(())
    }

    fn step_resize_test(&mut self, size: [u32; 2]) -> Result<()> {
        let (Some(t), Some(window)) = (&mut self.resize_test, &self.window) else { return Ok(()) };
        t.frames += 1;
        match t.pending {
            Some(want) if want == size => {
                t.pending = None;
                t.frames = 0;
            }
            Some(want) if t.frames > RESIZE_TEST_PATIENCE => {
                bail!(
                    "--resize-test: the window is still {}x{} {} frames after asking for {}x{}",
                    size[0],
                    size[1],
                    t.frames,
                    want[0],
                    want[1]
                );
            }
            Some(_) => {}
            None if t.frames >= RESIZE_TEST_HOLD && t.next < RESIZE_TEST_SIZES.len() => {
                let [w, h] = RESIZE_TEST_SIZES[t.next];
                let _ = window.request_inner_size(PhysicalSize::new(w, h));
                t.pending = Some([w, h]);
                t.next += 1;
                t.frames = 0;
            }
            None => {}
        }
        Ok(())
    }
}

impl ApplicationHandler for App<'_> {
    fn resumed(&mut self, event_loop: &ActiveEventLoop) {
        if self.window.is_some() || self.finished {
            return;
        }
        let s = self.state.settings();
        let attrs = Window::default_attributes()
            .with_title(title_text(&s, "…", false, None))
            .with_inner_size(PhysicalSize::new(self.config.settings.width, self.config.settings.height));
        let result = event_loop.create_window(attrs).context("creating the window").and_then(|w| {
            self.window = Some(w);
            self.open(self.config.backend, self.scene.clone())
        });
        if let Err(e) = result {
            self.fail(event_loop, e);
        }
    }

    fn window_event(&mut self, event_loop: &ActiveEventLoop, _id: WindowId, event: WindowEvent) {
        if self.finished {
            return;
        }
        let result = match event {
            WindowEvent::CloseRequested => {
                self.shut_down();
                event_loop.exit();
                Ok(())
            }
            WindowEvent::Resized(size) => {
                if let Some(live) = &mut self.live {
                    live.swapchain.resize([size.width, size.height]);
                }
                Ok(())
            }
            WindowEvent::KeyboardInput { event, is_synthetic: false, .. } if event.state == ElementState::Pressed => {
                match map_key(&event.logical_key) {
                    Some(k) if !event.repeat || k.repeats() => self.on_key(event_loop, k),
                    _ => Ok(()),
                }
            }
            WindowEvent::MouseInput { state, button: MouseButton::Left, .. } => {
                self.state.mouse_button(state == ElementState::Pressed);
                Ok(())
            }
            WindowEvent::CursorMoved { position, .. } => {
                self.state.cursor_moved(position.x, position.y);
                Ok(())
            }
            WindowEvent::MouseWheel { delta, .. } => {
                let lines = match delta {
                    MouseScrollDelta::LineDelta(_, y) => y,
                    MouseScrollDelta::PixelDelta(p) => p.y as f32 / input::PIXELS_PER_LINE,
                };
                self.state.wheel(lines);
                Ok(())
            }
            WindowEvent::RedrawRequested => self.frame(event_loop),
            _ => Ok(()),
        };
        if let Err(e) = result {
            self.fail(event_loop, e);
        }
    }

    fn about_to_wait(&mut self, _event_loop: &ActiveEventLoop) {
        if let (false, Some(w)) = (self.finished, &self.window) {
            w.request_redraw();
        }
    }

    fn exiting(&mut self, _event_loop: &ActiveEventLoop) {
        self.shut_down();
    }
}
