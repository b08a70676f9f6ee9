//! The default light rig against closed forms, rendered: what a sky-lit background pixel, a floor
//! under the key light and the sky, and a ceiling lit by the ground's hemisphere (with and without
//! an occlusion map) must each be, from the rig's constants alone. The scenes are chosen so every
//! term is exact: an unbounded floor or ceiling and nothing else, so no shadow ray is blocked and
//! every lit pixel of a surface has the same radiance (directional and sky light do not fall off).

mod common;

use common::{assert_radiance, renderer, rig_radiance_facing_up, save_for_inspection, square_y};
use glam::{Vec2, Vec3};
use std::f32::consts::PI;
use trisample::render::{BackendChoice, Frame, RenderSettings};
use trisample::scene::rig::{KEY_COLOR, KEY_ELEVATION_DEG, KEY_IRRADIANCE, SKY_GROUND, SKY_HORIZON, SKY_ZENITH};
use trisample::scene::{apply_lighting, BackgroundChoice, Camera, Instance, LightsChoice, Material, Scene};
use trisample::scene::{Texture, TextureRef};
use trisample::tonemap::display;

const W: u32 = 64;
const H: u32 = 48;
/// The albedo of both test surfaces.
const ALBEDO: f32 = 0.5;

/// The rig's sky radiance along a unit direction (rig.rs's definition: horizon to zenith by
/// √height above the horizon; below it the horizon fading to the ground by smoothstep over a
/// height of 0.3).
fn sky(dir: Vec3) -> Vec3 {
    let y = dir.y;
    if y >= 0.0 {
        SKY_HORIZON + (SKY_ZENITH - SKY_HORIZON) * y.sqrt()
    } else {
        let t = (-y / 0.3).min(1.0);
        SKY_HORIZON + (SKY_GROUND - SKY_HORIZON) * (t * t * (3.0 - 2.0 * t))
    }
}

/// One flat surface of half-size 1000 at `height` facing `normal`, lit by the default rig, seen
/// from the origin towards `target`.
fn plane_scene(height: f32, normal: Vec3, target: Vec3, material: Material, textures: Vec<Texture>) -> Scene {
    let mut mesh = square_y("plane", 1000.0, 0.0, height, normal, 0);
    mesh.uvs = vec![Vec2::splat(0.5); 4];
    let mut scene = Scene {
        textures,
        name: "rig_plane".into(),
        meshes: vec![mesh],
        instances: vec![Instance { mesh: 0, transform: glam::Mat4::IDENTITY }],
        materials: vec![material],
        camera: Camera { eye: Vec3::ZERO, target, up: Vec3::Y, fov_y_deg: 60.0 },
        background: Vec3::ZERO,
        punctual_lights: Vec::new(),
        sky: None,
    };
    apply_lighting(&mut scene, LightsChoice::Default, BackgroundChoice::Auto);
    scene
}

/// The camera ray through pixel (x, y)'s centre (the renderer's pinhole: README's camera model).
fn pixel_dir(c: &Camera, x: u32, y: u32) -> Vec3 {
    let forward = (c.target - c.eye).normalize();
    let right = forward.cross(c.up).normalize();
    let up = right.cross(forward);
    let t = (c.fov_y_deg.to_radians() * 0.5).tan();
    let ndc = Vec2::new(2.0 * (x as f32 + 0.5) / W as f32 - 1.0, 1.0 - 2.0 * (y as f32 + 0.5) / H as f32);
    (forward + right * (ndc.x * t * W as f32 / H as f32) + up * (ndc.y * t)).normalize()
}

fn render(scene: &Scene, name: &str) -> Frame {
    let mut r = renderer(BackendChoice::Bvh, scene.clone());
    let frame = r.render(&RenderSettings { width: W, height: H, exposure: 1.0, ..Default::default() }).unwrap();
    save_for_inspection(&frame.image, name);
    frame
}

/// A pixel whose centre ray leaves the scene, and that ray.
type Miss = (u32, u32, Vec3);

/// Pixels whose centre ray hits the plane at `height` well inside it (more than 0.01 of slope
/// from the horizon, so within 100 units of 1000), and those that leave above or below it.
fn split(scene: &Scene, height: f32) -> (Vec<(u32, u32)>, Vec<Miss>) {
    let (mut hits, mut misses) = (Vec::new(), Vec::new());
    for y in 0..H {
        for x in 0..W {
            let d = pixel_dir(&scene.camera, x, y);
            if d.y * height.signum() > 0.01 {
                hits.push((x, y));
            } else if d.y * height.signum() < -0.01 {
                misses.push((x, y, d));
            }
        }
    }
    assert!(hits.len() > 300 && misses.len() > 300, "{} hits, {} misses", hits.len(), misses.len());
    (hits, misses)
}

/// Radiance and display value at a pixel against the closed form (the display within one 8-bit
/// step: the tone curve's rounding).
fn assert_pixel(frame: &Frame, x: u32, y: u32, want: Vec3, what: &str) {
    assert_radiance(frame, x, y, want, what);
    let px = frame.image.pixels[(y * W + x) as usize];
    for c in 0..3 {
        let d = (display(want[c], 1.0) * 255.0).round();
        assert!((f32::from(px[c]) - d).abs() <= 1.0, "{what} at ({x}, {y}): display {px:?}, closed form {d}");
    }
}

/// A floor under the rig has `rig_radiance_facing_up` (the key light at 45° and the sky's
/// midpoint rule), whose sky term is within 2 % of its integral π·(0.2·horizon + 0.8·zenith) at
/// the default 8 directions; above the horizon the pixels see the sky.
#[test]
fn a_floor_under_the_rig_has_the_key_and_sky_closed_forms_and_the_sky_its_radiance() {
    let scene =
        plane_scene(-1.0, Vec3::Y, Vec3::new(0.0, -0.2, -1.0), Material::diffuse("floor", Vec3::splat(ALBEDO)), vec![]);
    let frame = render(&scene, "rig_floor");
    let n = RenderSettings::default().light_samples;
    let floor = rig_radiance_facing_up(Vec3::splat(ALBEDO), n);
    let key = KEY_COLOR * KEY_IRRADIANCE * KEY_ELEVATION_DEG.to_radians().sin();
    let sky_irradiance = floor * PI / ALBEDO - key;
    let exact = PI * (0.2 * SKY_HORIZON + 0.8 * SKY_ZENITH);
    assert!(((sky_irradiance - exact) / exact).abs().max_element() < 0.02, "{sky_irradiance} vs {exact}");
    let (hits, misses) = split(&scene, -1.0);
    for &(x, y) in &hits {
        assert_pixel(&frame, x, y, floor, "floor");
    }
    for &(x, y, d) in &misses {
        assert_pixel(&frame, x, y, sky(d), "sky");
    }
}

/// A ceiling seen from below: no sky direction and not the key reach its underside, so it is lit
/// by the ground's hemisphere alone, irradiance π·ground·(1 − n·up)/2 = π·ground, radiance
/// albedo·ground; an occlusion map of 0 at strength 0.4 scales that ambient light by 0.6. Below
/// the horizon the pixels see the sky fading to the ground.
#[test]
fn a_ceiling_is_lit_by_the_ground_term_and_darkened_by_its_occlusion_map() {
    let target = Vec3::new(0.0, 0.2, -1.0);
    let plain = Material::diffuse("ceiling", Vec3::splat(ALBEDO));
    let scene = plane_scene(1.0, Vec3::NEG_Y, target, plain.clone(), vec![]);
    let frame = render(&scene, "rig_ceiling");
    let (hits, misses) = split(&scene, 1.0);
    for &(x, y) in &hits {
        assert_pixel(&frame, x, y, ALBEDO * SKY_GROUND, "ceiling");
    }
    for &(x, y, d) in &misses {
        assert_pixel(&frame, x, y, sky(d), "sky below the horizon");
    }
    let dark = Texture { name: "occlusion".into(), width: 1, height: 1, rgba8: vec![0, 0, 0, 255] };
    let occluded = Material { occlusion_texture: Some(TextureRef::new(0)), occlusion_strength: 0.4, ..plain };
    let scene = plane_scene(1.0, Vec3::NEG_Y, target, occluded, vec![dark]);
    let frame = render(&scene, "rig_ceiling_occluded");
    for &(x, y) in &hits {
        assert_pixel(&frame, x, y, 0.6 * ALBEDO * SKY_GROUND, "occluded ceiling");
    }
}
