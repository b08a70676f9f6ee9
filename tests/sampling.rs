//! The paper's method on the GPU, on both back-ends: the invariants of ALGORITHM.md §2, the GPU
//! decision and refinement checked against their host twins, refinement that follows edges, and
//! determinism.

mod common;

use common::*;
use glam::{Mat4, Vec3};
use trisample::oracles::{decide, refine, resolve};
use trisample::render::{Capture, DecideInput, RenderSettings};
use trisample::sampling::lattice::coincident;
use trisample::sampling::{
    plan_frame, sample_map, Coverage, Finest, Lattice, Method, Metric, Rule, SamplingParams, TraceMode,
};
use trisample::scene::{cornell_box, Camera, Instance, Material, Mesh, Scene};

const W: u32 = 48;
const H: u32 = 40;

fn settings(method: Method, levels: u32, ss: u32, threshold: f32, rule: Rule, lattice: Lattice) -> RenderSettings {
    RenderSettings {
        width: W,
        height: H,
        sampling: SamplingParams {
            method,
            ss,
            levels: levels.into(),
            threshold,
            rule,
            lattice,
            trace_mode: TraceMode::List,
            offset: [0.0; 2],
            strip_samples: 0,
            // The lattice unless a test names another pattern (rgss_finest, with_finest): τ = 0
            // must equal ssaa's grid sample for sample. Coverage off: the host rule checked here
            // is the decision's (tests/coverage.rs checks coverage's).
            finest: Some(Finest::Lattice),
            coverage: Some(Coverage::Off),
            ..SamplingParams::default()
        }
        .settings()
        .unwrap(),
        ..RenderSettings::default()
    }
}

/// Samples nested τ = 0 traces: every sample of the coarsest level and each finer level's samples
/// that no coarse sample coincides with.
fn nested_full_samples(s: &RenderSettings) -> u64 {
    let plan = plan_frame(s.width, s.height, &s.sampling).unwrap();
    let l = &plan.levels;
    let fresh = |k: usize| {
        let (f, c) = (&l[k], &l[k - 1]);
        (0..f.height as i32)
            .flat_map(|j| (0..f.width as i32).map(move |i| (i, j)))
            .filter(|&(i, j)| f.holds(i, j) && coincident(f, c, i, j).is_none())
            .count() as u64
    };
    u64::from(l[0].width * l[0].height) + (1..l.len()).map(fresh).sum::<u64>()
}

/// The samples of a level's pattern (all but the empty cells of N-rooks 8).
fn held_samples(l: &trisample::sampling::Level) -> u64 {
    (0..l.height as i32).flat_map(|j| (0..l.width as i32).map(move |i| (i, j))).filter(|&(i, j)| l.holds(i, j)).count()
        as u64
}

fn bits(hdr: &[[f32; 4]]) -> Vec<[u32; 4]> {
    hdr.iter().map(|p| p.map(f32::to_bits)).collect()
}

fn max_abs_diff(a: &[[f32; 4]], b: &[[f32; 4]]) -> f32 {
    a.iter().zip(b).flat_map(|(p, q)| (0..3).map(move |k| (p[k] - q[k]).abs())).fold(0.0, f32::max)
}

#[test]
fn tau_zero_equals_full_sampling_at_the_finest_level() {
    for backend in BACKENDS {
        let mut r = renderer(backend, cornell_box());
        let ssaa = r.render(&settings(Method::Ssaa, 1, 2, 0.0, Rule::Parent, Lattice::Centred)).unwrap();
        let tri_full = r.render(&settings(Method::Tri, 1, 2, 0.0, Rule::Parent, Lattice::Centred)).unwrap();
        for rule in [Rule::Parent, Rule::Support] {
            // Centred: every finest sample is traced at the very position ssaa uses: bit-equal.
            let quad = r.render(&settings(Method::Quad, 3, 2, 0.0, rule, Lattice::Centred)).unwrap();
            assert_eq!(bits(&quad.hdr), bits(&ssaa.hdr), "{backend:?} {rule:?}: quad τ=0 ≠ ssaa");
            let tri = r.render(&settings(Method::Tri, 3, 2, 0.0, rule, Lattice::Centred)).unwrap();
            assert_eq!(bits(&tri.hdr), bits(&tri_full.hdr), "{backend:?} {rule:?}: tri τ=0 ≠ full tri lattice");
            // Nested: a reused coarse sample is the fine sample itself. Positions are dyadic
            // ((2i + 1 + shift)·h/2 plus a dyadic origin), so the coarse level computes the very
            // same f32 position, ray and (with the finest level's texture footprint) radiance:
            // bit-equal on every channel too, at full sampling's samples plus the coarse ones past
            // the finest level's extent (levels.rs: a coarser level covers the finer one's).
            for (method, full) in [(Method::Quad, &ssaa), (Method::Tri, &tri_full)] {
                let s = settings(method, 3, 2, 0.0, rule, Lattice::Nested);
                let nested = r.render(&s).unwrap();
                assert_eq!(bits(&nested.hdr), bits(&full.hdr), "{backend:?} {method:?} {rule:?}: nested τ=0 ≠ full");
                assert_eq!(nested.stats.samples_traced, nested_full_samples(&s));
                assert!(nested.stats.samples_traced * 10 <= full.stats.samples_traced * 11, "{method:?}: ≤ 10% extra");
            }
        }
        // The rotated finest grid: every finest sample at rgss's very position (centred), or
        // coarse samples on each pixel's first rotated-grid sample (nested): bit-equal to rgss.
        let rgss = r.render(&settings(Method::Rgss, 1, 2, 0.0, Rule::Parent, Lattice::Centred)).unwrap();
        let mut traced = Vec::new();
        for lattice in [Lattice::Centred, Lattice::Nested] {
            let q = r.render(&rgss_finest(settings(Method::Quad, 3, 2, 0.0, Rule::Support, lattice))).unwrap();
            assert_eq!(bits(&q.hdr), bits(&rgss.hdr), "{backend:?} {lattice:?}: quad rgss τ=0 ≠ rgss");
            traced.push(q.stats.samples_traced);
        }
        let nested = rgss_finest(settings(Method::Quad, 3, 2, 0.0, Rule::Support, Lattice::Nested));
        assert_eq!(traced[1], nested_full_samples(&nested), "nested rgss reuses every coincident coarse ray");
        assert!(traced[1] < traced[0], "{traced:?}");
        // Tri gets the same finest patterns: its coarse levels keep the offset rows, so fewer
        // coarse rays land on a pattern's sample (odd rows sit half a spacing off), but τ = 0
        // still traces every finest position.
        let n16 = r.render(&selective_everywhere(16)).unwrap();
        let n8 = r.render(&selective_everywhere(8)).unwrap();
        for method in [Method::Quad, Method::Tri] {
            for lattice in [Lattice::Centred, Lattice::Nested] {
                let s = rgss_finest(settings(method, 3, 2, 0.0, Rule::Support, lattice));
                let t = r.render(&s).unwrap();
                assert_eq!(bits(&t.hdr), bits(&rgss.hdr), "{backend:?} {method:?} {lattice:?}: rgss τ=0 ≠ rgss");
                assert_eq!(t.stats.samples_traced, nested_or_every(&s, lattice), "{method:?} {lattice:?} rgss");
                // N-rooks 16 at S = 4: each finest sample at selective's position with its
                // footprint (¼ pixel), summed in its order (resolve.comp).
                let s = with_finest(settings(method, 3, 4, 0.0, Rule::Support, lattice), Finest::NRooks16);
                let t = r.render(&s).unwrap();
                assert_eq!(bits(&t.hdr), bits(&n16.hdr), "{backend:?} {method:?} {lattice:?}: N-rooks 16 τ=0");
                assert_eq!(t.stats.samples_traced, nested_or_every(&s, lattice), "{method:?} {lattice:?} N-rooks");
                // N-rooks 8 at S = 4: selective's 8 positions in half the pixel's cells, with
                // their footprint (1/√8 pixel); the empty cells are never traced.
                let s = with_finest(settings(method, 3, 4, 0.0, Rule::Support, lattice), Finest::NRooks8);
                let t = r.render(&s).unwrap();
                assert_eq!(bits(&t.hdr), bits(&n8.hdr), "{backend:?} {method:?} {lattice:?}: N-rooks 8 τ=0");
                assert_eq!(t.stats.samples_traced, nested_or_every(&s, lattice), "{method:?} {lattice:?} N-rooks 8");
            }
            // One level, traced in full: the pattern's 8 samples a pixel, not its 16 cells.
            let s = with_finest(settings(method, 1, 4, 0.0, Rule::Support, Lattice::Centred), Finest::NRooks8);
            let t = r.render(&s).unwrap();
            assert_eq!(bits(&t.hdr), bits(&n8.hdr), "{backend:?} {method:?}: N-rooks 8 at L = 1");
            assert_eq!(t.stats.samples_traced, u64::from(s.width * s.height) * 8, "{method:?}: N-rooks 8 at L = 1");
        }
        assert_no_validation_messages(&r);
    }
}

/// τ = 0's samples: every sample of every level (centred) or `nested_full_samples`.
fn nested_or_every(s: &RenderSettings, lattice: Lattice) -> u64 {
    let plan = plan_frame(s.width, s.height, &s.sampling).unwrap();
    match lattice {
        Lattice::Nested => nested_full_samples(s),
        Lattice::Centred => plan.levels.iter().map(held_samples).sum(),
    }
}

/// Selective supersampling with every pixel flagged: full N-rooks (or, at 4, rotated-grid)
/// supersampling.
fn selective_everywhere(samples: u32) -> RenderSettings {
    let mut s = settings(Method::Classic, 1, 1, 0.0, Rule::Parent, Lattice::Centred);
    let p = SamplingParams {
        method: Method::Selective,
        selective_samples: samples,
        mask_threshold: 0.0,
        ..SamplingParams::default()
    };
    s.sampling = p.settings().unwrap();
    s
}

fn with_finest(mut s: RenderSettings, finest: Finest) -> RenderSettings {
    s.sampling.adaptive_mut().unwrap().finest = finest;
    s
}

fn rgss_finest(s: RenderSettings) -> RenderSettings {
    with_finest(s, Finest::Rgss)
}

#[test]
fn tau_zero_costs_every_level_centred_and_the_finest_nested() {
    let mut r = renderer(trisample::render::BackendChoice::Bvh, cornell_box());
    let mut s = settings(Method::Quad, 3, 2, 0.0, Rule::Parent, Lattice::Centred);
    s.width = 64;
    s.height = 64;
    let centred = r.render(&s).unwrap();
    // Every sample of every level: 33² + 65² + 128² at 64², L = 3, S = 2 (coarser levels are
    // ⌊n/2⌋ + 1 a side, levels.rs), 5.3 samples per screen pixel (the paper's (1/16 + 1/4 + 1)·S²
    // = 5.25 plus the coarse samples past the finest level's extent).
    assert_eq!(centred.stats.samples_traced, 33 * 33 + 65 * 65 + 128 * 128);
    s.sampling.adaptive_mut().unwrap().lattice = Lattice::Nested;
    let nested = r.render(&s).unwrap();
    // S² = 4 a pixel, plus the coarse samples past the finest level's last one.
    assert_eq!(nested.stats.samples_traced, nested_full_samples(&s));
    // Level 1's last row and column (65² − 64²) lie past the finest level; level 0's all coincide.
    assert_eq!(nested.stats.samples_traced, 64 * 64 * 4 + 129);
}

#[test]
fn tau_infinite_shoots_nothing_after_level_0_and_equals_level_0_interpolated_up() {
    for backend in BACKENDS {
        let mut r = renderer(backend, cornell_box());
        for (method, lattice, finest) in [
            (Method::Quad, Lattice::Centred, Finest::Lattice),
            (Method::Tri, Lattice::Centred, Finest::Lattice),
            (Method::Tri, Lattice::Nested, Finest::Lattice),
            (Method::Quad, Lattice::Nested, Finest::Rgss),
            (Method::Tri, Lattice::Nested, Finest::Rgss),
            (Method::Quad, Lattice::Centred, Finest::NRooks16),
            (Method::Tri, Lattice::Nested, Finest::NRooks16),
            (Method::Quad, Lattice::Nested, Finest::NRooks8),
            (Method::Tri, Lattice::Centred, Finest::NRooks8),
        ] {
            let ss = finest.ss().unwrap_or(2);
            let s = with_finest(settings(method, 3, ss, f32::INFINITY, Rule::Support, lattice), finest);
            let (frame, cap) = r.render_captured(&s).unwrap();
            for l in &frame.stats.levels[1..] {
                assert_eq!((l.traced, l.rays), (0, 0), "{backend:?} {method:?}: level {} shot rays", l.level);
            }
            // Host: level 0 (as the GPU traced it) interpolated up level by level, resolved.
            let mut color = cap.levels[0].color.clone();
            for w in cap.levels.windows(2) {
                color = refine::interpolate(&w[1].level, &w[0].level, &color, lattice);
            }
            let screen = resolve::resolve(&cap.levels[2].level, &color, W, H, ss, s.exposure);
            // Same formulas in the same order; only fused multiply-adds on the GPU may round
            // differently: a relative 1e-5 covers that on radiances of order 1.
            for (p, (g, h)) in frame.hdr.iter().zip(&screen).enumerate() {
                for k in 0..3 {
                    assert!(
                        (g[k] - h[k]).abs() <= 1e-5 * (1.0 + h[k].abs()),
                        "{backend:?} {method:?} pixel {p}: {g:?} vs {h:?}"
                    );
                }
            }
        }
        assert_no_validation_messages(&r);
    }
}

#[test]
fn one_level_at_s1_is_classic() {
    for backend in BACKENDS {
        let mut r = renderer(backend, cornell_box());
        let classic = r.render(&settings(Method::Classic, 1, 1, 0.05, Rule::Support, Lattice::Nested)).unwrap();
        let quad = r.render(&settings(Method::Quad, 1, 1, 0.05, Rule::Support, Lattice::Nested)).unwrap();
        assert_eq!(bits(&quad.hdr), bits(&classic.hdr), "{backend:?}");
        assert_eq!(quad.image, classic.image);
    }
}

/// The decisions and fates the host predicts from the GPU's own level textures.
fn check_capture_against_host(cap: &Capture, s: &RenderSettings, what: &str) {
    let sampling = s.sampling.adaptive().expect("an adaptive frame");
    for l in 1..cap.levels.len() {
        let (coarse, fine) = (&cap.levels[l - 1], &cap.levels[l]);
        let gpu_decision = coarse.decision.as_ref().expect("decided level");
        // The frame's own metric (the default's texture detail is the stored one, 0 where untextured).
        let (geo, detail) = (coarse.geo.as_deref(), Some(coarse.detail.as_slice()));
        let host_decision =
            decide::decide_detailed(&coarse.level, &coarse.color, geo, detail, sampling.metric, sampling.threshold);
        for (k, (g, h)) in gpu_decision.iter().zip(&host_decision).enumerate() {
            assert!(
                (g.0 - h.0).abs() <= 1e-5,
                "{what} level {}: contrast of sample {k}: gpu {} host {}",
                l - 1,
                g.0,
                h.0
            );
            if (h.0 - sampling.threshold).abs() > 1e-5 {
                assert_eq!(g.1, h.1, "{what} level {}: flag of sample {k}", l - 1);
            }
        }
        let flags: Vec<bool> = gpu_decision.iter().map(|d| d.1).collect();
        let (fates, undecided) = if sampling.rule == Rule::Straddle {
            common::straddle_fates(coarse, fine, sampling.lattice, sampling.threshold)
        } else {
            let fates = refine::refine(&fine.level, &coarse.level, &flags, sampling.rule, sampling.lattice);
            let n = fates.len();
            (fates, vec![false; n])
        };
        for (k, (fate, &state)) in fates.iter().zip(&fine.state).enumerate() {
            if undecided[k] {
                continue;
            }
            assert_eq!(
                state,
                fate.state(),
                "{what} level {l}: sample {k} of {}x{}",
                fine.level.width,
                fine.level.height
            );
        }
    }
}

#[test]
fn gpu_refinement_matches_the_host_rule_and_counts_every_ray() {
    for backend in BACKENDS {
        let mut r = renderer(backend, cornell_box());
        for method in [Method::Quad, Method::Tri] {
            for rule in Rule::ALL {
                for (lattice, finest) in [
                    (Lattice::Centred, Finest::Lattice),
                    (Lattice::Nested, Finest::Lattice),
                    (Lattice::Centred, Finest::Rgss),
                    (Lattice::Nested, Finest::Rgss),
                    (Lattice::Nested, Finest::NRooks16),
                    (Lattice::Nested, Finest::NRooks8),
                ] {
                    // The straddle rule differs from support only in what it refines, not in
                    // the patterns: two finest patterns on the nested lattice keep the test's time.
                    if rule == Rule::Straddle && !matches!(finest, Finest::Rgss | Finest::NRooks8) {
                        continue;
                    }
                    let ss = finest.ss().unwrap_or(2);
                    let mut s = with_finest(settings(method, 3, ss, 0.05, rule, lattice), finest);
                    s.light_samples = 0; // diffuse Cornell box: exactly one ray per traced sample
                    let (frame, cap) = r.render_captured(&s).unwrap();
                    let what = format!("{backend:?} {method:?} {rule:?} {lattice:?} {finest:?}");
                    check_capture_against_host(&cap, &s, &what);
                    for (stats, lc) in frame.stats.levels.iter().zip(&cap.levels) {
                        assert_eq!(stats.traced as usize, lc.traced(), "{what}: level {} traced", stats.level);
                        assert_eq!(stats.rays, stats.traced, "{what}: level {} rays", stats.level);
                    }
                    assert_eq!(frame.stats.levels[0].traced, frame.stats.levels[0].samples);
                    assert!(frame.stats.levels[2].traced > 0, "{what}: nothing refined");
                }
            }
        }
        // With shadow rays, rays per traced sample is what the chain spawns: at least 1.
        let s = settings(Method::Tri, 3, 2, 0.05, Rule::Support, Lattice::Nested);
        let frame = r.render(&s).unwrap();
        for l in &frame.stats.levels {
            assert!(l.rays >= l.traced && (l.traced == 0 || l.rays > l.traced), "{backend:?}: {l:?}");
        }
        assert_no_validation_messages(&r);
    }
}

/// A deterministic xorshift generator: random textures without a dependency.
struct Rng(u64);
impl Rng {
    fn next(&mut self) -> f32 {
        self.0 ^= self.0 << 13;
        self.0 ^= self.0 >> 7;
        self.0 ^= self.0 << 17;
        (self.0 >> 40) as f32 / (1u64 << 24) as f32
    }
}

#[test]
fn gpu_decision_pass_matches_host_contrast_on_random_textures() {
    let r = renderer(trisample::render::BackendChoice::Bvh, cornell_box());
    let mut rng = Rng(0x9e37_79b9_7f4a_7c15);
    // Odd rows, borders, 1-pixel-wide and 1-pixel-tall levels, a single sample.
    for (w, h) in [(1, 1), (1, 7), (7, 1), (2, 2), (2, 5), (13, 9), (64, 33)] {
        for tri in [false, true] {
            // Radiance up to 4 so the tone curve's shoulder is exercised; some flat patches.
            let colors: Vec<[f32; 4]> = (0..w * h)
                .map(|k| {
                    if k % 5 == 0 {
                        [0.5, 0.5, 0.5, 1.0]
                    } else {
                        [4.0 * rng.next(), 4.0 * rng.next(), 4.0 * rng.next(), 1.0]
                    }
                })
                .collect();
            let tau = 0.2;
            let input = DecideInput { tri, width: w, height: h, colors: &colors, geo: None, metric: Metric::Colour };
            let gpu = r.gpu_decide(&input, tau).unwrap();
            let level = trisample::sampling::plan_levels(w, h, 1, 1, tri, Lattice::Centred).unwrap()[0];
            // The GPU decides on the colours as a level image stores them.
            let stored: Vec<[f32; 4]> = colors.iter().map(|&c| trisample::sampling::pack::quantize(c)).collect();
            let hostd = decide::decide(&level, &stored, tau);
            for (k, (g, hd)) in gpu.iter().zip(&hostd).enumerate() {
                assert!((g.0 - hd.0).abs() <= 1e-5, "{w}x{h} tri={tri} sample {k}: gpu {} host {}", g.0, hd.0);
                if (hd.0 - tau).abs() > 1e-5 {
                    assert_eq!(g.1, hd.1, "{w}x{h} tri={tri} sample {k}");
                }
            }
            if w * h == 1 {
                assert_eq!(gpu[0].0, 0.0, "a lone sample has no pairs: contrast 0");
            }
        }
    }
    assert_no_validation_messages(&r);
}

/// Emissive shapes on black: a vertical edge (left half lit) and a diagonal one (a triangle).
fn edge_scene() -> Scene {
    let mut lit = Material::diffuse("lit", Vec3::ZERO);
    lit.emittance = Vec3::splat(0.8);
    let quad = Mesh {
        name: "left_half".into(),
        positions: vec![
            Vec3::new(-2.0, -2.0, 0.0),
            Vec3::new(0.0, -2.0, 0.0),
            Vec3::new(0.0, 2.0, 0.0),
            Vec3::new(-2.0, 2.0, 0.0),
        ],
        normals: vec![Vec3::Z; 4],
        indices: vec![[0, 1, 2], [0, 2, 3]],
        material: 0,
        ..Default::default()
    };
    // Right half: a triangle whose hypotenuse runs diagonally from (0.2, -0.8) to (0.9, 0.8).
    let tri = Mesh {
        name: "diagonal".into(),
        positions: vec![Vec3::new(0.2, -0.8, 0.0), Vec3::new(0.9, -0.8, 0.0), Vec3::new(0.9, 0.8, 0.0)],
        normals: vec![Vec3::Z; 3],
        indices: vec![[0, 1, 2]],
        material: 0,
        ..Default::default()
    };
    Scene {
        textures: Vec::new(),
        name: "edges".into(),
        meshes: vec![quad, tri],
        instances: vec![
            Instance { mesh: 0, transform: Mat4::IDENTITY },
            Instance { mesh: 1, transform: Mat4::IDENTITY },
        ],
        materials: vec![lit],
        camera: Camera { eye: Vec3::new(0.0, 0.0, 2.0), target: Vec3::ZERO, up: Vec3::Y, fov_y_deg: 53.13 },
        background: Vec3::ZERO,
        punctual_lights: Vec::new(),
        sky: None,
    }
}

#[test]
fn sample_map_refines_along_edges_and_nowhere_flat() {
    for backend in BACKENDS {
        for method in [Method::Quad, Method::Tri] {
            let scene = edge_scene();
            let mut r = renderer(backend, scene.clone());
            let mut s = settings(method, 3, 2, 0.05, Rule::Support, Lattice::Nested);
            s.width = 64;
            s.height = 64;
            let (frame, cap) = r.render_captured(&s).unwrap();
            let finest = sample_map::finest_levels(&cap.level_states(), 64, 64);
            save_for_inspection(
                &sample_map::render_map(&frame.image, &cap.level_states()),
                &format!("edge_map_{backend:?}_{method:?}"),
            );
            // Distance of each pixel centre to the two edges, in pixels (fov 53.13° at distance
            // 2: the view spans y in [-1, 1], 32 px per unit).
            let to_px = |v: f32| v * 32.0;
            let mut on_edge = 0;
            let mut on_edge_refined = 0;
            for y in 0..64u32 {
                for x in 0..64u32 {
                    let wx = (x as f32 + 0.5) / 32.0 - 1.0;
                    let wy = 1.0 - (y as f32 + 0.5) / 32.0;
                    let d_vertical = to_px(wx.abs());
                    // Hypotenuse from (0.2,-0.8) to (0.9,0.8), within the triangle's height span.
                    let (ax, ay, bx, by) = (0.2f32, -0.8f32, 0.9f32, 0.8f32);
                    let len = ((bx - ax).powi(2) + (by - ay).powi(2)).sqrt();
                    let d_diag = if (ay..=by).contains(&wy) {
                        to_px(((bx - ax) * (ay - wy) - (ax - wx) * (by - ay)).abs() / len)
                    } else {
                        f32::MAX
                    };
                    // The triangle's other two edges are axis-aligned; include them as edges too.
                    let d_other = if (0.2..=0.9).contains(&wx) && (-0.8..=0.8).contains(&wy) {
                        to_px((wx - 0.9).abs().min((wy + 0.8).abs()))
                    } else {
                        let dx = (wx - wx.clamp(0.2, 0.9)).abs();
                        let dy = (wy - wy.clamp(-0.8, 0.8)).abs();
                        to_px(dx.max(dy))
                    };
                    let d = d_vertical.min(d_diag).min(d_other);
                    let level = finest[(y * 64 + x) as usize];
                    if d > 6.0 {
                        assert_eq!(
                            level, 0,
                            "{backend:?} {method:?}: refined in a flat region at ({x},{y}), {d:.1} px from an edge"
                        );
                    }
                    if d_vertical <= 1.0 || (d_diag <= 1.0 && d_other > 2.0) {
                        on_edge += 1;
                        if level == 2 {
                            on_edge_refined += 1;
                        }
                    }
                }
            }
            assert!(on_edge > 60, "test geometry: only {on_edge} edge pixels");
            assert!(
                on_edge_refined * 10 >= on_edge * 9,
                "{backend:?} {method:?}: {on_edge_refined}/{on_edge} edge pixels refined to the finest level"
            );
            assert_no_validation_messages(&r);
        }
    }
}

#[test]
fn adaptive_frames_are_deterministic() {
    for backend in BACKENDS {
        let mut r = renderer(backend, cornell_box());
        for trace_mode in [TraceMode::List, TraceMode::Flags] {
            let mut s = settings(Method::Tri, 3, 2, 0.03, Rule::Support, Lattice::Nested);
            s.sampling.trace_mode = trace_mode;
            let a = r.render(&s).unwrap();
            let b = r.render(&s).unwrap();
            assert_eq!(bits(&a.hdr), bits(&b.hdr), "{backend:?} {trace_mode:?}");
            let counts =
                |f: &trisample::render::Frame| f.stats.levels.iter().map(|l| (l.traced, l.rays)).collect::<Vec<_>>();
            assert_eq!(counts(&a), counts(&b));
        }
        // Both trace modes shoot the same samples and give the same image.
        let mut s = settings(Method::Quad, 3, 2, 0.03, Rule::Parent, Lattice::Centred);
        let list = r.render(&s).unwrap();
        s.sampling.trace_mode = TraceMode::Flags;
        let flags = r.render(&s).unwrap();
        assert_eq!(bits(&list.hdr), bits(&flags.hdr), "{backend:?}: list vs flags");
        assert_eq!(max_abs_diff(&list.hdr, &flags.hdr), 0.0);
        assert_no_validation_messages(&r);
    }
}
