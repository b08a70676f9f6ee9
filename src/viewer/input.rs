//! Keys and mouse mapped onto a pure `ViewState`: the settings of the next frame and the camera,
//! testable without a window.

use crate::render::{RenderSettings, View};
use crate::sampling::levels::max_levels;
use crate::sampling::{Finest, Levels, Method, SamplingParams};
use crate::scene::Camera;
use glam::{Quat, Vec3};
use winit::keyboard::{Key, NamedKey};

/// τ changes by this factor per key press.
pub const THRESHOLD_STEP: f32 = 1.25;
/// Below this, τ ÷ 1.25 snaps to 0 (and τ × 1.25 from 0 starts here), so 0 is reachable.
pub const THRESHOLD_FLOOR: f32 = 0.002;
/// τ × 1.25 stops here (contrasts are well below it: the same as ∞ in practice).
pub const THRESHOLD_MAX: f32 = 16.0;
/// Orbit speed, radians per pixel of mouse drag.
pub const ORBIT_RADIANS_PER_PIXEL: f32 = 0.01;
/// The distance to the target changes by this factor per wheel line (scrolling up zooms in).
pub const ZOOM_PER_LINE: f32 = 0.9;
/// Wheel pixel deltas per line.
pub const PIXELS_PER_LINE: f32 = 40.0;
/// The eye stays this far (radians) from the up axis through the target.
const POLE_MARGIN: f32 = 0.02;

/// What a key means to the viewer.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ViewKey {
    Method(Method),
    ThresholdUp,
    ThresholdDown,
    LevelsUp,
    LevelsDown,
    ToggleOverlay,
    SwitchBackend,
    /// P: pause or resume the camera path (`view --path`).
    TogglePath,
    /// T: reuse across frames on or off (`--temporal`).
    ToggleTemporal,
    /// V: the traced-samples view on or off (frames that refine).
    ToggleTracedView,
    Screenshot,
    Quit,
}

impl ViewKey {
    /// Whether a held key's auto-repeat should act again (steps do, toggles do not).
    pub fn repeats(self) -> bool {
        matches!(self, ViewKey::ThresholdUp | ViewKey::ThresholdDown | ViewKey::LevelsUp | ViewKey::LevelsDown)
    }
}

/// The viewer's key bindings: 1–4 methods, +/− τ, [ ] levels, M sample map, V traced-samples
/// view, B back-end, P camera path on/off, T temporal reuse on/off, F12 screenshot, Esc quit.
pub fn map_key(key: &Key) -> Option<ViewKey> {
    match key {
        Key::Named(NamedKey::Escape) => Some(ViewKey::Quit),
        Key::Named(NamedKey::F12) => Some(ViewKey::Screenshot),
        Key::Character(c) => match c.as_str() {
            "1" => Some(ViewKey::Method(Method::Classic)),
            "2" => Some(ViewKey::Method(Method::Ssaa)),
            "3" => Some(ViewKey::Method(Method::Quad)),
            "4" => Some(ViewKey::Method(Method::Tri)),
            // '=' is '+' without shift on US layouts.
            "+" | "=" => Some(ViewKey::ThresholdUp),
            "-" | "_" => Some(ViewKey::ThresholdDown),
            "[" => Some(ViewKey::LevelsDown),
            "]" => Some(ViewKey::LevelsUp),
            "m" | "M" => Some(ViewKey::ToggleOverlay),
            "b" | "B" => Some(ViewKey::SwitchBackend),
            "p" | "P" => Some(ViewKey::TogglePath),
            "t" | "T" => Some(ViewKey::ToggleTemporal),
            "v" | "V" => Some(ViewKey::ToggleTracedView),
            _ => None,
        },
        _ => None,
    }
}

/// What the application must do after an input.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Action {
    /// Nothing (the next frame picks up any change of settings by itself).
    None,
    /// Settings or camera changed.
    Changed,
    SwitchBackend,
    Screenshot,
    Quit,
}

/// Everything the input decides about the next frame.
#[derive(Clone, Debug)]
pub struct ViewState {
    /// Every sampling knob, so switching method keeps τ, L and S (checked into typed settings
    /// by `settings`).
    pub sampling: SamplingParams,
    pub bounces: u32,
    pub light_samples: u32,
    pub exposure: f32,
    /// Show the sample map instead of the image.
    pub overlay: bool,
    /// Show the traced-samples view (`View::Traced`) on frames that refine.
    pub traced_view: bool,
    /// The frame size (the swapchain's), which bounds the levels.
    pub size: [u32; 2],
    camera: Camera,
    camera_changed: bool,
    base_distance: f32,
    dragging: bool,
    cursor: Option<[f64; 2]>,
    path: Option<PathPlayback>,
}

/// A camera path being played: pose k mod N on the k-th frame it plays, looping.
#[derive(Clone, Debug)]
pub struct PathPlayback {
    poses: Vec<Camera>,
    /// The pose the next frame shows.
    next: usize,
    pub playing: bool,
}

impl PathPlayback {
    /// The path frame shown last (0-based) and the path's length.
    pub fn position(&self) -> (usize, usize) {
        ((self.next + self.poses.len() - 1) % self.poses.len(), self.poses.len())
    }
}

impl ViewState {
    /// `settings` gives the initial sampling and size; `camera` the scene's camera.
    pub fn new(settings: &RenderSettings, camera: Camera) -> ViewState {
        let base_distance = (camera.eye - camera.target).length().max(1e-6);
        ViewState {
            sampling: SamplingParams::from(&settings.sampling),
            bounces: settings.bounces,
            light_samples: settings.light_samples,
            exposure: settings.exposure,
            overlay: false,
            traced_view: settings.view == View::Traced,
            size: [settings.width, settings.height],
            camera,
            camera_changed: false,
            base_distance,
            dragging: false,
            cursor: None,
            path: None,
        }
    }

    /// `--levels` as given (the typed settings hold only the number the first frame used):
    /// auto stays auto, so a key that switches to quad or tri gets auto's L at its S.
    pub fn with_levels(mut self, levels: Levels) -> ViewState {
        if levels == Levels::Auto {
            self.sampling.levels = Levels::Auto;
        }
        self
    }

    /// Plays `poses` (a camera path's frames, at least one) from the next frame on, looping;
    /// P pauses and resumes, dragging or the wheel pauses (the user takes the camera).
    pub fn with_path(mut self, poses: Vec<Camera>) -> ViewState {
        assert!(!poses.is_empty(), "a path of no poses");
        self.path = Some(PathPlayback { poses, next: 0, playing: true });
        self
    }

    pub fn path(&self) -> Option<&PathPlayback> {
        self.path.as_ref()
    }

    /// Advances a playing path by one frame: its pose becomes the camera (reported by
    /// `take_camera_change`). Call once per presented frame, before taking the camera.
    pub fn advance_path(&mut self) {
        if let Some(p) = self.path.as_mut().filter(|p| p.playing) {
            self.camera = p.poses[p.next % p.poses.len()].clone();
            p.next = (p.next + 1) % p.poses.len();
            self.camera_changed = true;
        }
    }

    fn pause_path(&mut self) {
        if let Some(p) = &mut self.path {
            p.playing = false;
        }
    }

    /// The most levels the current size and supersampling allow.
    pub fn max_levels(&self) -> u32 {
        max_levels(
            self.size[0].max(1),
            self.size[1].max(1),
            self.sampling.ss.max(1),
            self.sampling.method == Method::Tri,
        )
    }

    /// L as the next frame uses it (auto resolved at the current S).
    fn levels(&self) -> u32 {
        self.sampling.levels.at(self.sampling.ss)
    }

    /// The next frame's settings at the current size (levels clamped to what the size allows).
    pub fn settings(&self) -> RenderSettings {
        let mut params = self.sampling.clone();
        params.levels = self.levels().clamp(1, self.max_levels()).into();
        // The keys only pick temporal-capable methods with their own finest pattern, step τ
        // within [0, ∞] and clamp L, so the knobs stay valid settings.
        let sampling = params.settings().expect("the viewer's keys keep the sampling valid");
        // The view needs a frame that refines: on the others the key waits for quad or tri.
        let view = if self.traced_view && sampling.refines() { View::Traced } else { View::Image };
        RenderSettings {
            width: self.size[0],
            height: self.size[1],
            bounces: self.bounces,
            light_samples: self.light_samples,
            exposure: self.exposure,
            sampling,
            view,
        }
    }

    pub fn resize(&mut self, width: u32, height: u32) {
        self.size = [width, height];
    }

    pub fn camera(&self) -> &Camera {
        &self.camera
    }

    /// The camera, once after each change (for `Renderer::set_camera`).
    pub fn take_camera_change(&mut self) -> Option<Camera> {
        std::mem::take(&mut self.camera_changed).then(|| self.camera.clone())
    }

    pub fn key(&mut self, key: ViewKey) -> Action {
        match key {
            ViewKey::Method(m) => {
                if self.sampling.method == m {
                    return Action::None;
                }
                self.sampling.method = m;
                // The pattern the CLI would pick for this method (quad and tri at S = 2: the rotated grid).
                self.sampling.finest = Some(Finest::default_for(m, self.sampling.ss));
            }
            ViewKey::ThresholdUp => self.sampling.threshold = threshold_up(self.sampling.threshold),
            ViewKey::ThresholdDown => self.sampling.threshold = threshold_down(self.sampling.threshold),
            ViewKey::LevelsUp => self.sampling.levels = (self.levels() + 1).clamp(1, self.max_levels()).into(),
            ViewKey::LevelsDown => {
                self.sampling.levels = self.levels().saturating_sub(1).clamp(1, self.max_levels()).into()
            }
            ViewKey::ToggleOverlay => self.overlay = !self.overlay,
            ViewKey::SwitchBackend => return Action::SwitchBackend,
            ViewKey::TogglePath => match &mut self.path {
                Some(p) => p.playing = !p.playing,
                None => return Action::None,
            },
            // Every method the number keys pick can reuse history.
            ViewKey::ToggleTemporal => self.sampling.temporal = !self.sampling.temporal,
            ViewKey::ToggleTracedView => self.traced_view = !self.traced_view,
            ViewKey::Screenshot => return Action::Screenshot,
            ViewKey::Quit => return Action::Quit,
        }
        Action::Changed
    }

    /// The left button went down or up: dragging orbits.
    pub fn mouse_button(&mut self, pressed: bool) {
        self.dragging = pressed;
    }

    /// The cursor moved to (x, y) window pixels; while dragging the eye orbits the target.
    pub fn cursor_moved(&mut self, x: f64, y: f64) -> Action {
        let last = self.cursor.replace([x, y]);
        match (self.dragging, last) {
            (true, Some([lx, ly])) if (x, y) != (lx, ly) => {
                self.pause_path();
                self.orbit((x - lx) as f32, (y - ly) as f32);
                Action::Changed
            }
            _ => Action::None,
        }
    }

    /// Turns the eye around the target: `dx` pixels about the up axis, `dy` towards or away from
    /// it (stopping short of the poles). The target, distance and up vector stay.
    pub fn orbit(&mut self, dx: f32, dy: f32) {
        let c = &mut self.camera;
        let up = c.up.normalize();
        let offset = c.eye - c.target;
        let yawed = Quat::from_axis_angle(up, -dx * ORBIT_RADIANS_PER_PIXEL) * offset;
        let right = up.cross(yawed).normalize();
        let pitched = Quat::from_axis_angle(right, dy * ORBIT_RADIANS_PER_PIXEL) * yawed;
        let angle_from_up = pitched.angle_between(up);
        let next = if right.is_finite() && (POLE_MARGIN..=std::f32::consts::PI - POLE_MARGIN).contains(&angle_from_up) {
            pitched
        } else {
            yawed
        };
        if next.is_finite() && next.cross(up).length_squared() > 0.0 {
            c.eye = c.target + next;
            self.camera_changed = true;
        }
    }

    /// Wheel by `lines` (positive: away from the user, zooming in).
    pub fn wheel(&mut self, lines: f32) -> Action {
        if lines == 0.0 || !lines.is_finite() {
            return Action::None;
        }
        self.pause_path();
        let c = &mut self.camera;
        let offset = c.eye - c.target;
        let distance =
            (offset.length() * ZOOM_PER_LINE.powf(lines)).clamp(self.base_distance * 0.05, self.base_distance * 20.0);
        c.eye = c.target + offset.normalize_or(Vec3::Z) * distance;
        self.camera_changed = true;
        Action::Changed
    }
}

/// τ × 1.25, starting from the floor when τ is 0, at most `THRESHOLD_MAX` (∞ stays ∞).
pub fn threshold_up(t: f32) -> f32 {
    if t.is_infinite() {
        t
    } else if t <= 0.0 {
        THRESHOLD_FLOOR
    } else {
        (t * THRESHOLD_STEP).min(THRESHOLD_MAX.max(t))
    }
}

/// τ ÷ 1.25, snapping to 0 below the floor (∞ comes down to `THRESHOLD_MAX`).
pub fn threshold_down(t: f32) -> f32 {
    if t.is_infinite() {
        return THRESHOLD_MAX;
    }
    let next = t / THRESHOLD_STEP;
    if next < THRESHOLD_FLOOR * (1.0 - 1e-4) {
        0.0
    } else {
        next
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scene::cornell_box;

    fn state(method: Method, size: u32) -> ViewState {
        let s = RenderSettings { width: size, height: size, ..RenderSettings::default() };
        let mut v = ViewState::new(&s, cornell_box().camera);
        v.sampling.method = method;
        v
    }

    /// `view --method ssaa --ss 4` (L given by nobody): switching to quad takes auto's L at
    /// S = 4, level 0 two pixels apart; a number given stays, and a level key ends auto.
    #[test]
    fn auto_levels_follow_the_method_switched_to() {
        let ssaa = crate::sampling::SamplingParams { method: Method::Ssaa, ss: 4, ..Default::default() };
        let s = RenderSettings { width: 64, height: 64, sampling: ssaa.settings().unwrap(), ..Default::default() };
        let mut v = ViewState::new(&s, cornell_box().camera).with_levels(Levels::Auto);
        v.key(ViewKey::Method(Method::Quad));
        assert_eq!(v.settings().sampling.levels(), 4);
        v.key(ViewKey::LevelsDown);
        assert_eq!(v.settings().sampling.levels(), 3);
        let mut given = ViewState::new(&s, cornell_box().camera).with_levels(Levels::Given(3));
        given.key(ViewKey::Method(Method::Quad));
        assert_eq!(given.settings().sampling.levels(), 3);
    }

    #[test]
    fn keys_map_to_actions() {
        assert_eq!(map_key(&Key::Character("4".into())), Some(ViewKey::Method(Method::Tri)));
        assert_eq!(map_key(&Key::Character("+".into())), Some(ViewKey::ThresholdUp));
        assert_eq!(map_key(&Key::Character("=".into())), Some(ViewKey::ThresholdUp));
        assert_eq!(map_key(&Key::Character("-".into())), Some(ViewKey::ThresholdDown));
        assert_eq!(map_key(&Key::Character("]".into())), Some(ViewKey::LevelsUp));
        assert_eq!(map_key(&Key::Character("M".into())), Some(ViewKey::ToggleOverlay));
        assert_eq!(map_key(&Key::Character("b".into())), Some(ViewKey::SwitchBackend));
        assert_eq!(map_key(&Key::Character("p".into())), Some(ViewKey::TogglePath));
        assert_eq!(map_key(&Key::Character("T".into())), Some(ViewKey::ToggleTemporal));
        assert_eq!(map_key(&Key::Named(NamedKey::F12)), Some(ViewKey::Screenshot));
        assert_eq!(map_key(&Key::Named(NamedKey::Escape)), Some(ViewKey::Quit));
        assert_eq!(map_key(&Key::Character("x".into())), None);
    }

    #[test]
    fn method_keys_switch() {
        let mut v = state(Method::Classic, 64);
        for (k, m) in [("2", Method::Ssaa), ("3", Method::Quad), ("4", Method::Tri), ("1", Method::Classic)] {
            assert_eq!(v.key(map_key(&Key::Character(k.into())).unwrap()), Action::Changed);
            assert_eq!(v.settings().sampling.method(), m);
            let rotated = m.is_adaptive() && v.settings().sampling.effective_ss() == 2;
            let finest = v.settings().sampling.adaptive().map(|a| a.finest);
            assert_eq!(finest == Some(Finest::Rgss), rotated, "{m:?}");
        }
        assert_eq!(v.key(ViewKey::Method(Method::Classic)), Action::None);
    }

    #[test]
    fn threshold_steps_by_a_quarter_and_reaches_zero() {
        let mut v = state(Method::Tri, 64);
        v.sampling.threshold = 0.05;
        v.key(ViewKey::ThresholdUp);
        assert!((v.sampling.threshold - 0.0625).abs() < 1e-6);
        v.key(ViewKey::ThresholdDown);
        assert!((v.sampling.threshold - 0.05).abs() < 1e-6);
        let mut presses = 0;
        while v.sampling.threshold > 0.0 {
            v.key(ViewKey::ThresholdDown);
            presses += 1;
            assert!(presses < 100, "τ never reached 0");
        }
        assert_eq!(v.sampling.threshold, 0.0);
        v.key(ViewKey::ThresholdDown);
        assert_eq!(v.sampling.threshold, 0.0, "stays at 0");
        v.key(ViewKey::ThresholdUp);
        assert_eq!(v.sampling.threshold, THRESHOLD_FLOOR, "0 comes back up to the floor");
        assert!(v.settings().validate().is_ok());
        for _ in 0..200 {
            v.key(ViewKey::ThresholdUp);
        }
        assert_eq!(v.sampling.threshold, THRESHOLD_MAX);
        assert_eq!(threshold_up(f32::INFINITY), f32::INFINITY);
        assert_eq!(threshold_down(f32::INFINITY), THRESHOLD_MAX);
    }

    #[test]
    fn levels_clamp_to_the_valid_range() {
        // 8x8 at S = 2: 16, 9, 5, 3, 2 samples a side; a sixth level would not shrink.
        let mut v = state(Method::Quad, 8);
        assert_eq!(v.max_levels(), 5);
        for _ in 0..10 {
            v.key(ViewKey::LevelsUp);
        }
        assert_eq!(v.sampling.levels, 5.into());
        assert!(v.settings().validate().is_ok());
        for _ in 0..10 {
            v.key(ViewKey::LevelsDown);
        }
        assert_eq!(v.sampling.levels, 1.into());
        // A shrinking window clamps the levels of the next frame.
        v.sampling.levels = 5.into();
        v.resize(2, 2);
        assert_eq!(v.settings().sampling.levels(), 3);
        assert!(crate::sampling::plan_frame(2, 2, &v.settings().sampling).is_ok());
    }

    #[test]
    fn overlay_and_commands() {
        let mut v = state(Method::Tri, 64);
        assert!(!v.overlay);
        v.key(ViewKey::ToggleOverlay);
        assert!(v.overlay);
        assert_eq!(map_key(&Key::Character("v".into())), Some(ViewKey::ToggleTracedView));
        assert_eq!(v.settings().view, View::Image);
        v.key(ViewKey::ToggleTracedView);
        assert_eq!(v.settings().view, View::Traced, "a tri frame of 3 levels shows the view");
        v.key(ViewKey::Method(Method::Ssaa));
        assert_eq!(v.settings().view, View::Image, "ssaa does not refine: the image");
        assert!(v.settings().validate().is_ok());
        assert_eq!(v.key(ViewKey::SwitchBackend), Action::SwitchBackend);
        assert_eq!(v.key(ViewKey::Screenshot), Action::Screenshot);
        assert_eq!(v.key(ViewKey::Quit), Action::Quit);
    }

    #[test]
    fn drag_orbits_around_the_target_and_wheel_zooms() {
        let mut v = state(Method::Classic, 64);
        let start = v.camera().clone();
        let dist = (start.eye - start.target).length();
        assert_eq!(v.cursor_moved(10.0, 10.0), Action::None, "no drag without the button");
        assert!(v.take_camera_change().is_none());
        v.mouse_button(true);
        assert_eq!(v.cursor_moved(60.0, 30.0), Action::Changed);
        v.mouse_button(false);
        let moved = v.take_camera_change().expect("camera changed");
        assert_eq!(moved.target, start.target);
        assert_eq!(moved.up, start.up);
        assert!(((moved.eye - moved.target).length() - dist).abs() < 1e-3 * dist);
        assert!((moved.eye - start.eye).length() > 0.1 * dist);
        assert!(v.take_camera_change().is_none(), "reported once");
        // Dragging far up stops short of the pole.
        v.mouse_button(true);
        v.cursor_moved(60.0, 5000.0);
        let c = v.take_camera_change().unwrap();
        assert!((c.eye - c.target).angle_between(c.up) >= POLE_MARGIN * 0.99);
        v.wheel(1.0);
        let z = v.take_camera_change().unwrap();
        assert!(((z.eye - z.target).length() - dist * ZOOM_PER_LINE).abs() < 1e-3 * dist);
        for _ in 0..1000 {
            v.wheel(1.0);
        }
        let z = v.take_camera_change().unwrap();
        assert!((z.eye - z.target).length() >= 0.05 * dist * 0.999, "zoom is bounded");
    }

    #[test]
    fn a_path_plays_loops_and_pauses() {
        use crate::scene::path::CameraPath;
        let base = cornell_box().camera;
        let path = CameraPath::parse("orbit", &base).unwrap();
        let poses = path.poses(3).unwrap();
        let mut v = state(Method::Tri, 64);
        assert_eq!(v.key(ViewKey::TogglePath), Action::None, "no path: P does nothing");
        let mut v = v.with_path(poses.clone());
        let mut shown = Vec::new();
        for _ in 0..5 {
            v.advance_path();
            shown.push(v.take_camera_change().expect("a path frame moves the camera"));
        }
        assert_eq!(shown, [&poses[..], &poses[..2]].concat(), "poses in order, looping");
        assert_eq!(v.path().unwrap().position(), (1, 3));
        // P pauses: the camera stays.
        assert_eq!(v.key(ViewKey::TogglePath), Action::Changed);
        v.advance_path();
        assert!(v.take_camera_change().is_none());
        // P resumes where it was.
        v.key(ViewKey::TogglePath);
        v.advance_path();
        assert_eq!(v.take_camera_change().unwrap(), poses[2]);
        // The wheel takes the camera over: the path pauses.
        v.wheel(1.0);
        assert!(!v.path().unwrap().playing);
        let zoomed = v.take_camera_change().unwrap();
        v.advance_path();
        assert!(v.take_camera_change().is_none());
        assert_eq!(v.camera(), &zoomed);
    }
}
