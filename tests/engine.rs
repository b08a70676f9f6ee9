//! The engine foundation on both trace back-ends: the Cornell box renders with the right colour
//! families, the back-ends agree, frames are bit-identical run to run, and the validation layer
//! (with synchronization validation) stays silent through a full render and teardown.

mod common;

use common::*;
use trisample::render::BackendChoice;
use trisample::scene::cornell_box;

const W: u32 = 96;
const H: u32 = 96;

#[test]
fn cornell_regions_have_the_right_colours() {
    for backend in BACKENDS {
        let frame = render_cornell(backend, &small_settings(W, H));
        save_for_inspection(&frame.image, &format!("cornell_{backend:?}"));
        let scene = cornell_box();
        let mm = |x: f32, y: f32, z: f32| glam::Vec3::new(x, y, z) * 0.001;
        // Left wall (red, x = 552.8..556 mm), half-way up and deep.
        let red = mean_around(&frame.image, &scene, mm(554.0, 400.0, 400.0), 2);
        assert!(
            red[0] > 60.0 && red[0] > 2.0 * red[1] && red[0] > 2.0 * red[2],
            "{backend:?} left wall not red: {red:?}"
        );
        // Right wall (green, x = 0).
        let green = mean_around(&frame.image, &scene, mm(0.0, 400.0, 400.0), 2);
        assert!(
            green[1] > 40.0 && green[1] > 1.5 * green[0] && green[1] > 1.5 * green[2],
            "{backend:?} right wall not green: {green:?}"
        );
        // The light: the centre of the ceiling quad, bright (saturated by the tone curve).
        let light = mean_around(&frame.image, &scene, mm(278.0, 548.3, 279.5), 1);
        assert!(light.iter().all(|&c| c > 200.0), "{backend:?} light not bright: {light:?}");
        // The back wall above the blocks: lit, clearly not black.
        let back = mean_around(&frame.image, &scene, mm(278.0, 420.0, 559.2), 3);
        assert!(back.iter().all(|&c| c > 30.0), "{backend:?} back wall too dark: {back:?}");
        // The ceiling beside the light sees no direct light: it must be darker than the wall.
        let ceiling = mean_around(&frame.image, &scene, mm(100.0, 548.8, 150.0), 1);
        assert!(ceiling[0] < back[0], "{backend:?} ceiling {ceiling:?} not darker than back wall {back:?}");
        let distinct: std::collections::HashSet<_> = frame.image.pixels.iter().collect();
        assert!(distinct.len() > 500, "{backend:?}: only {} distinct colours", distinct.len());
        assert!(frame.hdr.iter().all(|p| p.iter().all(|c| c.is_finite())), "non-finite radiance");
    }
}

#[test]
fn backends_agree() {
    let settings = small_settings(W, H);
    let a = render_cornell(BackendChoice::RayQuery, &settings);
    let b = render_cornell(BackendChoice::Bvh, &settings);
    let n = a.image.pixels.len();
    let mut close = 0;
    let mut sum_abs = 0.0;
    for (p, q) in a.image.pixels.iter().zip(&b.image.pixels) {
        let d = (0..3).map(|c| (i32::from(p[c]) - i32::from(q[c])).abs()).max().unwrap();
        sum_abs += f64::from(d);
        if d <= 2 {
            close += 1;
        }
    }
    // Both back-ends shade from the same world triangles; they differ only in how t and the
    // barycentrics are rounded (hardware-transformed object space vs. the watertight test in
    // camera-relative world space). That moves interior pixels by at most a couple of 8-bit
    // steps, and can flip a primary or shadow ray that grazes an edge to the neighbouring
    // triangle: at 96x96 those are a few edge pixels, so 99 % within 2 steps and a mean
    // difference under half a step.
    let share = close as f64 / n as f64;
    let mean = sum_abs / n as f64;
    assert!(share >= 0.99, "only {:.2} % of pixels within 2/255", share * 100.0);
    assert!(mean < 0.5, "mean max-channel difference {mean:.3}/255");
}

#[test]
fn two_renders_are_bit_identical() {
    for backend in BACKENDS {
        let mut r = renderer(backend, cornell_box());
        let settings = small_settings(W, H);
        let a = r.render(&settings).unwrap();
        let b = r.render(&settings).unwrap();
        assert_eq!(a.image, b.image, "{backend:?}: image differs between runs");
        assert!(
            a.hdr.iter().zip(&b.hdr).all(|(p, q)| p.map(f32::to_bits) == q.map(f32::to_bits)),
            "{backend:?}: radiance differs"
        );
        assert_eq!(a.stats.rays, b.stats.rays, "{backend:?}: ray count differs");
        // A fresh renderer (new device, new BVH / AS build) gives the same image too.
        let c = render_cornell(backend, &settings);
        assert_eq!(a.image, c.image, "{backend:?}: image differs across renderers");
        assert_no_validation_messages(&r);
    }
}

#[test]
fn validation_is_silent_through_render_and_teardown() {
    for backend in BACKENDS {
        let mut r = renderer(backend, cornell_box());
        // Two sizes, so targets are recreated, and an ssaa frame, so the resolve does real work.
        r.render(&small_settings(40, 24)).unwrap();
        let mut s = small_settings(33, 17);
        s.sampling.scheme = trisample::sampling::Scheme::Ssaa { ss: 2 };
        r.render(&s).unwrap();
        let log = r.gpu().validation_log();
        drop(r); // leaks are reported when the device is destroyed
        assert_eq!(log.count(), 0, "{backend:?}: {:#?}", log.messages());
    }
}

#[test]
fn counters_count_every_ray() {
    for backend in BACKENDS {
        let mut r = renderer(backend, cornell_box());
        let mut s = small_settings(32, 32);
        s.light_samples = 0;
        let f = r.render(&s).unwrap();
        // No shadow rays and only diffuse surfaces: exactly one ray per pixel.
        assert_eq!(f.stats.rays, 32 * 32, "{backend:?}");
        assert_eq!(f.stats.samples_traced, 32 * 32);
        s.light_samples = 4;
        let f4 = r.render(&s).unwrap();
        // Shadow rays are cast only towards the light's front side: between 1 and 5 per pixel.
        assert!(f4.stats.rays > 32 * 32 && f4.stats.rays <= 5 * 32 * 32, "{backend:?}: {}", f4.stats.rays);
        assert!(f4.stats.passes.iter().any(|p| p.name == "trace.level0" && p.gpu_ms > 0.0));
    }
}
