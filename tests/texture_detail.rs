//! The texture metric (`--metric texture`): a traced coarse sample's texture detail — how far its
//! display colour moves when its base-colour texture is taken at the level's spacing rather than
//! the finest level's — counts as contrast. The GPU's decisions against the host twin on what the
//! frame stored, nothing changed on an untextured scene, and on the textured stripes more
//! refinement where it was missing, with error that does not fall as τ rises.

mod common;

use common::*;
use trisample::bench::reference::reference_image;
use trisample::layout::{STATE_INTERPOLATED, STATE_REUSED, STATE_TRACED};
use trisample::metrics::compare;
use trisample::oracles::{decide, refine};
use trisample::render::{BackendChoice, Capture, RenderSettings};
use trisample::sampling::{Lattice, Method, Metric};
use trisample::scene::suite::stripes_scene;
use trisample::scene::{cornell_box, Scene};

/// The suite's stripes with their texture scaled so that a `size`² frame sees them as a `like`²
/// frame sees the suite's: periods of 0.4–3.8 px at 512², 0.2–1.9 px at 256² (suite.rs). Small
/// test frames of the suite's own stripes see them finer than the finest level's footprint,
/// where every mip the two footprints reach is the same grey and there is no detail to find.
fn stripes_as_at(size: u32, like: u32) -> Scene {
    let mut scene = stripes_scene();
    for mesh in &mut scene.meshes {
        for uv in &mut mesh.uvs {
            *uv *= size as f32 / like as f32;
        }
    }
    scene
}

fn settings(size: u32, method: Method, metric: Metric, lattice: Lattice, threshold: f32) -> RenderSettings {
    // Coverage off: the flags checked here are the decision's alone.
    RenderSettings { sampling: decided_sampling(method, metric, lattice, threshold), ..small_settings(size, size) }
}

/// Each level's share of samples with a texture detail above 0.
fn detailed_share(cap: &Capture, l: usize) -> f64 {
    let d = &cap.levels[l].detail;
    d.iter().filter(|&&v| v > 0.0).count() as f64 / d.len() as f64
}

#[test]
fn gpu_texture_decisions_match_the_host_twin() {
    const TAU: f32 = 0.1;
    for backend in BACKENDS {
        let mut r = renderer(backend, stripes_as_at(64, 512));
        for method in [Method::Quad, Method::Tri] {
            for lattice in [Lattice::Centred, Lattice::Nested] {
                let what = format!("{backend:?} {method:?} {lattice:?}");
                let (_, cap) = r.render_captured(&settings(64, method, Metric::Texture, lattice, TAU)).unwrap();
                for l in 0..2 {
                    let lc = &cap.levels[l];
                    let gpu = lc.decision.as_ref().expect("decided");
                    let twin =
                        decide::decide_detailed(&lc.level, &lc.color, None, Some(&lc.detail), Metric::Texture, TAU);
                    for (k, (g, t)) in gpu.iter().zip(&twin).enumerate() {
                        // The GPU's tone curve may round 1e-5 away from the host's; the detail is
                        // the stored half float on both sides, so a flag may differ only at τ.
                        assert!((g.0 - t.0).abs() <= 1e-5, "{what} level {l} sample {k}: {g:?} {t:?}");
                        if (t.0 - TAU).abs() > 1e-5 {
                            assert_eq!(g.1, t.1, "{what} level {l} sample {k}");
                        }
                    }
                    // Only samples traced at this level carry a detail: reused ones were measured
                    // at the coarser spacing and interpolated ones not at all.
                    for (k, (&d, &s)) in lc.detail.iter().zip(&lc.state).enumerate() {
                        assert!(d == 0.0 || s == STATE_TRACED, "{what} level {l} sample {k}: detail {d}, state {s}");
                    }
                }
                // The stripes are finer than level 0's 2-pixel spacing on most of the plane, so
                // most of level 0 sees detail; the finest level, never decided from, stores none.
                let share = detailed_share(&cap, 0);
                eprintln!("{what}: level 0 {share:.3}, level 1 {:.3}", detailed_share(&cap, 1));
                assert!(share > 0.3, "{what}: {share:.3} of level 0 sees texture detail");
                assert!(cap.levels[2].detail.iter().all(|&d| d == 0.0), "{what}: the finest level has detail");
                // The colour metric writes no detail anywhere.
                let (_, colour) = r.render_captured(&settings(64, method, Metric::Colour, lattice, TAU)).unwrap();
                assert!((0..3).all(|l| detailed_share(&colour, l) == 0.0), "{what}: colour stored a detail");
            }
        }
        assert_no_validation_messages(&r);
    }
}

/// Black and white stripes: a sample on a black texel has no diffuse term at its own footprint
/// (its radiance is exactly 0), but the coarse footprint's grey has one, so it carries detail
/// too, unless both footprints resolve the stripe (near the bottom of the plane). Were black
/// texels skipped, none of them would.
#[test]
fn black_texels_carry_detail() {
    let mut scene = stripes_as_at(64, 512);
    for texture in &mut scene.textures {
        for texel in texture.rgba8.chunks_exact_mut(4) {
            let v = if texel[0] < 128 { 0 } else { 255 };
            texel[..3].fill(v);
        }
    }
    let mut r = renderer(BackendChoice::Bvh, scene);
    for method in [Method::Quad, Method::Tri] {
        let (_, cap) = r.render_captured(&settings(64, method, Metric::Texture, Lattice::Nested, 0.1)).unwrap();
        let lc = &cap.levels[0];
        let black: Vec<f32> =
            lc.color.iter().zip(&lc.detail).filter(|(c, _)| c[..3] == [0.0; 3]).map(|(_, &d)| d).collect();
        let detailed = black.iter().filter(|&&d| d > 0.0).count();
        eprintln!("{method:?}: {detailed} of {} black level-0 samples carry detail", black.len());
        assert!(black.len() >= 20, "{method:?}: only {} samples on black texels", black.len());
        assert!(detailed * 2 > black.len(), "{method:?}: {detailed} of {} black samples carry detail", black.len());
    }
    assert_no_validation_messages(&r);
}

/// The Cornell box has no textures: its samples have no detail, so the texture metric decides
/// exactly as the colour metric does.
#[test]
fn texture_changes_nothing_without_textures() {
    for backend in BACKENDS {
        let mut r = renderer(backend, cornell_box());
        for method in [Method::Quad, Method::Tri] {
            let colour = r.render(&settings(48, method, Metric::Colour, Lattice::Nested, 0.05)).unwrap();
            let texture = r.render(&settings(48, method, Metric::Texture, Lattice::Nested, 0.05)).unwrap();
            assert!(colour.image == texture.image, "{backend:?} {method:?}: the image changed");
            assert_eq!(colour.stats.rays, texture.stats.rays, "{backend:?} {method:?}");
        }
        assert_no_validation_messages(&r);
    }
}

/// On a textured scene the nested lattice's coarse levels also keep each sample's colour at the
/// level's own texture footprint, and that is what the finer level interpolates, alias-free; a
/// reused sample keeps the finest footprint's colour, which it is. On the stripes, against the
/// host twin bit for bit: every interpolated sample is the twin's interpolation of the coarser
/// level's prefiltered colours, every reused one the coarser colour; and interpolating the
/// colours instead would differ somewhere, so the test sees which image was read. The
/// prefiltered images hold what they should: a traced sample's own (its colour where it has no
/// detail), an intermediate level's interpolated or reused value. Neither the
/// untextured Cornell box nor the colour metric keeps prefiltered colours.
#[test]
fn finer_levels_interpolate_the_coarse_footprint() {
    let prefiltered_levels = |cap: &Capture| cap.levels.iter().filter(|l| l.prefiltered.is_some()).count();
    for backend in BACKENDS {
        let mut r = renderer(backend, stripes_as_at(64, 512));
        for method in [Method::Quad, Method::Tri] {
            let what = format!("{backend:?} {method:?}");
            let (_, cap) = r.render_captured(&settings(64, method, Metric::Texture, Lattice::Nested, 0.1)).unwrap();
            let n = cap.levels.len();
            assert_eq!(prefiltered_levels(&cap), n - 1, "{what}: every level but the finest keeps them");
            let (mut differs, mut traced_apart) = (0, 0);
            for (l, lc) in cap.levels.iter().enumerate() {
                // The level's own prefiltered image (every level but the finest): a traced sample
                // without detail holds its colour (nothing moved between the footprints), an
                // interpolated one its interpolated colour, a reused one the coarser level's
                // prefiltered colour.
                let own = lc.prefiltered.as_ref();
                let Some(coarse) = l.checked_sub(1).map(|c| &cap.levels[c]) else {
                    // Level 0 is traced whole.
                    for (k, (&pre, &color)) in own.unwrap().iter().zip(&lc.color).enumerate() {
                        assert!(lc.detail[k] > 0.0 || pre == color, "{what} level 0 sample {k}: no detail");
                        traced_apart += usize::from(pre != color);
                    }
                    continue;
                };
                let pre = coarse.prefiltered.as_ref().unwrap();
                let from_pre = refine::interpolate(&lc.level, &coarse.level, pre, Lattice::Nested);
                let from_colour = refine::interpolate(&lc.level, &coarse.level, &coarse.color, Lattice::Nested);
                for (k, &state) in lc.state.iter().enumerate() {
                    if state == STATE_INTERPOLATED {
                        assert_eq!(lc.color[k], from_pre[k], "{what} level {l} sample {k}");
                        differs += usize::from(from_colour[k] != from_pre[k]);
                        if let Some(own) = own {
                            assert_eq!(own[k], lc.color[k], "{what} level {l} sample {k}: its prefiltered");
                        }
                    } else if state == STATE_REUSED {
                        assert_eq!(lc.color[k], from_colour[k], "{what} level {l} sample {k}: reused");
                        if let Some(own) = own {
                            assert_eq!(own[k], from_pre[k], "{what} level {l} sample {k}: reused, its prefiltered");
                        }
                    } else if let Some(own) = own {
                        assert!(lc.detail[k] > 0.0 || own[k] == lc.color[k], "{what} level {l} sample {k}: no detail");
                        traced_apart += usize::from(own[k] != lc.color[k]);
                    }
                }
            }
            eprintln!(
                "{what}: {differs} interpolated samples differ from the colours' interpolation, {traced_apart} traced"
            );
            assert!(differs > 100, "{what}: only {differs} samples tell the two images apart");
            assert!(
                traced_apart > 100,
                "{what}: only {traced_apart} traced samples have a prefiltered colour of their own"
            );
            let (_, colour) = r.render_captured(&settings(64, method, Metric::Colour, Lattice::Nested, 0.1)).unwrap();
            assert_eq!(prefiltered_levels(&colour), 0, "{what}: the colour metric");
        }
        assert_no_validation_messages(&r);
        let mut cornell = renderer(backend, cornell_box());
        let (_, cap) =
            cornell.render_captured(&settings(48, Method::Quad, Metric::Texture, Lattice::Nested, 0.1)).unwrap();
        assert_eq!(prefiltered_levels(&cap), 0, "{backend:?}: the untextured Cornell box");
    }
}

/// On the stripes at τ = 0.2 the colour metric leaves aliased level-0 samples alone wherever
/// their neighbours happen to agree; the texture metric refines them: more finest samples traced
/// and a lower FLIP. Across τ its error does not fall as τ rises, beyond 1 % (an interpolated
/// sample can land nearer the reference's box average than the traced point it replaces; the
/// image is deterministic, so this is not noise).
#[test]
fn texture_detail_refines_what_colour_interpolates() {
    let mut r = renderer(BackendChoice::Bvh, stripes_as_at(96, 256));
    let base = small_settings(96, 96);
    let dir = std::env::temp_dir().join(format!("trisample-texture-{}", std::process::id()));
    let (reference, _) = reference_image(&mut r, &base, 8, &dir).unwrap();
    for method in [Method::Quad, Method::Tri] {
        let mut run = |metric, tau| {
            let f = r.render(&settings(96, method, metric, Lattice::Nested, tau)).unwrap();
            (compare(&f.image, &reference).unwrap().flip_mean, f.stats.levels[2].traced, f)
        };
        let (colour, colour_traced, _) = run(Metric::Colour, 0.2);
        let (texture, texture_traced, frame) = run(Metric::Texture, 0.2);
        save_for_inspection(&frame.image, &format!("texture-metric-stripes-{method:?}"));
        eprintln!(
            "{method:?} τ 0.2: FLIP {colour:.4} → {texture:.4}, finest traced {colour_traced} → {texture_traced}"
        );
        assert!(texture_traced > colour_traced, "{method:?}: the texture metric traced no more");
        assert!(texture < colour, "{method:?}: FLIP {texture} with texture detail, {colour} without");
        let mut last = 0.0f64;
        for tau in [0.0f32, 0.02, 0.05, 0.1, 0.2, 0.5, f32::INFINITY] {
            let (err, _, _) = run(Metric::Texture, tau);
            assert!(err >= last * 0.99, "{method:?}: FLIP fell from {last} to {err} as τ rose to {tau}");
            last = err;
        }
    }
    let _ = std::fs::remove_dir_all(dir);
    assert_no_validation_messages(&r);
}

/// The straddle rule on a textured frame: its fates are the host twin's, which adds the support's
/// largest texture detail to its colour range, so a support whose blurred coarse colours agree is
/// still traced where the texture under it is finer than the coarse spacing; and that term
/// matters here: some supports it sends to be traced, the colour range alone would not.
#[test]
fn straddle_sees_the_texture_detail_of_its_support() {
    const TAU: f32 = 0.1;
    let mut r = renderer(BackendChoice::Bvh, stripes_as_at(64, 512));
    for method in [Method::Quad, Method::Tri] {
        let s = with_rule(
            &settings(64, method, Metric::Texture, Lattice::Nested, TAU),
            trisample::sampling::Rule::Straddle,
        );
        let (_, cap) = r.render_captured(&s).unwrap();
        let mut by_detail = 0;
        for l in 1..3 {
            let (coarse, fine) = (&cap.levels[l - 1], &cap.levels[l]);
            let (fates, undecided) = straddle_fates(coarse, fine, Lattice::Nested, TAU);
            for (k, (fate, &state)) in fates.iter().zip(&fine.state).enumerate() {
                if undecided[k] {
                    continue;
                }
                assert_eq!(state, fate.state(), "{method:?} level {l}: sample {k}");
            }
            // The same frame's twin without the detail term: what it leaves out, detail traced.
            let flat = vec![0.0; coarse.detail.len()];
            let st = refine::Straddle {
                forced: coarse.forced.as_deref().unwrap(),
                color: &coarse.color,
                detail: &flat,
                threshold: TAU + 1e-5,
            };
            let rule = trisample::sampling::Rule::Straddle;
            let without = refine::refine_with(
                &fine.level,
                &coarse.level,
                coarse.flags.as_deref().unwrap(),
                rule,
                Lattice::Nested,
                Some(st),
            );
            by_detail += (0..fates.len()).filter(|&k| !undecided[k] && fates[k] != without[k]).count();
        }
        assert!(by_detail > 0, "{method:?}: the detail term sent no support to be traced");
    }
    assert_no_validation_messages(&r);
}
