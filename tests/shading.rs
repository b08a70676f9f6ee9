//! The ray chain of ALGORITHM.md §4 against answers known without a renderer: direct light from
//! an area light (the differential-area-to-rectangle form factor), a mirror, a clear glass of
//! IOR 1, the specialised pipeline against the generic one, and point and directional lights
//! (exact: irradiance I·cosθ/r² and E·cosθ, shadows, the GGX highlight).

mod common;

use common::*;
use glam::{Mat4, Vec2, Vec3};
use trisample::gpu::GpuDesc;
use trisample::render::{BackendChoice, RenderSettings, Renderer};
use trisample::scene::{
    cornell_box, Camera, Instance, Material, Mesh, PunctualKind, PunctualLight, Scene, ShadingFeatures, Texture,
    TextureRef,
};

fn scene(meshes: Vec<Mesh>, materials: Vec<Material>, camera: Camera) -> Scene {
    let instances = (0..meshes.len() as u32).map(|mesh| Instance { mesh, transform: Mat4::IDENTITY }).collect();
    Scene {
        textures: Vec::new(),
        name: "test".into(),
        meshes,
        instances,
        materials,
        camera,
        background: Vec3::ZERO,
        punctual_lights: Vec::new(),
        sky: None,
    }
}

/// Radiance at the image centre (the mean of the 2×2 central pixels).
fn centre_radiance(r: &mut Renderer, s: &RenderSettings) -> f32 {
    let f = r.render(s).unwrap();
    let (w, h) = (s.width as usize, s.height as usize);
    let idx = |x: usize, y: usize| f.hdr[y * w + x][0];
    0.25 * (idx(w / 2 - 1, h / 2 - 1) + idx(w / 2, h / 2 - 1) + idx(w / 2 - 1, h / 2) + idx(w / 2, h / 2))
}

#[test]
fn direct_light_matches_the_rectangle_form_factor() {
    // A diffuse floor (albedo ρ) at y = 0 under a 2×2 emitter of radiance L at height 1, facing
    // down. At the point below the centre the outgoing radiance is ρ·L·F, with F the form factor
    // of four 1×1 corner rectangles: F = 4 · (1/2π)·2·(1/√2)·atan(1/√2) = 0.554132.
    let rho = 0.5;
    let l = 3.0;
    let form_factor = 4.0 * (1.0 / (2.0 * std::f64::consts::PI)) * 2.0 * (0.5f64.sqrt() * (0.5f64.sqrt()).atan());
    let expect = (rho * l) as f64 * form_factor;
    let camera = Camera { eye: Vec3::new(0.0, 0.5, 0.0), target: Vec3::ZERO, up: Vec3::Z, fov_y_deg: 10.0 };
    let s = scene(
        vec![square_y("floor", 3.0, 0.0, 0.0, Vec3::Y, 0), square_y("light", 1.0, 0.0, 1.0, Vec3::NEG_Y, 1)],
        vec![Material::diffuse("floor", Vec3::splat(rho)), emitter(l)],
        camera,
    );
    for backend in BACKENDS {
        let mut r = renderer(backend, s.clone());
        let mut settings = RenderSettings { width: 16, height: 16, light_samples: 1024, ..RenderSettings::default() };
        let got = f64::from(centre_radiance(&mut r, &settings));
        // 1024 stratified points on a light at distance ~1: quadrature error well under 1 %.
        assert!((got - expect).abs() < 0.01 * expect, "{backend:?}: radiance {got}, form factor predicts {expect}");
        settings.light_samples = 16;
        let coarse = f64::from(centre_radiance(&mut r, &settings));
        assert!((coarse - expect).abs() < 0.05 * expect, "{backend:?}: 16 samples give {coarse}, expect {expect}");
        assert_no_validation_messages(&r);
    }
}

/// glTF `doubleSided`: the same emitter as the form-factor test, its normals turned away from the
/// floor. One-sided it lights nothing below and shows black from below; double-sided it lights the
/// floor as the form factor says and shows its radiance on the side its normals do not face.
#[test]
fn a_double_sided_emitter_emits_from_both_sides() {
    let (rho, l) = (0.5f64, 3.0f64);
    let form_factor = 4.0 * (1.0 / (2.0 * std::f64::consts::PI)) * 2.0 * (0.5f64.sqrt() * (0.5f64.sqrt()).atan());
    let below = Camera { eye: Vec3::new(0.0, 0.5, 0.0), target: Vec3::ZERO, up: Vec3::Z, fov_y_deg: 10.0 };
    let up_at_it = Camera { target: Vec3::new(0.0, 1.0, 0.0), ..below.clone() };
    for double_sided in [false, true] {
        let light = Material { double_sided, ..emitter(l as f32) };
        for (camera, want, what) in
            [(below.clone(), rho * l * form_factor, "the floor"), (up_at_it.clone(), l, "the emitter")]
        {
            let s = scene(
                vec![square_y("floor", 3.0, 0.0, 0.0, Vec3::Y, 0), square_y("light", 1.0, 0.0, 1.0, Vec3::Y, 1)],
                vec![Material::diffuse("floor", Vec3::splat(rho as f32)), light.clone()],
                camera,
            );
            let want = if double_sided { want } else { 0.0 };
            for backend in BACKENDS {
                let mut r = renderer(backend, s.clone());
                let settings =
                    RenderSettings { width: 16, height: 16, light_samples: 1024, ..RenderSettings::default() };
                let got = f64::from(centre_radiance(&mut r, &settings));
                // As the form-factor test: 1024 stratified points, quadrature error well under 1 %.
                assert!(
                    (got - want).abs() <= 0.01 * want.max(1e-3),
                    "{backend:?}, double-sided {double_sided}: {what} {got}, want {want}"
                );
                assert_no_validation_messages(&r);
            }
        }
    }
}

#[test]
fn a_mirror_shows_the_emitter_times_its_reflectance() {
    // Looking down at a mirror floor; above the camera an emitter facing down. The centre pixel's
    // ray reflects straight up into the emitter: radiance = reflectance · base colour · L.
    let mut mirror = Material::diffuse("mirror", Vec3::splat(0.9));
    mirror.reflectance = 1.0;
    mirror.roughness = 0.0;
    let camera = Camera { eye: Vec3::new(0.0, 0.5, 0.0), target: Vec3::ZERO, up: Vec3::Z, fov_y_deg: 10.0 };
    let s = scene(
        vec![square_y("mirror", 3.0, 0.0, 0.0, Vec3::Y, 0), square_y("light", 3.0, 0.0, 1.0, Vec3::NEG_Y, 1)],
        vec![mirror, emitter(2.0)],
        camera,
    );
    for backend in BACKENDS {
        let mut r = renderer(backend, s.clone());
        let mut settings = RenderSettings { width: 16, height: 16, light_samples: 4, ..RenderSettings::default() };
        let got = centre_radiance(&mut r, &settings);
        assert!((got - 1.8).abs() < 1e-3, "{backend:?}: {got}");
        // No bounces: the mirror shows nothing (its diffuse share is 0).
        settings.bounces = 0;
        assert_eq!(centre_radiance(&mut r, &settings), 0.0, "{backend:?}");
        assert_no_validation_messages(&r);
    }
}

#[test]
fn clear_glass_of_ior_one_is_invisible() {
    // A pane of transparency 1, IOR 1 between the camera and an emitter: no Fresnel reflection,
    // no bending: the emitter is seen at full radiance through it.
    let mut glass = Material::diffuse("glass", Vec3::ONE);
    glass.transparency = 1.0;
    glass.ior = 1.0;
    glass.roughness = 0.0;
    let camera =
        Camera { eye: Vec3::new(0.0, 0.5, 0.0), target: Vec3::new(0.0, 2.0, 0.0), up: Vec3::Z, fov_y_deg: 10.0 };
    let s = scene(
        vec![square_y("pane", 3.0, 0.0, 1.0, Vec3::NEG_Y, 0), square_y("light", 3.0, 0.0, 1.5, Vec3::NEG_Y, 1)],
        vec![glass, emitter(2.0)],
        camera,
    );
    for backend in BACKENDS {
        let mut r = renderer(backend, s.clone());
        let settings = RenderSettings { width: 16, height: 16, light_samples: 4, ..RenderSettings::default() };
        let got = centre_radiance(&mut r, &settings);
        assert!((got - 2.0).abs() < 1e-3, "{backend:?}: {got}");
        assert!(r.features.refraction && !r.features.reflection);
        assert_no_validation_messages(&r);
    }
}

#[test]
fn specialised_pipelines_render_what_the_generic_one_does() {
    for backend in BACKENDS {
        let desc = GpuDesc { validate: true, ..Default::default() };
        let mut special = Renderer::new(&desc, backend, cornell_box()).unwrap();
        let mut generic = Renderer::with_features(&desc, backend, cornell_box(), ShadingFeatures::ALL).unwrap();
        assert!(!special.features.needs_bounces() && generic.features.needs_bounces());
        let s = small_settings(48, 48);
        let a = special.render(&s).unwrap();
        let b = generic.render(&s).unwrap();
        assert_eq!(a.image, b.image, "{backend:?}");
        assert_eq!(a.stats.rays, b.stats.rays);
        assert_no_validation_messages(&special);
        assert_no_validation_messages(&generic);
    }
    let _ = BackendChoice::Auto;
}

// ---- Punctual lights (KHR_lights_punctual): exact, no sampling involved ----

/// Linear RGB at the image centre (the mean of the 2×2 central pixels).
fn centre_rgb(r: &mut Renderer, s: &RenderSettings) -> Vec3 {
    let f = r.render(s).unwrap();
    let (w, h) = (s.width as usize, s.height as usize);
    let px = |x: usize, y: usize| Vec3::from_slice(&f.hdr[y * w + x][..3]);
    0.25 * (px(w / 2 - 1, h / 2 - 1) + px(w / 2, h / 2 - 1) + px(w / 2 - 1, h / 2) + px(w / 2, h / 2))
}

/// Every channel of `got` within a relative `tol` of `want`.
fn assert_rgb_close(got: Vec3, want: Vec3, tol: f32, what: &str) {
    for c in 0..3 {
        let scale = want[c].abs().max(1e-6);
        assert!((got[c] - want[c]).abs() <= tol * scale, "{what}: channel {c}: got {got}, predicted {want}");
    }
}

/// A diffuse floor (albedo `rho`) at y = 0, seen straight down from y = 0.5 through a 1° field
/// of view, so the central pixels see points within ~1e-4 of the origin.
fn floor_scene(rho: Vec3) -> Scene {
    let camera = Camera { eye: Vec3::new(0.0, 0.5, 0.0), target: Vec3::ZERO, up: Vec3::Z, fov_y_deg: 1.0 };
    scene(vec![square_y("floor", 3.0, 0.0, 0.0, Vec3::Y, 0)], vec![Material::diffuse("floor", rho)], camera)
}

/// A down-facing square of half-size `half` centred at `centre` (an occluder).
fn add_occluder(s: &mut Scene, half: f32, centre: Vec3) {
    let mesh = s.meshes.len() as u32;
    s.meshes.push(square_y("occluder", half, 0.0, 0.0, Vec3::NEG_Y, 0));
    s.instances.push(Instance { mesh, transform: Mat4::from_translation(centre) });
}

#[test]
fn a_point_light_above_a_diffuse_floor_gives_albedo_over_pi_times_i_over_h_squared() {
    let rho = Vec3::new(0.5, 0.25, 0.8);
    let (h, intensity, color) = (2.0f32, 3.0f32, Vec3::new(1.0, 0.5, 2.0));
    let mut s = floor_scene(rho);
    s.punctual_lights.push(PunctualLight::point(Vec3::new(0.0, h, 0.0), color, intensity));
    let want = rho / std::f32::consts::PI * color * intensity / (h * h);
    let mut shadowed = s.clone();
    add_occluder(&mut shadowed, 0.5, Vec3::new(0.0, 1.0, 0.0));
    for backend in BACKENDS {
        let mut r = renderer(backend, s.clone());
        assert!(r.features.punctual && !r.features.needs_bounces());
        let settings = RenderSettings { width: 16, height: 16, light_samples: 4, ..RenderSettings::default() };
        assert_rgb_close(centre_rgb(&mut r, &settings), want, 2e-5, &format!("{backend:?}: point light"));
        // One primary ray and one shadow ray per sample (no area lights: no area shadow rays).
        let frame = r.render(&settings).unwrap();
        assert_eq!(frame.stats.rays, 2 * 16 * 16, "{backend:?}: rays");
        assert_no_validation_messages(&r);
        // An occluder halfway up puts the centre in shadow: exactly dark.
        let mut r = renderer(backend, shadowed.clone());
        assert_eq!(centre_rgb(&mut r, &settings), Vec3::ZERO, "{backend:?}: shadowed point light");
        assert_no_validation_messages(&r);
    }
}

#[test]
fn a_directional_light_at_an_angle_gives_albedo_over_pi_times_e_cos_theta_and_casts_shadows() {
    let rho = Vec3::splat(0.6);
    let theta = 50f32.to_radians();
    let e = 2.5f32;
    // Travels down and towards +x: arrives at angle θ from the floor's normal.
    let direction = Vec3::new(theta.sin(), -theta.cos(), 0.0);
    let mut s = floor_scene(rho);
    s.punctual_lights.push(PunctualLight::directional(direction * 3.0, Vec3::ONE, e));
    let want = rho / std::f32::consts::PI * e * theta.cos();
    // An occluder at height 1 above the camera whose shadow falls on the image centre: it sits
    // tan θ back towards −x.
    let mut shadowed = s.clone();
    add_occluder(&mut shadowed, 0.5, Vec3::new(-theta.tan(), 1.0, 0.0));
    // Beside the shadow: an occluder the light misses leaves the centre lit.
    let mut beside = s.clone();
    add_occluder(&mut beside, 0.5, Vec3::new(theta.tan(), 1.0, 0.0));
    for backend in BACKENDS {
        let settings = RenderSettings { width: 16, height: 16, light_samples: 4, ..RenderSettings::default() };
        let mut r = renderer(backend, s.clone());
        assert_rgb_close(centre_rgb(&mut r, &settings), want, 2e-5, &format!("{backend:?}: directional"));
        assert_no_validation_messages(&r);
        let mut r = renderer(backend, shadowed.clone());
        assert_eq!(centre_rgb(&mut r, &settings), Vec3::ZERO, "{backend:?}: shadowed directional light");
        assert_no_validation_messages(&r);
        let mut r = renderer(backend, beside.clone());
        assert_rgb_close(centre_rgb(&mut r, &settings), want, 2e-5, &format!("{backend:?}: occluder beside"));
        assert_no_validation_messages(&r);
    }
}

#[test]
fn punctual_lights_add_up_and_a_range_window_fades_them() {
    // Two point lights and a directional one: their radiances add. A range beyond the light's
    // height applies glTF's window clamp(1 − (r/range)⁴, 0, 1)²; a range below it darkens fully.
    let rho = Vec3::splat(0.5);
    let pi = std::f32::consts::PI;
    let mut s = floor_scene(rho);
    s.punctual_lights.push(PunctualLight::point(Vec3::new(0.0, 1.0, 0.0), Vec3::ONE, 1.0));
    let mut windowed = PunctualLight::point(Vec3::new(0.0, 2.0, 0.0), Vec3::ONE, 4.0);
    windowed.range = Some(4.0);
    s.punctual_lights.push(windowed);
    let mut cut = PunctualLight::point(Vec3::new(0.0, 3.0, 0.0), Vec3::ONE, 9.0);
    cut.range = Some(2.5);
    s.punctual_lights.push(cut);
    s.punctual_lights.push(PunctualLight::directional(Vec3::NEG_Y, Vec3::ONE, 0.5));
    let window = (1.0f32 - 0.5f32.powi(4)).powi(2);
    let want = rho / pi * (1.0 + 4.0 / 4.0 * window + 0.0 + 0.5);
    for backend in BACKENDS {
        let mut r = renderer(backend, s.clone());
        let settings = RenderSettings { width: 16, height: 16, light_samples: 4, ..RenderSettings::default() };
        assert_rgb_close(centre_rgb(&mut r, &settings), want, 2e-5, &format!("{backend:?}: sum"));
        assert_no_validation_messages(&r);
    }
}

#[test]
fn a_glossy_metal_under_a_point_light_shows_the_ggx_highlight() {
    // A rough metal floor (reflectance 1, roughness r, base colour c) seen straight down with a
    // point light straight above: the glossy share r carries f_GGX(n, n, n)·I/h² with
    // f = D/4 = 1/(4π a²), a = r² (G = 1 at normal incidence); the mirror share sees the black
    // background.
    let r_ = 0.5f32;
    let c = Vec3::new(0.9, 0.6, 0.3);
    let mut metal = Material::diffuse("metal", c);
    metal.reflectance = 1.0;
    metal.roughness = r_;
    let camera = Camera { eye: Vec3::new(0.0, 0.5, 0.0), target: Vec3::ZERO, up: Vec3::Z, fov_y_deg: 1.0 };
    let mut s = scene(vec![square_y("floor", 3.0, 0.0, 0.0, Vec3::Y, 0)], vec![metal], camera);
    let (h, i) = (2.0f32, 3.0f32);
    s.punctual_lights.push(PunctualLight::point(Vec3::new(0.0, h, 0.0), Vec3::ONE, i));
    let a = r_ * r_;
    let f = 1.0 / (4.0 * std::f32::consts::PI * a * a);
    let want = c * r_ * f * i / (h * h);
    for backend in BACKENDS {
        let mut r = renderer(backend, s.clone());
        assert!(r.features.glossy && r.features.punctual);
        let settings = RenderSettings { width: 16, height: 16, light_samples: 4, ..RenderSettings::default() };
        assert_rgb_close(centre_rgb(&mut r, &settings), want, 1e-4, &format!("{backend:?}: GGX highlight"));
        assert_no_validation_messages(&r);
    }
}

#[test]
fn punctual_lights_are_validated() {
    let mut s = floor_scene(Vec3::splat(0.5));
    s.punctual_lights.push(PunctualLight::point(Vec3::ZERO, Vec3::ONE, 1.0));
    s.punctual_lights.push(PunctualLight::directional(Vec3::ZERO, Vec3::ONE, 1.0));
    let err = s.validate().unwrap_err().to_string();
    assert!(err.contains("punctual_lights[1]: direction") && err.contains("non-zero"), "{err}");
    s.punctual_lights[1] = PunctualLight::point(Vec3::ZERO, Vec3::ONE, -1.0);
    let err = s.validate().unwrap_err().to_string();
    assert!(err.contains("punctual_lights[1]: intensity -1"), "{err}");
    s.punctual_lights[1] = PunctualLight::point(Vec3::splat(f32::NAN), Vec3::ONE, 1.0);
    assert!(s.validate().unwrap_err().to_string().contains("punctual_lights[1]: position"));
    s.punctual_lights[1].kind = PunctualKind::Point { position: Vec3::ONE };
    s.punctual_lights[1].range = Some(0.0);
    assert!(s.validate().unwrap_err().to_string().contains("punctual_lights[1]: range"));
    s.punctual_lights[1].range = None;
    s.validate().unwrap();
    // Without punctual lights no loop is compiled in; the scene-info feature follows the scene.
    assert!(!ShadingFeatures::of(&cornell_box()).punctual);
    assert!(ShadingFeatures::of(&s).names().contains(&"punctual lights"));
    assert!(trisample::scene::scene_info(&s, &[]).features_used.iter().any(|f| f == "punctual lights"));
}

// ---- Base-colour textures: sRGB texels, ray-cone mip LOD ----

/// sRGB-encoded 8-bit value to linear.
fn srgb_to_linear(c: u8) -> f32 {
    let c = f32::from(c) / 255.0;
    if c <= 0.04045 {
        c / 12.92
    } else {
        ((c + 0.055) / 1.055).powf(2.4)
    }
}

/// A square texture of `n`×`n` texels whose texel (x, y) is `texel(x, y)` (sRGB RGB).
fn texture(name: &str, n: u32, texel: impl Fn(u32, u32) -> [u8; 3]) -> Texture {
    let mut rgba8 = Vec::new();
    for y in 0..n {
        for x in 0..n {
            let [r, g, b] = texel(x, y);
            rgba8.extend([r, g, b, 255]);
        }
    }
    Texture { name: name.into(), width: n, height: n, rgba8 }
}

/// A white floor of half-size 1 at y = 0 whose uv runs 0..`repeat` across it (u along x, v along
/// z), textured with `tex`, seen straight down from (0, 2, 0) through `fov`°, and lit by a
/// directional light straight down of irradiance π: its radiance is the linear texel colour.
fn textured_floor(tex: Texture, repeat: f32, fov: f32) -> Scene {
    let camera = Camera { eye: Vec3::new(0.0, 2.0, 0.0), target: Vec3::ZERO, up: Vec3::Z, fov_y_deg: fov };
    let mut floor = square_y("floor", 1.0, 0.0, 0.0, Vec3::Y, 0);
    floor.uvs = floor.positions.iter().map(|p| Vec2::new(p.x + 1.0, p.z + 1.0) * 0.5 * repeat).collect();
    let mut m = Material::diffuse("floor", Vec3::ONE);
    m.base_color_texture = Some(TextureRef::new(0));
    let mut s = scene(vec![floor], vec![m], camera);
    s.textures.push(tex);
    s.punctual_lights.push(PunctualLight::directional(Vec3::NEG_Y, Vec3::ONE, std::f32::consts::PI));
    s
}

#[test]
fn a_magnified_checker_texture_shows_its_linear_texel_colours_at_the_predicted_pixels() {
    // 16×16 texels in 2×2 cells of 8×8: cell (0, 0) and (1, 1) coloured, the others white. Each
    // cell covers a world unit; a pixel ~0.045: magnified, level 0, and the cell centres are
    // far from any bilinear blend.
    let colour = [200u8, 100, 50];
    let tex = texture("checker", 16, |x, y| if (x / 8 + y / 8) % 2 == 0 { colour } else { [255; 3] });
    let s = textured_floor(tex, 1.0, 40.0);
    let lin = Vec3::new(srgb_to_linear(colour[0]), srgb_to_linear(colour[1]), srgb_to_linear(colour[2]));
    let (w, h) = (32u32, 32u32);
    for backend in BACKENDS {
        let mut r = renderer(backend, s.clone());
        assert!(r.features.textures, "{backend:?}: texture feature");
        let settings = RenderSettings { width: w, height: h, light_samples: 1, ..RenderSettings::default() };
        let f = r.render(&settings).unwrap();
        for (x, z) in [(-0.5f32, -0.5f32), (0.5, -0.5), (-0.5, 0.5), (0.5, 0.5)] {
            let (px, py) = project(&s, w, h, Vec3::new(x, 0.0, z));
            let got = Vec3::from_slice(&f.hdr[(py * w + px) as usize][..3]);
            // u = (x + 1)/2 picks cell column x > 0, v = (z + 1)/2 the row.
            let coloured = (x > 0.0) == (z > 0.0);
            let want = if coloured { lin } else { Vec3::ONE };
            assert_rgb_close(got, want, 1e-2, &format!("{backend:?}: cell at ({x}, {z}), pixel ({px}, {py})"));
        }
        assert_no_validation_messages(&r);
    }
}

#[test]
fn a_minified_checker_uses_a_coarse_mip_and_matches_uniform_grey() {
    // 64×64 single-texel black/white checker repeated 8 times: 512 texels across the floor's 2
    // world units, ~13 texels a pixel. Its mips average to linear 0.5, stored as sRGB 188, so it
    // must render like a uniform sRGB-188 texture, without aliasing.
    let checker = texture("fine", 64, |x, y| if (x + y) % 2 == 0 { [0; 3] } else { [255; 3] });
    let grey = texture("grey", 1, |_, _| [188; 3]);
    let (w, h) = (32u32, 32u32);
    for backend in BACKENDS {
        let settings = RenderSettings { width: w, height: h, light_samples: 1, ..RenderSettings::default() };
        let mut means = Vec::new();
        for tex in [checker.clone(), grey.clone()] {
            let mut r = renderer(backend, textured_floor(tex, 8.0, 40.0));
            let f = r.render(&settings).unwrap();
            let v: Vec<f64> = f.hdr.iter().map(|p| f64::from(p[1])).collect();
            let mean = v.iter().sum::<f64>() / v.len() as f64;
            let sd = (v.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / v.len() as f64).sqrt();
            assert!(sd < 0.02 * mean, "{backend:?}: pixel-to-pixel deviation {sd} of mean {mean} (aliasing)");
            means.push(mean);
            assert_no_validation_messages(&r);
        }
        assert!(
            (means[0] - means[1]).abs() < 0.03 * means[1],
            "{backend:?}: minified checker mean {} vs uniform grey {}",
            means[0],
            means[1]
        );
    }
}

/// Every sample takes its own footprint on textures: N-rooks 16's finest samples and selective's
/// 16 take ¼ pixel, N-rooks 8's and selective's 8 1/√8, so on the textured stripes τ = 0 equals
/// selective with every pixel flagged; and the footprint setting reaches the GPU (the reference's 1/16 changes a classic
/// frame of the stripes). Here rather than in tests/sampling.rs: scripts/test reruns that file
/// under GPU-assisted validation, whose Debian 12 layer crashes on texture-array pipelines.
#[test]
fn samples_take_their_own_footprint_on_textures() {
    use trisample::sampling::{Finest, Method, SamplingParams};
    let mut r = renderer(BackendChoice::Bvh, trisample::scene::suite::stripes_scene());
    let frame = |p: SamplingParams| RenderSettings {
        width: 48,
        height: 40,
        sampling: p.settings().unwrap(),
        ..RenderSettings::default()
    };
    let selective = SamplingParams {
        method: Method::Selective,
        selective_samples: 16,
        mask_threshold: 0.0,
        ..SamplingParams::default()
    };
    let n16 = r.render(&frame(selective.clone())).unwrap();
    let tri = SamplingParams {
        method: Method::Tri,
        ss: 4,
        levels: 3.into(),
        threshold: 0.0,
        finest: Some(Finest::NRooks16),
        ..SamplingParams::default()
    };
    let t = r.render(&frame(tri.clone())).unwrap();
    assert!(n16.hdr.iter().zip(&t.hdr).all(|(a, b)| a.map(f32::to_bits) == b.map(f32::to_bits)), "tri N-rooks 16 τ=0");
    // N-rooks 8's samples stand for an eighth of a pixel each: 1/√8, selective N = 8's footprint,
    // not its cells' quarter.
    let n8 = r.render(&frame(SamplingParams { selective_samples: 8, ..selective })).unwrap();
    let quad = SamplingParams { method: Method::Quad, finest: Some(Finest::NRooks8), ..tri };
    let q = r.render(&frame(quad)).unwrap();
    assert!(n8.hdr.iter().zip(&q.hdr).all(|(a, b)| a.map(f32::to_bits) == b.map(f32::to_bits)), "quad N-rooks 8 τ=0");
    let classic = frame(SamplingParams::default());
    let mut fine = classic.clone();
    fine.sampling.footprint = Some(1.0 / 16.0);
    let (a, b) = (r.render(&classic).unwrap(), r.render(&fine).unwrap());
    assert_ne!(a.image, b.image, "a sixteenth-pixel footprint samples a finer mip of the stripes");
    assert_no_validation_messages(&r);
}

#[test]
fn texture_errors_name_the_element() {
    let tex = texture("t", 2, |_, _| [255; 3]);
    let mut s = textured_floor(tex, 1.0, 40.0);
    s.materials[0].base_color_texture = Some(TextureRef::new(3));
    let e = s.validate().unwrap_err().to_string();
    assert!(e.contains("materials[0] ('floor')") && e.contains("texture 3 out of range for 1 textures"), "{e}");
    s.materials[0].base_color_texture = Some(TextureRef::new(0));
    s.meshes[0].uvs.pop();
    let e = s.validate().unwrap_err().to_string();
    assert!(e.contains("meshes[0] ('floor'): 3 uvs for 4 positions"), "{e}");
    s.meshes[0].uvs.push(Vec2::new(f32::NAN, 0.0));
    let e = s.validate().unwrap_err().to_string();
    assert!(e.contains("meshes[0] ('floor'): uv 3 is not finite"), "{e}");
    s.meshes[0].uvs[3] = Vec2::ZERO;
    s.textures[0].rgba8.clear();
    let e = s.validate().unwrap_err().to_string();
    assert!(e.contains("textures[0] ('t')"), "{e}");
}
