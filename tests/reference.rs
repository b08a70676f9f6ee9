//! The ruler: the reference's pattern shares no position with any method's, its floor is
//! measured and conservative, its cache key covers what changes the image, and the bench's
//! confirmed equal-quality crossings are renders.

mod common;

use common::*;
use glam::{Vec3, Vec4};
use std::collections::HashSet;
use trisample::bench::reference::pattern::sub_frame_offset;
use trisample::bench::reference::{reference, scene_key, Exact, ReferencePattern};
use trisample::metrics::compare;
use trisample::render::temporal::jitter;
use trisample::render::{BackendChoice, RenderSettings};
use trisample::sampling::lattice::{position, supersample_offset};
use trisample::sampling::{plan_frame, Finest, Lattice, Method, SamplingParams, SamplingSettings, Scheme};
use trisample::scene::{apply_lighting, cornell_box, default_rig, BackgroundChoice, LightsChoice};
use trisample::scene::{PunctualKind, PunctualLight, Scene, Texture, TextureRef};
use trisample::shaders::Backend;

type Pos = [Exact; 2];

/// Every sub-pixel position (fractional parts, exactly) of a method's frame: the levels' samples
/// over the first 4×4 pixels (the patterns repeat every pixel at the finest level and every
/// 2^(L-1)/S pixels at the coarsest, at most 16 at S = 1, L = 5; 4×4 covers a period of every
/// level up to spacing 4, and a level of wider spacing has all its samples in a finer one).
fn method_positions(s: &SamplingSettings, out: &mut HashSet<Pos>) {
    let plan = plan_frame(64, 64, s).unwrap_or_else(|e| panic!("{s:?}: {e:#}"));
    for l in &plan.levels {
        let n = ((4.0 / l.spacing).ceil() as i32 + 1).min(l.width as i32);
        for j in 0..n.min(l.height as i32) {
            for i in 0..n {
                out.insert(position(l, i, j).map(|c| Exact::of_f32(c).fract()));
            }
        }
    }
    if let Scheme::Selective(sel) = s.scheme {
        // Pixel centre + supersample_offset(k, n) (lattice.glsl and its host twin).
        for k in 0..sel.samples {
            out.insert(supersample_offset(k, sel.samples).map(|c| Exact::of_f32(0.5 + c).fract()));
        }
    }
}

fn every_method() -> Vec<SamplingSettings> {
    let base = SamplingParams::default;
    let mut p = vec![SamplingParams { method: Method::Classic, ..base() }];
    for ss in [1, 2, 4, 8, 16] {
        p.push(SamplingParams { method: Method::Ssaa, ss, ..base() });
        for method in [Method::Quad, Method::Tri] {
            for lattice in [Lattice::Centred, Lattice::Nested] {
                for levels in 1..=4 {
                    p.push(SamplingParams { method, ss, levels: levels.into(), lattice, ..base() });
                }
            }
        }
    }
    p.push(SamplingParams { method: Method::Rgss, ..base() });
    for method in [Method::Quad, Method::Tri] {
        for lattice in [Lattice::Centred, Lattice::Nested] {
            p.push(SamplingParams { method, ss: 2, levels: 3.into(), lattice, finest: Some(Finest::Rgss), ..base() });
            p.push(SamplingParams {
                method,
                ss: 4,
                levels: 4.into(),
                lattice,
                finest: Some(Finest::NRooks16),
                ..base()
            });
            p.push(SamplingParams {
                method,
                ss: 4,
                levels: 4.into(),
                lattice,
                finest: Some(Finest::NRooks8),
                ..base()
            });
        }
    }
    p.push(SamplingParams { method: Method::Checkerboard, ..base() });
    p.push(SamplingParams { method: Method::Fxaa, ..base() });
    for n in [4, 8, 16] {
        p.push(SamplingParams { method: Method::Selective, selective_samples: n, ..base() });
    }
    for scale in [1.25, 1.5, 2.0, 3.0, 4.0] {
        p.push(SamplingParams { method: Method::Upscale, scale, ..base() });
    }
    let mut v: Vec<SamplingSettings> =
        p.iter().map(|p| p.settings().unwrap_or_else(|e| panic!("{p:?}: {e:#}"))).collect();
    // Reuse across frames moves the lattice by a jitter (render/temporal.rs) each frame.
    let mut jittered = Vec::new();
    for s in &v {
        if s.method().supports_temporal() {
            for k in 0..16 {
                let spacing = 1.0 / s.effective_ss() as f32;
                jittered.push(SamplingSettings { offset: jitter(k, spacing), temporal: true, ..s.clone() });
            }
        }
    }
    v.extend(jittered);
    v
}

#[test]
fn the_reference_shares_no_position_and_no_coordinate_with_any_method() {
    let mut methods = HashSet::new();
    for s in every_method() {
        method_positions(&s, &mut methods);
    }
    assert!(methods.len() > 500, "only {} method positions: the enumeration is broken", methods.len());
    let (xs, ys): (HashSet<Exact>, HashSet<Exact>) =
        (methods.iter().map(|p| p[0]).collect(), methods.iter().map(|p| p[1]).collect());
    for f in [2u32, 4, 8, 16, 32] {
        for p in ReferencePattern::new(f).positions() {
            // Exact rationals: equal only if they are the same number.
            assert!(!methods.contains(&p), "F={f}: {p:?} is a method's sample position");
            assert!(!xs.contains(&p[0]) && !ys.contains(&p[1]), "F={f}: {p:?} shares a coordinate with a method");
        }
    }
    // The check can fail: the old regular 8×8 grid ((k + ½)/8) sat on N-rooks 8's positions.
    let old: Vec<Pos> = (0..8).map(|k| [Exact::new(2 * k + 1, 16), Exact::new(2 * ((3 * k) % 8) + 1, 16)]).collect();
    assert!(old.iter().all(|p| methods.contains(p)), "N-rooks 8 missing from the enumeration");
}

#[test]
fn positions_as_the_gpu_rounds_them_stay_off_every_method_up_to_the_widest_frame() {
    // The GPU computes origin + (i + ½) in f32 (lattice.glsl `sample_position`, h = 1 for
    // classic): far from the origin the sum rounds. Up to `max_side` no rounded reference
    // position may land on a method's position or coordinate.
    let mut methods = HashSet::new();
    every_method().iter().for_each(|s| method_positions(s, &mut methods));
    let (xs, ys): (HashSet<Exact>, HashSet<Exact>) =
        (methods.iter().map(|p| p[0]).collect(), methods.iter().map(|p| p[1]).collect());
    for f in [2u32, 8, 16, 32] {
        let pattern = ReferencePattern::new(f);
        let max = pattern.max_side();
        for i in [0u32, 1, 255, 511, 1023, 2047, 4095, 8191].into_iter().filter(|&i| i < max) {
            for p in pattern.positions() {
                let o = sub_frame_offset(p);
                let at = o.map(|o| Exact::of_f32(o + (i as f32 + 0.5)).fract());
                assert!(!xs.contains(&at[0]) && !ys.contains(&at[1]), "F={f}, pixel {i}: {p:?} rounds to {at:?}");
            }
        }
    }
    assert_eq!((ReferencePattern::new(16).max_side(), ReferencePattern::new(32).max_side()), (8191, 2047));
    // Beyond it the reference is refused with the limit named, before anything renders.
    let mut r = renderer(BackendChoice::Bvh, cornell_box());
    let e = reference(&mut r, &small_settings(4096, 8), 32, &tmp_cache("wide")).unwrap_err().to_string();
    assert!(e.contains("at most 2047 pixels a side"), "{e}");
    assert!(reference(&mut r, &small_settings(8, 8), 3, &tmp_cache("odd")).is_err());
}

fn settings(size: u32) -> RenderSettings {
    RenderSettings { light_samples: 2, ..small_settings(size, size) }
}

#[test]
fn the_reference_converges_and_its_floor_overstates_its_error() {
    let mut r = renderer(BackendChoice::Bvh, cornell_box());
    let s = settings(32);
    let dir = tmp_cache("converge");
    let refs: Vec<_> = [4u32, 8, 16].iter().map(|&f| reference(&mut r, &s, f, &dir).unwrap()).collect();
    save_for_inspection(&refs[1].image, "reference-cornell-8");
    assert!(refs.iter().all(|rf| !rf.cached && rf.floor.flip_mean.is_finite() && rf.floor.flip_mean > 0.0));
    // The Cornell box is not flat: the reference has the light, the walls and the shadows.
    let (lo, hi) = refs[1].image.pixels.iter().fold((255u8, 0u8), |(a, b), p| (a.min(p[1]), b.max(p[1])));
    assert!(hi - lo > 100, "reference has no contrast: {lo}..{hi}");
    let d4 = compare(&refs[0].image, &refs[2].image).unwrap();
    let d8 = compare(&refs[1].image, &refs[2].image).unwrap();
    eprintln!(
        "d(4,16) {:.5} d(8,16) {:.5} floors {:?}",
        d4.flip_mean,
        d8.flip_mean,
        refs.iter().map(|r| r.floor.flip_mean).collect::<Vec<_>>()
    );
    assert!(d8.flip_mean < d4.flip_mean, "8×8 is not closer to 16×16 than 4×4: {d8:?} {d4:?}");
    assert!(refs[1].floor.flip_mean < refs[0].floor.flip_mean && refs[2].floor.flip_mean < refs[1].floor.flip_mean);
    // The floor is an upper bound of the reference's error: the 8×8 floor is at least its
    // distance to the denser 16×16 (which is itself closer to the truth).
    assert!(
        refs[1].floor.flip_mean >= d8.flip_mean,
        "floor {} below d(8,16) {}",
        refs[1].floor.flip_mean,
        d8.flip_mean
    );
    assert!(refs[1].floor.mse >= d8.mse, "floor MSE {} below d(8,16) {}", refs[1].floor.mse, d8.mse);
    // From the cache: the same image and floor.
    let again = reference(&mut r, &s, 8, &dir).unwrap();
    assert!(again.cached && again.image == refs[1].image && again.floor == refs[1].floor);
    let _ = std::fs::remove_dir_all(dir);
    assert_no_validation_messages(&r);
}

fn tmp_cache(name: &str) -> std::path::PathBuf {
    std::env::temp_dir().join(format!("trisample-reference-{name}-{}", std::process::id()))
}

/// The Cornell box with a texture on its first material, so a texel can change.
fn textured() -> Scene {
    let mut s = cornell_box();
    s.textures.push(Texture { name: "t".into(), width: 2, height: 2, rgba8: vec![200; 16] });
    s.materials[0].base_color_texture = Some(TextureRef::new(0));
    for m in &mut s.meshes {
        m.uvs = vec![glam::Vec2::ZERO; m.positions.len()];
    }
    s
}

#[test]
fn changing_what_the_image_shows_misses_the_cache() {
    let s = settings(16);
    let base = textured();
    let key = |scene: &Scene, backend, s: &RenderSettings, f| scene_key(scene, backend, s, f);
    let k0 = key(&base, Backend::Bvh, &s, 8);
    let mut changed: Vec<(&str, Scene)> = Vec::new();
    let mut edit = |what, f: &dyn Fn(&mut Scene)| {
        let mut sc = base.clone();
        f(&mut sc);
        changed.push((what, sc));
    };
    edit("a punctual light", &|sc| {
        sc.punctual_lights.push(PunctualLight {
            kind: PunctualKind::Point { position: Vec3::ONE },
            color: Vec3::ONE,
            intensity: 1.0,
            range: None,
        })
    });
    edit("the sky", &|sc| sc.sky = Some(default_rig(sc).1));
    edit("a texel", &|sc| sc.textures[0].rgba8[5] = 7);
    edit("a material's roughness", &|sc| sc.materials[1].roughness *= 0.5);
    edit("the camera", &|sc| sc.camera.eye.x += 1e-3);
    edit("the background", &|sc| sc.background = Vec3::splat(0.25));
    edit("a uv", &|sc| sc.meshes[0].uvs[0].x = 0.5);
    edit("a vertex colour", &|sc| sc.meshes[0].colors = vec![Vec4::ONE; sc.meshes[0].positions.len()]);
    edit("an instance", &|sc| sc.instances[0].transform.w_axis.x += 1e-3);
    for (what, sc) in &changed {
        assert_ne!(key(sc, Backend::Bvh, &s, 8), k0, "changing {what} keeps the reference key");
    }
    let frame = |f: &dyn Fn(&mut RenderSettings)| {
        let mut t = s.clone();
        f(&mut t);
        key(&base, Backend::Bvh, &t, 8)
    };
    assert_ne!(frame(&|t| t.light_samples = 3), k0, "light samples");
    assert_ne!(frame(&|t| t.bounces = 1), k0, "bounces");
    assert_ne!(frame(&|t| t.exposure = 2.0), k0, "exposure");
    assert_ne!(frame(&|t| t.width = 17), k0, "size");
    assert_ne!(key(&base, Backend::RayQuery, &s, 8), k0, "back-end");
    assert_ne!(key(&base, Backend::Bvh, &s, 16), k0, "factor");
    // The method being measured does not change its reference: one reference for the sweep.
    let tri = |t: &mut RenderSettings| {
        t.sampling =
            SamplingParams { method: Method::Tri, ss: 4, ..SamplingParams::from(&t.sampling) }.settings().unwrap()
    };
    assert_eq!(frame(&tri), k0);
    assert_eq!(key(&Scene { name: "renamed".into(), ..base.clone() }, Backend::Bvh, &s, 8), k0);
}

#[test]
fn a_scene_with_other_lights_renders_its_own_reference() {
    // The case the old key missed: the same room with its own lights, then with the rig added.
    let s = settings(16);
    let dir = tmp_cache("lights");
    let mut own = cornell_box();
    apply_lighting(&mut own, LightsChoice::Scene, BackgroundChoice::Auto);
    let mut both = cornell_box();
    apply_lighting(&mut both, LightsChoice::Both, BackgroundChoice::Auto);
    let mut r = renderer(BackendChoice::Bvh, own);
    let a = reference(&mut r, &s, 2, &dir).unwrap();
    let mut r2 = renderer(BackendChoice::Bvh, both);
    let b = reference(&mut r2, &s, 2, &dir).unwrap();
    assert!(!a.cached && !b.cached, "the second scene's reference came from the first's cache");
    assert_ne!(a.image, b.image);
    let _ = std::fs::remove_dir_all(dir);
    assert_no_validation_messages(&r);
    assert_no_validation_messages(&r2);
}
