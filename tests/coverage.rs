//! Coverage for thin features (`--coverage thin`): the GPU pass flags what its
//! host twin flags, it only ever adds flags, and on the thin-feature scene it misses fewer
//! features than the decision alone.

mod common;

use common::{assert_no_validation_messages, renderer, small_settings, with_rule, BACKENDS};
use trisample::bench::reference::reference_image;
use trisample::metrics::{compare_with_map, missed_features};
use trisample::oracles::cover::flag_slivers;
use trisample::render::{BackendChoice, RenderSettings, Renderer};
use trisample::sampling::{bits, Coverage, Method, Rule, SamplingParams};
use trisample::scene::suite::thin_scene;

fn settings(size: u32, method: Method, threshold: f32, coverage: Coverage) -> RenderSettings {
    let s = small_settings(size, size);
    let sampling = SamplingParams {
        method,
        levels: 3.into(),
        threshold,
        coverage: Some(coverage),
        ..SamplingParams::from(&s.sampling)
    }
    .settings()
    .unwrap();
    RenderSettings { sampling, ..s }
}

/// The host twin's flags of level `l` as one bool a sample, row-major.
fn twin(r: &Renderer, s: &RenderSettings, level: &trisample::sampling::Level, slack: f32) -> Vec<bool> {
    let words = flag_slivers(r.world_triangles(), &r.screen_camera(s), level, slack);
    (0..level.height)
        .flat_map(|j| (0..level.width).map(move |i| (i, j)))
        .map(|(i, j)| bits::traced(&words, i, j, level.width))
        .collect()
}

/// At τ = ∞ the decision flags nothing, so a decided level's flags are coverage's alone. They
/// must lie between the twin's set with both thresholds narrowed and widened by ε = 10⁻³ px: the
/// GPU projects in f32 in another order (and may fuse multiply-adds), which moves a screen
/// position by about 10⁻⁵ px at these sizes, so only a sample or sliver within ε of the h
/// boundary may go either way. That band is checked to be a small share, so the test is not
/// satisfied by a loose bracket.
#[test]
fn gpu_flags_are_the_host_twins_on_both_lattices_and_back_ends() {
    const EPS: f32 = 1e-3;
    for backend in BACKENDS {
        let mut r = renderer(backend, thin_scene());
        for method in [Method::Quad, Method::Tri] {
            let s = settings(64, method, f32::INFINITY, Coverage::Thin);
            let (_, capture) = r.render_captured(&s).unwrap();
            for l in 0..2 {
                let lc = &capture.levels[l];
                let gpu = lc.flags.as_ref().expect("a decided level's flags");
                let (inner, outer) = (twin(&r, &s, &lc.level, -EPS), twin(&r, &s, &lc.level, EPS));
                let what = format!("{backend:?} {method:?} level {l}");
                for (k, ((&g, &i), &o)) in gpu.iter().zip(&inner).zip(&outer).enumerate() {
                    let (x, y) = (k as u32 % lc.level.width, k as u32 / lc.level.width);
                    assert!(!i || g, "{what}: ({x}, {y}) is in the twin's narrow set, not flagged on the GPU");
                    assert!(!g || o, "{what}: ({x}, {y}) is flagged on the GPU, not in the twin's wide set");
                }
                let (n_in, n_out) = (inner.iter().filter(|&&b| b).count(), outer.iter().filter(|&&b| b).count());
                // The thin scene's wires and slats flag a real share of the level, not all of it.
                assert!(n_in * 50 > gpu.len() && n_out * 2 < gpu.len(), "{what}: {n_in}..{n_out} of {}", gpu.len());
                assert!(n_out - n_in <= n_in / 50 + 2, "{what}: a boundary band of {} samples", n_out - n_in);
                // Coverage's flags are forced (the straddle rule follows them): at τ = ∞ they
                // are all the flags there are, so the two planes agree.
                assert_eq!(lc.forced.as_ref(), Some(gpu), "{what}: the forced plane");
            }
        }
        // Without coverage, τ = ∞ flags nothing: the flags above were coverage's.
        let (_, off) = r.render_captured(&settings(64, Method::Tri, f32::INFINITY, Coverage::Off)).unwrap();
        assert!(off.levels[..2].iter().all(|l| l.flags.as_ref().unwrap().iter().all(|&f| !f)));
        assert_no_validation_messages(&r);
    }
}

/// Coverage only ORs flags in: at τ = 0, where the decision flags every sample already, a frame
/// with it is bit-identical to one without (and costs the same rays). At τ > 0 level 0's flags
/// can only grow, so level 1 traces a superset (deeper levels need not: a level-1 sample traced
/// instead of interpolated changes that level's own decision), and the finest level more.
#[test]
fn coverage_only_adds_flags() {
    let mut r = renderer(BackendChoice::Bvh, thin_scene());
    for method in [Method::Quad, Method::Tri] {
        let off = r.render(&settings(48, method, 0.0, Coverage::Off)).unwrap();
        let thin = r.render(&settings(48, method, 0.0, Coverage::Thin)).unwrap();
        assert_eq!(off.image.pixels, thin.image.pixels, "{method:?} τ = 0");
        assert_eq!(off.hdr, thin.hdr, "{method:?} τ = 0");
        assert_eq!(off.stats.rays, thin.stats.rays);
        let (_, off) = r.render_captured(&settings(48, method, 0.05, Coverage::Off)).unwrap();
        let (_, thin) = r.render_captured(&settings(48, method, 0.05, Coverage::Thin)).unwrap();
        let flags = |c: &trisample::render::Capture| c.levels[0].flags.clone().unwrap();
        for (k, (o, t)) in flags(&off).iter().zip(flags(&thin)).enumerate() {
            assert!(!o || t, "{method:?}: level-0 sample {k} flagged without coverage only");
        }
        let traced = |c: &trisample::render::Capture| {
            c.levels[1].state.iter().map(|&v| v == trisample::layout::STATE_TRACED).collect::<Vec<_>>()
        };
        for (k, (o, t)) in traced(&off).iter().zip(traced(&thin)).enumerate() {
            assert!(!o || t, "{method:?}: level-1 sample {k} traced without coverage only");
        }
        assert!(thin.levels[1].traced() > off.levels[1].traced(), "{method:?}: coverage added no level-1 samples");
        assert!(thin.levels[2].traced() > off.levels[2].traced(), "{method:?}: coverage added no finest samples");
    }
    assert_no_validation_messages(&r);
}

/// The thin scene at 128² (features 0.06 to 1 px wide, all under level 0's 2 px spacing): with
/// coverage the adaptive methods miss no more of the reference's edge pixels than without, and
/// fewer wherever the decision alone misses some.
#[test]
fn coverage_misses_fewer_thin_features() {
    let mut r = renderer(BackendChoice::Bvh, thin_scene());
    let base = small_settings(128, 128);
    let cache = std::env::temp_dir().join(format!("trisample-coverage-{}", std::process::id()));
    let (reference, _) = reference_image(&mut r, &base, 8, &cache).unwrap();
    let edges = r.edge_mask(&base, 8).unwrap();
    for method in [Method::Quad, Method::Tri] {
        for threshold in [0.02, 0.05] {
            let mut missed = |coverage| {
                let f = r.render(&settings(128, method, threshold, coverage)).unwrap();
                let (_, map) = compare_with_map(&f.image, &reference).unwrap();
                (missed_features(&map, &edges), f.stats.rays)
            };
            let (off, off_rays) = missed(Coverage::Off);
            let (thin, thin_rays) = missed(Coverage::Thin);
            eprintln!("{method:?} τ={threshold}: missed {off:.4} → {thin:.4}, rays {off_rays} → {thin_rays}");
            assert!(thin <= off, "{method:?} τ={threshold}: missed {thin} with coverage, {off} without");
            if off > 0.0 {
                assert!(thin < off, "{method:?} τ={threshold}: coverage missed as many ({thin})");
            }
            assert!(thin_rays >= off_rays);
        }
    }
    let _ = std::fs::remove_dir_all(cache);
    assert_no_validation_messages(&r);
}

/// With reuse and a still camera, coverage too leaves complete history alone: at τ = ∞ every
/// sample the frames refine is coverage's, so until history is complete they trace more than
/// level 0, and after it exactly level 0 (a still camera's pixel hits are the previous frame's).
#[test]
fn coverage_refines_nothing_where_history_is_complete() {
    let mut r = renderer(BackendChoice::Bvh, thin_scene());
    let still = settings(48, Method::Tri, f32::INFINITY, Coverage::Thin);
    let level0 = r.render(&settings(48, Method::Tri, f32::INFINITY, Coverage::Off)).unwrap().stats.rays;
    let reuse = RenderSettings {
        sampling: trisample::sampling::SamplingSettings { temporal: true, ..still.sampling.clone() },
        ..still
    };
    r.reset_history();
    let complete = trisample::render::temporal::MAX_FRAMES as usize;
    let rays: Vec<u64> = (0..complete + 1).map(|_| r.render(&reuse).unwrap().stats.rays).collect();
    eprintln!("level 0 alone {level0}; with reuse {rays:?}");
    // Frame 2 on: the pixel hits reused, the lattice jittered (level 0's rays vary a little).
    assert!(rays[1..complete].iter().all(|&n| n > level0 * 2), "coverage refined nothing: {rays:?}");
    let mut last = settings(48, Method::Tri, f32::INFINITY, Coverage::Off);
    last.sampling.offset = trisample::render::temporal::jitter(complete as u64 - 1, 0.5);
    assert_eq!(rays[complete], r.render(&last).unwrap().stats.rays, "rays with complete history");
    assert_no_validation_messages(&r);
}

/// The straddle rule traces where a forced flag reaches whatever the support's colours say: at
/// τ = ∞ no support's range reaches τ and every flag is coverage's, so each level traces exactly
/// what the support rule traces there, and coverage makes that a real share. Were the forced
/// plane not read, the straddle frame would trace only where a whole support is flagged.
#[test]
fn straddle_follows_coverage_flags() {
    let mut r = renderer(BackendChoice::Bvh, thin_scene());
    for method in [Method::Quad, Method::Tri] {
        let base = settings(64, method, f32::INFINITY, Coverage::Thin);
        let (support, straddle) = (with_rule(&base, Rule::Support), with_rule(&base, Rule::Straddle));
        assert_ne!(support.sampling, straddle.sampling);
        let (_, a) = r.render_captured(&support).unwrap();
        let (_, b) = r.render_captured(&straddle).unwrap();
        for l in 1..3 {
            assert_eq!(a.levels[l].state, b.levels[l].state, "{method:?}: level {l}");
        }
        assert!(b.levels[1].traced() * 20 > b.levels[1].state.len(), "{method:?}: {} traced", b.levels[1].traced());
    }
    assert_no_validation_messages(&r);
}
