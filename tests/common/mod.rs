//! Helpers shared by the GPU tests: small frames of the built-in scenes on either back-end.
#![allow(dead_code)]

pub mod contract;

use trisample::gpu::GpuDesc;
use trisample::image_io::Rgba8Image;
use trisample::render::{BackendChoice, Frame, RenderSettings, Renderer};
use trisample::scene::{cornell_box, Scene};

pub const BACKENDS: [BackendChoice; 2] = [BackendChoice::RayQuery, BackendChoice::Bvh];

/// A renderer with the validation layer on. It checks for messages when it goes out of scope
/// (`Checked`), so every GPU test that renders through it checks the count, whether or not it
/// also asserts midway.
pub fn renderer(backend: BackendChoice, scene: Scene) -> Checked {
    let desc = GpuDesc { validate: true, ..Default::default() };
    Checked(Renderer::new(&desc, backend, scene).expect("renderer"))
}

/// A renderer that asserts, when dropped, that the validation layer said nothing.
pub struct Checked(pub Renderer);

impl std::ops::Deref for Checked {
    type Target = Renderer;
    fn deref(&self) -> &Renderer {
        &self.0
    }
}

impl std::ops::DerefMut for Checked {
    fn deref_mut(&mut self) -> &mut Renderer {
        &mut self.0
    }
}

impl Drop for Checked {
    fn drop(&mut self) {
        // A test already failing keeps its own message (a second panic would abort).
        if !std::thread::panicking() {
            assert_no_validation_messages(&self.0);
        }
    }
}

/// A small Cornell box frame: small enough for lavapipe on 2 cores, big enough to see regions.
pub fn small_settings(width: u32, height: u32) -> RenderSettings {
    RenderSettings { width, height, ..RenderSettings::default() }
}

/// quad or tri at S = 2, L = 3, the support rule, with `metric`, `lattice` and τ, and coverage
/// off: the flags follow the decision alone.
pub fn decided_sampling(
    method: trisample::sampling::Method,
    metric: trisample::sampling::Metric,
    lattice: trisample::sampling::Lattice,
    threshold: f32,
) -> trisample::sampling::SamplingSettings {
    use trisample::sampling::{Coverage, Rule, SamplingParams};
    SamplingParams {
        method,
        ss: 2,
        levels: 3.into(),
        threshold,
        rule: Rule::Support,
        lattice,
        metric,
        coverage: Some(Coverage::Off),
        ..SamplingParams::default()
    }
    .settings()
    .unwrap()
}

pub fn render_cornell(backend: BackendChoice, settings: &RenderSettings) -> Frame {
    let mut r = renderer(backend, cornell_box());
    let frame = r.render(settings).expect("render");
    assert_no_validation_messages(&r);
    frame
}

pub fn assert_no_validation_messages(r: &Renderer) {
    let log = r.gpu().validation();
    assert_eq!(log.count(), 0, "validation messages: {:#?}", log.messages());
}

/// Mean colour of a rectangle of the image, in [0, 255].
pub fn mean_rgb(img: &Rgba8Image, x0: u32, y0: u32, x1: u32, y1: u32) -> [f64; 3] {
    let mut sum = [0.0; 3];
    let mut n = 0.0;
    for y in y0..y1 {
        for x in x0..x1 {
            let p = img.pixel(x, y);
            for c in 0..3 {
                sum[c] += f64::from(p[c]);
            }
            n += 1.0;
        }
    }
    sum.map(|s| s / n)
}

/// Writes the image where a person can look at it when a test fails or is being checked.
pub fn save_for_inspection(img: &Rgba8Image, name: &str) {
    let dir = std::path::Path::new(env!("CARGO_TARGET_TMPDIR"));
    let _ = img.save_png(&dir.join(format!("{name}.png")));
}

/// The pixel a world point projects to with the scene's camera (the same pinhole model the
/// shader uses), so tests name regions by what is there rather than by guessed coordinates.
pub fn project(scene: &Scene, width: u32, height: u32, p: glam::Vec3) -> (u32, u32) {
    let (x, y) = screen_position(scene, width, height, p);
    (x.clamp(0.0, width as f32 - 1.0) as u32, y.clamp(0.0, height as f32 - 1.0) as u32)
}

/// Where a world point lands on the screen, in pixels from the top-left corner (unclamped).
pub fn screen_position(scene: &Scene, width: u32, height: u32, p: glam::Vec3) -> (f32, f32) {
    let c = &scene.camera;
    let forward = (c.target - c.eye).normalize();
    let right = forward.cross(c.up).normalize();
    let up = right.cross(forward);
    let tan_half = (c.fov_y_deg.to_radians() * 0.5).tan();
    let aspect = width as f32 / height as f32;
    let d = p - c.eye;
    let z = d.dot(forward);
    let ndc_x = d.dot(right) / (z * tan_half * aspect);
    let ndc_y = d.dot(up) / (z * tan_half);
    ((ndc_x + 1.0) * 0.5 * width as f32, (1.0 - ndc_y) * 0.5 * height as f32)
}

/// Mean colour of the pixels around the projection of a world point (a (2r+1)² window).
pub fn mean_around(img: &Rgba8Image, scene: &Scene, p: glam::Vec3, r: u32) -> [f64; 3] {
    let (x, y) = project(scene, img.width, img.height, p);
    let x0 = x.saturating_sub(r);
    let y0 = y.saturating_sub(r);
    mean_rgb(img, x0, y0, (x + r + 1).min(img.width), (y + r + 1).min(img.height))
}

/// Everything a frame reports must be a number: linear radiance finite and non-negative (every
/// term of the ray chain and every interpolation weight is >= 0), alpha 1, the tone-mapped image
/// opaque, and the statistics (host time, GPU pass and level times) finite and >= 0, with the
/// counters consistent (level 0 traced in full, at least one ray per traced sample).
pub fn assert_finite_frame(frame: &Frame, what: &str) {
    for (k, p) in frame.hdr.iter().enumerate() {
        assert!(
            p[..3].iter().all(|c| c.is_finite() && *c >= 0.0) && p[3] == 1.0,
            "{what}: pixel {k} radiance {p:?} is not a finite non-negative colour"
        );
    }
    assert!(frame.image.pixels.iter().all(|p| p[3] == 255), "{what}: tone-mapped image not opaque");
    let s = &frame.stats;
    let ok = |v: f64| v.is_finite() && v >= 0.0;
    assert!(ok(s.frame_ms), "{what}: frame_ms {}", s.frame_ms);
    for p in &s.passes {
        assert!(ok(p.gpu_ms), "{what}: pass {} gpu_ms {}", p.name, p.gpu_ms);
    }
    for l in &s.levels {
        assert!(ok(l.gpu_ms), "{what}: level {} gpu_ms {}", l.level, l.gpu_ms);
        assert!(l.traced <= l.samples, "{what}: level {} traced {} of {} samples", l.level, l.traced, l.samples);
        assert!(l.rays >= l.traced, "{what}: level {} {} rays for {} traced samples", l.level, l.rays, l.traced);
    }
    assert_eq!(s.levels[0].traced, s.levels[0].samples, "{what}: level 0 not traced in full");
    assert_eq!(s.samples_traced, s.levels.iter().map(|l| l.traced).sum::<u64>(), "{what}: samples_traced");
    assert_eq!(s.rays, s.levels.iter().map(|l| l.rays).sum::<u64>(), "{what}: rays");
}

/// Runs `f` on its own thread and fails the test if it has not returned within `limit`: a hang
/// (host loop, GPU wait) becomes a failure with a name instead of a CI job that never ends.
/// A panic inside `f` is passed on unchanged.
pub fn within<T: Send + 'static>(limit: std::time::Duration, what: &str, f: impl FnOnce() -> T + Send + 'static) -> T {
    let (tx, rx) = std::sync::mpsc::channel();
    let handle = std::thread::spawn(move || {
        let v = f();
        let _ = tx.send(());
        v
    });
    match rx.recv_timeout(limit) {
        Ok(()) | Err(std::sync::mpsc::RecvTimeoutError::Disconnected) => match handle.join() {
            Ok(v) => v,
            Err(panic) => std::panic::resume_unwind(panic),
        },
        Err(std::sync::mpsc::RecvTimeoutError::Timeout) => panic!("{what}: did not finish within {limit:?}"),
    }
}

/// How far two tone-mapped images are apart: (share of pixels whose largest channel difference is
/// at most `steps` 8-bit steps, mean largest-channel difference in steps).
pub fn display_agreement(a: &Rgba8Image, b: &Rgba8Image, steps: u8) -> (f64, f64) {
    assert_eq!((a.width, a.height), (b.width, b.height));
    let mut close = 0usize;
    let mut sum = 0.0;
    for (p, q) in a.pixels.iter().zip(&b.pixels) {
        let d = (0..3).map(|c| p[c].abs_diff(q[c])).max().unwrap_or(0);
        sum += f64::from(d);
        if d <= steps {
            close += 1;
        }
    }
    let n = a.pixels.len() as f64;
    (close as f64 / n, sum / n)
}

/// A square of side 2·half in the plane y = height, centred on (cx, ·, 0), normals `normal`.
pub fn square_y(
    name: &str,
    half: f32,
    cx: f32,
    height: f32,
    normal: glam::Vec3,
    material: u32,
) -> trisample::scene::Mesh {
    let p = |x: f32, z: f32| glam::Vec3::new(cx + x, height, z);
    trisample::scene::Mesh {
        name: name.into(),
        positions: vec![p(-half, -half), p(half, -half), p(half, half), p(-half, half)],
        normals: vec![normal; 4],
        indices: vec![[0, 1, 2], [0, 2, 3]],
        material,
        ..Default::default()
    }
}

/// A black material emitting `radiance` on every channel.
pub fn emitter(radiance: f32) -> trisample::scene::Material {
    let mut m = trisample::scene::Material::diffuse("emitter", glam::Vec3::ZERO);
    m.emittance = glam::Vec3::splat(radiance);
    m
}

/// A big floor (material 0) with an occluding block (material 1) above it, seen obliquely.
pub fn floor_and_block() -> Scene {
    let floor = square_y("floor", 20.0, 0.0, 0.0, glam::Vec3::Y, 0);
    let top = square_y("block_top", 0.3, 0.0, 0.0, glam::Vec3::Y, 1);
    let materials = vec![
        trisample::scene::Material::diffuse("floor", glam::Vec3::splat(0.5)),
        trisample::scene::Material::diffuse("block", glam::Vec3::splat(0.8)),
    ];
    let meshes: Vec<trisample::scene::Mesh> = vec![floor, top];
    let instances = vec![
        trisample::scene::Instance { mesh: 0, transform: glam::Mat4::IDENTITY },
        trisample::scene::Instance { mesh: 1, transform: glam::Mat4::from_translation(glam::Vec3::new(0.0, 0.6, 0.0)) },
    ];
    Scene {
        textures: Vec::new(),
        name: "floor_and_block".into(),
        meshes,
        instances,
        materials,
        camera: trisample::scene::Camera {
            eye: glam::Vec3::new(0.4, 2.0, 3.0),
            target: glam::Vec3::new(0.0, 0.0, 0.0),
            up: glam::Vec3::Y,
            fov_y_deg: 50.0,
        },
        background: glam::Vec3::splat(0.2),
        punctual_lights: Vec::new(),
        sky: None,
    }
}

/// The radiance of an unoccluded diffuse surface facing up under the default rig, in closed
/// form from the rig's constants: albedo/π × (the key light's irradiance at its 45° elevation,
/// E·sin 45°, plus the sky's through the shader's `light_samples` directions). Those directions
/// are uniform in height (y_k = 1 − (k + ½)/N, weight 2π/N each), so for the rig's
/// azimuth-symmetric sky the sum is a midpoint rule of 2π ∫ L(y)·y dy, exact whatever their
/// azimuths. Facing up, the ground's hemisphere adds nothing.
pub fn rig_radiance_facing_up(albedo: glam::Vec3, light_samples: u32) -> glam::Vec3 {
    use trisample::scene::rig::{KEY_COLOR, KEY_ELEVATION_DEG, KEY_IRRADIANCE, SKY_HORIZON, SKY_ZENITH};
    let n = light_samples as f32;
    let sky: glam::Vec3 = (0..light_samples)
        .map(|k| {
            let y = 1.0 - (k as f32 + 0.5) / n;
            (SKY_HORIZON + (SKY_ZENITH - SKY_HORIZON) * y.sqrt()) * y * (2.0 * std::f32::consts::PI / n)
        })
        .sum();
    let key = KEY_COLOR * KEY_IRRADIANCE * KEY_ELEVATION_DEG.to_radians().sin();
    albedo / std::f32::consts::PI * (key + sky)
}

/// Rendered linear radiance at pixel (x, y) against a closed form: relative 2·10⁻⁴, the f32
/// rounding of a few dozen operations (the shader's sums and direction normalisations) with room
/// to spare; a wrong term (a missing light, the ground on the wrong side, occlusion ignored)
/// moves it by percents.
pub fn assert_radiance(frame: &Frame, x: u32, y: u32, want: glam::Vec3, what: &str) {
    let w = frame.image.width;
    let got = glam::Vec3::from_slice(&frame.hdr[(y * w + x) as usize][..3]);
    let err = (got - want).abs().max_element() / want.max_element();
    assert!(err < 2e-4, "{what} at ({x}, {y}): {got} rendered, {want} in closed form");
}

/// `settings` with the adaptive decision rule `rule`, through the CLI's parameters (so the
/// settings are validated as a user's would be).
pub fn with_rule(settings: &RenderSettings, rule: trisample::sampling::Rule) -> RenderSettings {
    let params =
        trisample::sampling::SamplingParams { rule, ..trisample::sampling::SamplingParams::from(&settings.sampling) };
    RenderSettings { sampling: params.settings().unwrap(), ..settings.clone() }
}

/// The straddle rule's twin on a captured level pair: each fine sample's fate, and whether it is
/// undecided. The twin reads the flag bits the refinement read (coverage's too), the forced plane,
/// the colours and the texture detail; a support whose colour range is within 1e-5 of τ (the
/// GPU's tone curve against the host's, a few ulps) may go either way, so a fate the twin gives
/// differently at τ ± 1e-5 is undecided.
pub fn straddle_fates(
    coarse: &trisample::render::LevelCapture,
    fine: &trisample::render::LevelCapture,
    lattice: trisample::sampling::Lattice,
    tau: f32,
) -> (Vec<trisample::oracles::refine::Fate>, Vec<bool>) {
    use trisample::oracles::refine::{refine_with, Straddle};
    let flags = coarse.flags.as_deref().expect("a decided level's flags");
    let fates = |threshold: f32| {
        let st = Straddle {
            forced: coarse.forced.as_deref().expect("a decided level's forced bits"),
            color: &coarse.color,
            detail: &coarse.detail,
            threshold,
        };
        refine_with(&fine.level, &coarse.level, flags, trisample::sampling::Rule::Straddle, lattice, Some(st))
    };
    let (lo, hi) = (fates(tau - 1e-5), fates(tau + 1e-5));
    let undecided = lo.iter().zip(&hi).map(|(a, b)| a != b).collect();
    (hi, undecided)
}
