//! The methods users pick instead of supersampling: fxaa, upscale (bilinear and edge),
//! checkerboard and selective supersampling, on both back-ends, with the limits that pin each one
//! down.

mod common;

use common::*;
use glam::Vec3;
use trisample::render::{Frame, RenderSettings, Renderer};
use trisample::sampling::{checkerboard_samples, pack, Method, SamplingParams, Upscaler};
use trisample::scene::{cornell_box, Camera, Instance, Material, Scene};

fn bits(hdr: &[[f32; 4]]) -> Vec<[u32; 4]> {
    hdr.iter().map(|p| p.map(f32::to_bits)).collect()
}

fn settings(width: u32, height: u32, sampling: SamplingParams) -> RenderSettings {
    let sampling = sampling.settings().unwrap_or_else(|e| panic!("{sampling:?}: {e:#}"));
    RenderSettings { width, height, light_samples: 2, sampling, ..RenderSettings::default() }
}

fn method(m: Method) -> SamplingParams {
    SamplingParams { method: m, ..SamplingParams::default() }
}

fn every_baseline() -> Vec<SamplingParams> {
    vec![
        method(Method::Fxaa),
        SamplingParams { upscaler: Upscaler::Bilinear, ..method(Method::Upscale) },
        SamplingParams { upscaler: Upscaler::Edge, ..method(Method::Upscale) },
        SamplingParams { scale: 1.5, ..method(Method::Upscale) },
        method(Method::Checkerboard),
        SamplingParams { selective_samples: 4, ..method(Method::Selective) },
        SamplingParams { selective_samples: 8, ..method(Method::Selective) },
        SamplingParams { selective_samples: 16, ..method(Method::Selective) },
    ]
}

fn render(r: &mut Renderer, s: &RenderSettings, what: &str) -> Frame {
    let f = r.render(s).unwrap_or_else(|e| panic!("{what}: {e:#}"));
    assert_finite_frame(&f, what);
    f
}

#[test]
fn every_baseline_counts_its_rays_and_is_finite_and_deterministic() {
    for backend in BACKENDS {
        let mut r = renderer(backend, cornell_box());
        for s in every_baseline() {
            let st = settings(37, 29, s.clone());
            let what = format!("{backend:?} {:?} {:?} ×{} N={}", s.method, s.upscaler, s.scale, s.selective_samples);
            let a = render(&mut r, &st, &what);
            let b = render(&mut r, &st, &what);
            assert_eq!(bits(&a.hdr), bits(&b.hdr), "{what}: not deterministic");
            assert_eq!(a.image, b.image, "{what}");
            assert!(a.stats.rays > 0 && a.stats.rays == b.stats.rays, "{what}: rays {}", a.stats.rays);
            save_for_inspection(&a.image, &format!("baseline-{:?}-{:?}-{}", s.method, s.upscaler, s.selective_samples));
        }
        assert_no_validation_messages(&r);
    }
}

#[test]
fn upscale_at_scale_1_is_classic_and_fewer_pixels_are_fewer_rays() {
    for backend in BACKENDS {
        let mut r = renderer(backend, cornell_box());
        let classic = render(&mut r, &settings(48, 40, method(Method::Classic)), "classic");
        let one = SamplingParams { scale: 1.0, upscaler: Upscaler::Bilinear, ..method(Method::Upscale) };
        let up = render(&mut r, &settings(48, 40, one), "upscale ×1");
        assert_eq!(bits(&up.hdr), bits(&classic.hdr), "{backend:?}: bilinear ×1 radiance");
        assert_eq!(up.image, classic.image, "{backend:?}: bilinear ×1 display");
        assert_eq!(up.stats.rays, classic.stats.rays);
        // The edge upscaler filters and sharpens, so ×1 is not the identity; its display stays close.
        let edge =
            render(&mut r, &settings(48, 40, SamplingParams { scale: 1.0, ..method(Method::Upscale) }), "edge ×1");
        let (close, mean) = display_agreement(&edge.image, &classic.image, 8);
        assert!(close >= 0.9 && mean < 3.0, "{backend:?}: edge ×1 {close} within 8 steps, mean {mean}");
        // ×2 traces a quarter of the pixels (24×20): a quarter of the primary rays.
        let mut s2 = settings(48, 40, SamplingParams { scale: 2.0, ..method(Method::Upscale) });
        s2.light_samples = 0;
        let two = render(&mut r, &s2, "upscale ×2");
        assert_eq!(two.stats.samples_traced, 24 * 20);
        assert_eq!(two.stats.rays, 24 * 20, "{backend:?}: diffuse box without light samples: one ray a pixel");
        assert_no_validation_messages(&r);
    }
}

#[test]
fn checkerboard_traces_half_the_pixels() {
    for backend in BACKENDS {
        let mut r = renderer(backend, cornell_box());
        for (w, h) in [(48, 40), (37, 29), (1, 1), (1, 7), (5, 1)] {
            let mut s = settings(w, h, method(Method::Checkerboard));
            s.light_samples = 0;
            let f = render(&mut r, &s, &format!("checkerboard {w}x{h}"));
            let half = checkerboard_samples(w, h);
            let px = u64::from(w) * u64::from(h);
            assert_eq!(f.stats.samples_traced, half, "{backend:?} {w}x{h}");
            assert!(half * 2 == px || half * 2 == px + 1, "{w}x{h}: {half} is not half of {px} (±1)");
            assert_eq!(f.stats.rays, half, "{backend:?}: one ray a traced pixel");
        }
        // Traced pixels are the classic frame's; the others are a mean of their neighbours.
        let classic = render(&mut r, &settings(48, 40, method(Method::Classic)), "classic");
        let cb = render(&mut r, &settings(48, 40, method(Method::Checkerboard)), "checkerboard");
        for y in 0..40usize {
            for x in 0..48usize {
                let k = y * 48 + x;
                if (x + y) % 2 == 0 {
                    assert_eq!(
                        cb.hdr[k].map(f32::to_bits),
                        classic.hdr[k].map(f32::to_bits),
                        "traced pixel ({x}, {y})"
                    );
                } else {
                    let around: Vec<[f32; 4]> = [(-1i32, 0i32), (1, 0), (0, -1), (0, 1)]
                        .iter()
                        .filter_map(|(dx, dy)| {
                            let (nx, ny) = (x as i32 + dx, y as i32 + dy);
                            ((0..48).contains(&nx) && (0..40).contains(&ny))
                                .then(|| classic.hdr[(ny * 48 + nx) as usize])
                        })
                        .collect();
                    for c in 0..3 {
                        let lo = around.iter().map(|p| p[c]).fold(f32::MAX, f32::min);
                        let hi = around.iter().map(|p| p[c]).fold(0.0, f32::max);
                        assert!(
                            cb.hdr[k][c] >= lo - 1e-6 && cb.hdr[k][c] <= hi + 1e-6,
                            "({x}, {y}) outside its neighbours"
                        );
                    }
                }
            }
        }
        assert_no_validation_messages(&r);
    }
}

/// A flat emitter filling the view: every pixel the same colour.
fn flat_scene() -> Scene {
    let mut s = cornell_box();
    let mut glow = Material::diffuse("glow", Vec3::ZERO);
    glow.emittance = Vec3::new(0.6, 0.3, 0.1);
    s.materials = vec![glow];
    s.meshes = vec![square_y("wall", 50.0, 0.0, 0.0, Vec3::Y, 0)];
    s.instances = vec![Instance { mesh: 0, transform: glam::Mat4::IDENTITY }];
    s.punctual_lights.clear();
    s.camera = Camera { eye: Vec3::new(0.0, 3.0, 0.0), target: Vec3::ZERO, up: Vec3::Z, fov_y_deg: 40.0 };
    s
}

#[test]
fn fxaa_leaves_a_flat_image_unchanged_and_blends_only_near_edges() {
    for backend in BACKENDS {
        let mut r = renderer(backend, flat_scene());
        let classic = render(&mut r, &settings(32, 24, method(Method::Classic)), "flat classic");
        let fxaa = render(&mut r, &settings(32, 24, method(Method::Fxaa)), "flat fxaa");
        assert!(classic.image.pixels.iter().all(|p| *p == classic.image.pixels[0]), "the scene is not flat");
        assert_eq!(fxaa.image, classic.image, "{backend:?}: FXAA changed a flat image");
        assert_eq!(bits(&fxaa.hdr), bits(&classic.hdr), "{backend:?}");
        let mut r = renderer(backend, cornell_box());
        let classic = render(&mut r, &settings(64, 64, method(Method::Classic)), "classic");
        let fxaa = render(&mut r, &settings(64, 64, method(Method::Fxaa)), "fxaa");
        let changed = fxaa.image.pixels.iter().zip(&classic.image.pixels).filter(|(a, b)| a != b).count();
        assert!(changed > 0 && changed < 64 * 64 / 4, "{backend:?}: FXAA changed {changed} of 4096 pixels");
        assert_no_validation_messages(&r);
    }
}

#[test]
fn selective_with_an_empty_mask_is_classic_and_with_a_full_mask_is_its_pattern() {
    for backend in BACKENDS {
        let mut r = renderer(backend, cornell_box());
        let (w, h) = (40u32, 32u32);
        let classic = render(&mut r, &settings(w, h, method(Method::Classic)), "classic");
        for n in [4, 8, 16] {
            let sel = |t: f32| SamplingParams { selective_samples: n, mask_threshold: t, ..method(Method::Selective) };
            let empty = render(&mut r, &settings(w, h, sel(f32::INFINITY)), "empty mask");
            assert_eq!(bits(&empty.hdr), bits(&classic.hdr), "{backend:?} N={n}: empty mask");
            assert_eq!(empty.image, classic.image);
            assert_eq!(empty.stats.rays, classic.stats.rays, "{backend:?} N={n}: no supersample without a flag");
            let full = render(&mut r, &settings(w, h, sel(0.0)), "full mask");
            assert_eq!(full.stats.levels[1].traced, u64::from(w * h * n), "{backend:?} N={n}: every pixel N samples");
            if n == 4 {
                // The rotated grid of the rgss method, stored and averaged the same way.
                let rgss = render(&mut r, &settings(w, h, method(Method::Rgss)), "rgss");
                assert_eq!(bits(&full.hdr), bits(&rgss.hdr), "{backend:?}: full mask N=4 is rgss");
                assert_eq!(full.image, rgss.image);
            } else {
                // N-rooks: the mean of N classic frames shifted to the pattern's positions, each
                // sample as a level stores it (sampling::pack), in the pattern's order.
                let mut sum = vec![[0.0f32; 3]; (w * h) as usize];
                for k in 0..n {
                    let off = trisample::sampling::lattice::supersample_offset(k, n);
                    let shifted = render(
                        &mut r,
                        &settings(w, h, SamplingParams { offset: off, ..method(Method::Classic) }),
                        "classic at a pattern position",
                    );
                    for (acc, p) in sum.iter_mut().zip(&shifted.hdr) {
                        let q = pack::quantize(*p);
                        for c in 0..3 {
                            acc[c] += q[c];
                        }
                    }
                }
                for (k, (g, e)) in full.hdr.iter().zip(&sum).enumerate() {
                    for c in 0..3 {
                        let expect = e[c] / n as f32;
                        // The GPU divides with Vulkan's 2.5-ulp division: a few ulps apart.
                        assert!(
                            (g[c] - expect).abs() <= 1e-6 * (1.0 + expect),
                            "{backend:?} N={n} pixel {k}: {} vs {expect}",
                            g[c]
                        );
                    }
                }
            }
        }
        assert_no_validation_messages(&r);
    }
}
