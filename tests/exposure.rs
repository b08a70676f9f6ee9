//! The exposure meter (`scene::meter`, `auto_exposure`) against closed forms, branch by branch:
//! directional, point (with glTF's range window), emissive (one-sided, texture-weighted) and sky
//! light, and the three rules that turn a reading into an exposure. The scenes are a unit cube
//! (bounds [0, 1]³, so the meter's 27 points are the 3×3×3 grid at ¼, ½ and ¾) and the lights
//! under test; each expected value is written from the meter's definition (scene/exposure.rs),
//! not computed by it. No GPU.

use glam::{DVec3, Mat4, Vec2, Vec3};
use std::f64::consts::PI;
use trisample::scene::rig::{Sky, KEY_COLOR, KEY_IRRADIANCE, SKY_HORIZON, SKY_ZENITH};
use trisample::scene::{
    auto_exposure, meter, Camera, Instance, Material, Mesh, PunctualKind, PunctualLight, Scene, Texture, TextureRef,
};

/// Rec. 709 luminance, the meter's weighting.
fn lum(c: Vec3) -> f64 {
    f64::from(c.x) * 0.2126 + f64::from(c.y) * 0.7152 + f64::from(c.z) * 0.0722
}

/// A unit cube of non-emissive triangles (material 0): it sets the bounds and lights nothing.
fn cube_scene() -> Scene {
    let p: Vec<Vec3> =
        (0..8).map(|i| Vec3::new((i & 1) as f32, ((i >> 1) & 1) as f32, ((i >> 2) & 1) as f32)).collect();
    let faces = [[0, 1, 3, 2], [4, 6, 7, 5], [0, 4, 5, 1], [2, 3, 7, 6], [0, 2, 6, 4], [1, 5, 7, 3]];
    let indices = faces.iter().flat_map(|f| [[f[0], f[1], f[2]], [f[0], f[2], f[3]]]).collect();
    Scene {
        textures: Vec::new(),
        name: "cube".into(),
        meshes: vec![Mesh { name: "cube".into(), positions: p, indices, material: 0, ..Default::default() }],
        instances: vec![Instance { mesh: 0, transform: Mat4::IDENTITY }],
        materials: vec![Material::diffuse("grey", Vec3::splat(0.5))],
        camera: Camera { eye: Vec3::new(0.5, 0.5, 4.0), target: Vec3::splat(0.5), up: Vec3::Y, fov_y_deg: 40.0 },
        background: Vec3::ZERO,
        punctual_lights: Vec::new(),
        sky: None,
    }
}

/// The meter's 27 points for the unit cube.
fn grid() -> Vec<DVec3> {
    let f = [0.25, 0.5, 0.75];
    (0..27).map(|i| DVec3::new(f[i % 3], f[(i / 3) % 3], f[i / 9])).collect()
}

fn geometric_mean(e: impl Iterator<Item = f64>) -> f64 {
    let v: Vec<f64> = e.collect();
    (v.iter().map(|x| x.ln()).sum::<f64>() / v.len() as f64).exp()
}

fn close(got: f64, want: f64, what: &str) {
    // The meter weighs luminance in f32 (a dot product) and sums in f64: agreement to 1e-6
    // relative is that rounding; a wrong term (a missing cosine, d instead of d²) is far larger.
    assert!(((got - want) / want).abs() < 1e-6, "{what}: metered {got}, closed form {want}");
}

fn directional(lux: f32) -> PunctualLight {
    let kind = PunctualKind::Directional { direction: Vec3::new(0.0, -1.0, 0.0) };
    PunctualLight { kind, color: Vec3::ONE, intensity: lux, range: None }
}

/// The rig's reading: its key light's irradiance plus its sky's on a surface facing up.
fn rig() -> f64 {
    lum(KEY_COLOR) * f64::from(KEY_IRRADIANCE) + lum(SKY_HORIZON * 0.2 + SKY_ZENITH * 0.8) * PI
}

#[test]
fn the_rig_meters_its_key_and_its_sky_and_the_sky_irradiance_is_its_integral() {
    let e = auto_exposure(&cube_scene());
    assert_eq!(e.exposure, 1.0, "an unlit scene keeps exposure 1");
    assert_eq!(e.illuminance, 0.0);
    close(e.reference, rig(), "the rig's reading");
    // π·(0.2·horizon + 0.8·zenith) is 2π ∫₀¹ L(y)·y dy of the sky's radiance: a midpoint rule of
    // 10⁵ steps agrees to 1e-6.
    let sky = Sky::default_sky();
    let steps = 100_000;
    let integral: f64 = (0..steps)
        .map(|k| {
            let y = (k as f64 + 0.5) / steps as f64;
            let dir = Vec3::new((1.0 - y * y).sqrt() as f32, y as f32, 0.0);
            lum(sky.radiance(dir)) * y * 2.0 * PI / steps as f64
        })
        .sum();
    let up = lum(sky.irradiance_up());
    assert!(((integral - up) / up).abs() < 1e-6, "{integral} vs {up}");
    let mut s = cube_scene();
    s.sky = Some(sky);
    close(meter(&s), up, "a sky alone");
}

/// A directional light of E lux: r = rig / E; exposure r when brighter than the rig, 1 up to
/// 3× dimmer, r / 3 below that, continuous at both ends.
#[test]
fn a_directional_light_meters_its_illuminance_and_each_exposure_rule_applies() {
    let reference = rig();
    for (r, want) in [(0.25, 0.25), (0.999, 0.999), (1.0, 1.0), (2.0, 1.0), (3.0, 1.0), (3.3, 1.1), (12.0, 4.0)] {
        let mut s = cube_scene();
        let lux = (reference / r) as f32;
        s.punctual_lights.push(directional(lux));
        let e = auto_exposure(&s);
        close(e.illuminance, f64::from(lux), "a directional light");
        assert!((f64::from(e.exposure) - want).abs() < 1e-5 * want, "r = {r}: exposure {}, want {want}", e.exposure);
    }
}

/// A point light of I cd at p: I·window(d)/d² at each point, the geometric mean over the grid;
/// glTF's window (1 − (d/range)⁴)² clamped; a range shorter than every distance lights nothing.
#[test]
fn a_point_light_meters_the_geometric_mean_of_its_inverse_square_law_and_range_window() {
    let position = Vec3::new(0.5, 3.0, 0.25);
    let point =
        |range| PunctualLight { kind: PunctualKind::Point { position }, color: Vec3::ONE, intensity: 40.0, range };
    let d = |q: DVec3| (position.as_dvec3() - q).length();
    for range in [None, Some(4.0f32)] {
        let mut s = cube_scene();
        s.punctual_lights.push(point(range));
        let window = |dist: f64| range.map_or(1.0, |r| (1.0 - (dist / f64::from(r)).powi(4)).clamp(0.0, 1.0).powi(2));
        let want = geometric_mean(grid().into_iter().map(|q| 40.0 * window(d(q)) / (d(q) * d(q))));
        close(meter(&s), want, &format!("a point light, range {range:?}"));
    }
    let mut s = cube_scene();
    s.punctual_lights.push(point(Some(1.0)));
    assert_eq!(meter(&s), 0.0, "every point is beyond the range");
    assert_eq!(auto_exposure(&s).exposure, 1.0, "nothing lights it: exposure 1");
}

/// An emissive triangle of luminance L (its emittance × the mean linear luminance of its emissive
/// texture) and area A, facing down from the cube's top: L·A·cos θ/d² at each point below it (d²
/// at least A); facing up it lights none of them (one-sided), unless it is double-sided.
#[test]
fn an_emissive_triangle_meters_as_a_small_one_sided_source_weighted_by_its_texture() {
    let (c, h) = (DVec3::new(0.5, 0.9, 0.5), 0.05f32);
    let tri = [Vec3::new(0.5 - h, 0.9, 0.5 - h), Vec3::new(0.5 + h, 0.9, 0.5 - h), Vec3::new(0.5 - h, 0.9, 0.5 + h)];
    // Its area and centroid (where the meter places it) from the f32 corners, as the file has them.
    let [a, b, e] = tri.map(|p| p.as_dvec3());
    let area = 0.5 * (b - a).cross(e - a).length();
    let centre = (a + b + e) / 3.0;
    assert!((centre - c).length() < 0.05 && (area - 0.005).abs() < 1e-6);
    let emitter_sided = |normal: Vec3, textured: bool, double_sided: bool| {
        let mut s = cube_scene();
        let mut m = Material { double_sided, ..Material::diffuse("panel", Vec3::ZERO) };
        m.emittance = Vec3::new(2.0, 4.0, 1.0);
        if textured {
            // Texels 255 and 0 (sRGB): mean linear luminance ½.
            s.textures.push(Texture {
                name: "half".into(),
                width: 2,
                height: 1,
                rgba8: vec![255, 255, 255, 255, 0, 0, 0, 255],
            });
            m.emissive_texture = Some(TextureRef::new(0));
        }
        s.materials.push(m);
        let mesh = Mesh {
            name: "panel".into(),
            positions: tri.to_vec(),
            normals: vec![normal; 3],
            uvs: vec![Vec2::ZERO; 3],
            indices: vec![[0, 1, 2]],
            material: 1,
            ..Default::default()
        };
        s.meshes.push(mesh);
        s.instances.push(Instance { mesh: 1, transform: Mat4::IDENTITY });
        meter(&s)
    };
    let emitter = |normal: Vec3, textured: bool| emitter_sided(normal, textured, false);
    let l = lum(Vec3::new(2.0, 4.0, 1.0));
    let at = |q: DVec3| {
        let w = q - centre;
        let d2 = w.length_squared().max(area);
        l * area * (-w.y / d2.sqrt()) / d2
    };
    let want = geometric_mean(grid().into_iter().map(at));
    close(emitter(Vec3::NEG_Y, false), want, "an emitter facing the grid");
    close(emitter(Vec3::NEG_Y, true), 0.5 * want, "a half-lit emissive texture");
    assert_eq!(emitter(Vec3::Y, false), 0.0, "an emitter facing away lights no point");
    close(emitter_sided(Vec3::Y, false, true), want, "a double-sided emitter facing away");
}
