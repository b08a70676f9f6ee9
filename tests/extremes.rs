//! Numerical stability at the extremes: degenerate and huge image shapes, τ at its limits, scenes
//! scaled by 1e-4 and 1e6 and moved 1e6 away from the origin, grazing and badly placed cameras,
//! materials at the ends of their ranges, bounce limits, degenerate geometry and a million
//! overlapping triangles. Every case runs on both trace back-ends (and, where it is about
//! sampling, for every method) and checks: no NaN/Inf in the radiance or the statistics, no hang,
//! no validation message, and a bounded error against the case's own reference, each bound
//! argued where it is asserted. docs/ROBUSTNESS.md holds the figures these tests print
//! (`cargo test --test extremes -- --nocapture`, lines starting `[extremes]`).

mod common;

use common::*;
use glam::{Mat4, Vec3};
use std::time::{Duration, Instant};
use trisample::layout::{STATE_INTERPOLATED, STATE_REUSED, STATE_TRACED};
use trisample::oracles::{
    decide,
    refine::{self, Fate},
    resolve,
};
use trisample::render::{BackendChoice, Capture, Frame, RenderSettings, Renderer};
use trisample::sampling::levels::max_levels;
use trisample::sampling::{Lattice, Method, SamplingParams, SamplingSettings};
use trisample::scene::{cornell_box, Camera, Instance, Material, Mesh, Scene};

// ---------------------------------------------------------------------------------------------
// Shared pieces

/// A grep-able line for docs/ROBUSTNESS.md.
fn report(case: &str, backend: BackendChoice, figure: impl std::fmt::Display) {
    println!("[extremes] {case} | {backend:?} | {figure}");
}

fn params(method: Method, ss: u32, levels: u32, threshold: f32) -> SamplingParams {
    // The lattice finest level, not the CLI's rotated grid: at τ = 0 these frames must equal
    // ssaa's grid sample for sample. Coverage off: the host twins checked here are the decision's.
    SamplingParams { method, ss, levels: levels.into(), threshold, ..SamplingParams::default() }.plain()
}

fn sampling(method: Method, ss: u32, levels: u32, threshold: f32) -> SamplingSettings {
    params(method, ss, levels, threshold).settings().unwrap()
}

fn frame_settings(width: u32, height: u32, light_samples: u32, sampling: SamplingSettings) -> RenderSettings {
    RenderSettings { width, height, light_samples, sampling, ..RenderSettings::default() }
}

/// Every method at a representative setting (S = 2, L = 3 where the image allows, τ = 0.05), in
/// the flat form.
fn every_method_params(width: u32, height: u32) -> Vec<SamplingParams> {
    let levels = 3.min(max_levels(width, height, 2, true));
    vec![
        params(Method::Classic, 1, 1, 0.05),
        params(Method::Ssaa, 2, 1, 0.05),
        params(Method::Rgss, 2, 1, 0.05),
        params(Method::Quad, 2, levels, 0.05),
        params(Method::Tri, 2, levels, 0.05),
    ]
}

/// Every method at a representative setting (S = 2, L = 3 where the image allows, τ = 0.05).
fn every_method(width: u32, height: u32) -> Vec<SamplingSettings> {
    every_method_params(width, height).iter().map(|p| p.settings().unwrap()).collect()
}

fn label(s: &SamplingSettings) -> String {
    match s.method() {
        Method::Classic | Method::Rgss => s.method().name().to_string(),
        Method::Ssaa => format!("ssaa S={}", s.effective_ss()),
        _ => format!("{} S={} L={} τ={}", s.method().name(), s.effective_ss(), s.levels(), s.threshold().unwrap()),
    }
}

fn render_checked(r: &mut Renderer, s: &RenderSettings, what: &str) -> Frame {
    let frame = r.render(s).unwrap_or_else(|e| panic!("{what}: {e:#}"));
    assert_finite_frame(&frame, what);
    frame
}

fn bits(hdr: &[[f32; 4]]) -> Vec<[u32; 4]> {
    hdr.iter().map(|p| p.map(f32::to_bits)).collect()
}

fn rgb(p: &[f32; 4]) -> [f32; 3] {
    [p[0], p[1], p[2]]
}

/// Radiance of two renders that shoot the same rays up to f32 rounding of the ray directions:
/// (pixels whose largest channel differs by more than 1e-4·(1 + |ref|), largest such difference).
fn same_ray_mismatch(test: &[[f32; 4]], reference: &[[f32; 3]]) -> (usize, f32) {
    assert_eq!(test.len(), reference.len());
    let mut bad = 0;
    let mut worst = 0.0f32;
    for (t, r) in test.iter().zip(reference) {
        let d = (0..3).map(|k| (t[k] - r[k]).abs() / (1.0 + r[k].abs())).fold(0.0, f32::max);
        worst = worst.max(d);
        if d > 1e-4 {
            bad += 1;
        }
    }
    (bad, worst)
}

/// The pixel a test reads as "the centre": with odd sides, the one whose ray is `forward` itself.
fn centre(frame: &Frame, width: u32, height: u32) -> [f32; 3] {
    rgb(&frame.hdr[((height / 2) * width + width / 2) as usize])
}

// ---------------------------------------------------------------------------------------------
// Image shapes: 1×1, 2×1, 1×4096, 4096×16, 333×197 for every method.
//
// References. Each sampling pattern of the non-adaptive methods is a subset of the pixel centres
// of a classic render of the same camera at an integer multiple of the size (same aspect, so the
// same frustum): classic W×H pixel (x, y) is pixel (3x+1, 3y+1) of classic 3W×3H; ssaa S takes
// the S×S box of classic SW×SH; rgss's four rotated-grid points (x + 3/8, y + 1/8),
// (x + 7/8, y + 3/8), (x + 1/8, y + 5/8), (x + 5/8, y + 7/8) are pixel centres of classic 4W×4H.
// The two renders compute the same directions by different float expressions, so they agree to
// rounding except where a ray that grazes an edge flips to the other side: at most 1 % of pixels
// may differ by more than 1e-4 relative. (The supersampled methods store their samples as half floats;
// the references quantize the classic samples the same way before averaging.) The adaptive methods are checked against their host
// twins on the GPU's own level textures (decision, refinement, interpolation, resolve: same
// formulas, a relative 1e-5 for fused multiply-adds), and at τ = 0 against full sampling (bit
// for bit with the centred lattice).

const SHAPE_LIGHT_SAMPLES: u32 = 2;

/// A classic sample as a level image would store it (the shape tests run at exposure 1).
fn stored(p: [f32; 4]) -> [f32; 4] {
    trisample::sampling::pack::quantize(p)
}

fn classic_at(r: &mut Renderer, width: u32, height: u32, what: &str) -> Frame {
    let s = frame_settings(width, height, SHAPE_LIGHT_SAMPLES, sampling(Method::Classic, 1, 1, 0.05));
    render_checked(r, &s, what)
}

fn check_same_rays(test: &Frame, reference: &[[f32; 3]], what: &str, backend: BackendChoice) {
    let (bad, worst) = same_ray_mismatch(&test.hdr, reference);
    let allowed = test.hdr.len() / 100;
    report(
        what,
        backend,
        format!("{bad} of {} pixels off by > 1e-4 rel (max rel {worst:.2e}); allowed {allowed}", test.hdr.len()),
    );
    assert!(bad <= allowed, "{backend:?} {what}: {bad} pixels differ from the same rays as a classic render");
}

/// What the host twins predict from the GPU's own level textures: contrast and flags, fates,
/// interpolated and reused values, and the resolved screen.
fn check_against_host(frame: &Frame, cap: &Capture, s: &RenderSettings, what: &str) {
    let sampling = s.sampling.adaptive().expect("an adaptive frame");
    for l in 1..cap.levels.len() {
        let (coarse, fine) = (&cap.levels[l - 1], &cap.levels[l]);
        let gpu_decision = coarse.decision.as_ref().expect("decided level");
        // The frame's own metric (the default's texture detail is the stored one, 0 where untextured).
        let (geo, detail) = (coarse.geo.as_deref(), Some(coarse.detail.as_slice()));
        let host_decision =
            decide::decide_detailed(&coarse.level, &coarse.color, geo, detail, sampling.metric, sampling.threshold);
        for (k, (g, h)) in gpu_decision.iter().zip(&host_decision).enumerate() {
            assert!(g.0.is_finite(), "{what} level {}: contrast {} of sample {k}", l - 1, g.0);
            assert!((g.0 - h.0).abs() <= 1e-5, "{what} level {}: contrast of {k}: gpu {} host {}", l - 1, g.0, h.0);
            if (h.0 - sampling.threshold).abs() > 1e-5 {
                assert_eq!(g.1, h.1, "{what} level {}: flag of sample {k}", l - 1);
            }
        }
        let flags: Vec<bool> = gpu_decision.iter().map(|d| d.1).collect();
        let fates = refine::refine(&fine.level, &coarse.level, &flags, sampling.rule, sampling.lattice);
        let interpolated = refine::interpolate(&fine.level, &coarse.level, &coarse.color, sampling.lattice);
        for (k, fate) in fates.iter().enumerate() {
            let (state, gpu, hst) = (fine.state[k], fine.color[k], interpolated[k]);
            match fate {
                Fate::Traced => assert_eq!(state, STATE_TRACED, "{what} level {l}: sample {k} not traced"),
                Fate::Reused => {
                    assert_eq!(state, STATE_REUSED, "{what} level {l}: sample {k} not reused");
                    assert_eq!(gpu.map(f32::to_bits), hst.map(f32::to_bits), "{what} level {l}: reused sample {k}");
                }
                Fate::Interpolated => {
                    assert_eq!(state, STATE_INTERPOLATED, "{what} level {l}: sample {k} not interpolated");
                    for c in 0..3 {
                        assert!(
                            (gpu[c] - hst[c]).abs() <= 1e-5 * (1.0 + hst[c].abs()),
                            "{what} level {l}: interpolated sample {k}: gpu {gpu:?} host {hst:?}"
                        );
                    }
                }
            }
        }
        let traced = fine.state.iter().filter(|&&x| x == STATE_TRACED).count() as u64;
        assert_eq!(frame.stats.levels[l].traced, traced, "{what} level {l}: counters vs states");
    }
    let finest = cap.levels.last().unwrap();
    let screen =
        resolve::resolve(&finest.level, &finest.color, s.width, s.height, s.sampling.effective_ss(), s.exposure);
    for (k, (g, h)) in frame.hdr.iter().zip(&screen).enumerate() {
        for c in 0..3 {
            assert!((g[c] - h[c]).abs() <= 1e-5 * (1.0 + h[c].abs()), "{what}: resolved pixel {k}: {g:?} vs {h:?}");
        }
    }
}

/// The levels swept for an image: all of 1 … max_levels while the finest level has at most
/// 70 000 samples; above that (the large shapes at S = 2 and 4, up to a million finest samples)
/// L = 2 and the two deepest, max_levels − 1 and max_levels (L = 1 is full sampling: for quad
/// the ssaa case, for tri the τ = 0 reference at S ≤ 2).
fn level_sweep(width: u32, height: u32, ss: u32) -> Vec<u32> {
    let max = max_levels(width, height, ss, true);
    if u64::from(width) * u64::from(height) * u64::from(ss * ss) > 70_000 {
        let mut v = vec![2, max - 1, max];
        v.dedup();
        v
    } else {
        (1..=max).collect()
    }
}

fn image_shape_case(width: u32, height: u32) {
    let what = format!("{width}x{height}");
    let started = Instant::now();
    for backend in BACKENDS {
        let mut r = renderer(backend, cornell_box());
        // classic: every third pixel of classic 3W×3H.
        let classic = classic_at(&mut r, width, height, &what);
        let big = classic_at(&mut r, 3 * width, 3 * height, &what);
        let reference: Vec<[f32; 3]> = (0..height)
            .flat_map(|y| (0..width).map(move |x| (x, y)))
            .map(|(x, y)| rgb(&big.hdr[((3 * y + 1) * 3 * width + 3 * x + 1) as usize]))
            .collect();
        check_same_rays(&classic, &reference, &format!("shape {what} classic vs classic 3x"), backend);

        // ssaa S: the S×S box of classic SW×SH, summed in the resolve's order, each sample as a
        // level image stores it (half floats of the exposure-scaled radiance; exposure is 1 here).
        let mut classic_4x = None;
        for ss in [1u32, 2, 4] {
            let s = frame_settings(width, height, SHAPE_LIGHT_SAMPLES, sampling(Method::Ssaa, ss, 1, 0.05));
            let ssaa = render_checked(&mut r, &s, &format!("{what} ssaa {ss}"));
            let big = classic_at(&mut r, ss * width, ss * height, &what);
            let big = if ss == 4 { &*classic_4x.insert(big) } else { &big };
            let reference: Vec<[f32; 3]> = (0..height)
                .flat_map(|y| (0..width).map(move |x| (x, y)))
                .map(|(x, y)| {
                    let mut sum = [0.0f32; 3];
                    for b in 0..ss {
                        for a in 0..ss {
                            let p = big.hdr[((ss * y + b) * ss * width + ss * x + a) as usize];
                            // S = 1 is classic itself, which writes the screen unquantized.
                            let p = if ss == 1 { p } else { stored(p) };
                            for c in 0..3 {
                                sum[c] += p[c];
                            }
                        }
                    }
                    sum.map(|v| v / (ss * ss) as f32)
                })
                .collect();
            check_same_rays(&ssaa, &reference, &format!("shape {what} ssaa S={ss} vs classic {ss}x"), backend);
            if ss == 1 {
                assert_eq!(bits(&ssaa.hdr), bits(&classic.hdr), "{backend:?} {what}: ssaa S=1 is classic");
            }
        }

        // rgss: four pixel centres of classic 4W×4H.
        let s = frame_settings(width, height, SHAPE_LIGHT_SAMPLES, sampling(Method::Rgss, 2, 1, 0.05));
        let rgss = render_checked(&mut r, &s, &format!("{what} rgss"));
        let big = classic_4x.take().expect("classic 4W×4H");
        let reference: Vec<[f32; 3]> = (0..height)
            .flat_map(|y| (0..width).map(move |x| (x, y)))
            .map(|(x, y)| {
                let mut sum = [0.0f32; 3];
                for (a, b) in [(1, 0), (3, 1), (0, 2), (2, 3)] {
                    let p = stored(big.hdr[((4 * y + b) * 4 * width + 4 * x + a) as usize]);
                    for c in 0..3 {
                        sum[c] += p[c];
                    }
                }
                sum.map(|v| v / 4.0)
            })
            .collect();
        check_same_rays(&rgss, &reference, &format!("shape {what} rgss vs classic 4x"), backend);

        // A finest level wider than the device's largest image is a clear error naming the limit,
        // not a frame. (Taller is fine: the finest level is held in strips of rows.)
        let max_side = r.gpu().limits.max_image_dimension_2d;
        if width * 8 > max_side {
            for method in [Method::Ssaa, Method::Quad, Method::Tri] {
                let s = frame_settings(width, height, SHAPE_LIGHT_SAMPLES, sampling(method, 8, 1, 0.05));
                let err = r.render(&s).err().unwrap_or_else(|| panic!("{backend:?} {what} {method:?} S=8 accepted"));
                let text = format!("{err:#}");
                assert!(
                    text.contains("maxImageDimension2D") && text.contains(&max_side.to_string()),
                    "{backend:?} {what}: unclear error {text}"
                );
            }
        }

        // Adaptive: every L at S = 1, 2, 4 against the host twins.
        let mut configs = 0;
        let mut traced_share = Vec::new();
        for ss in [1u32, 2, 4] {
            for levels in level_sweep(width, height, ss) {
                for method in [Method::Quad, Method::Tri] {
                    let s = frame_settings(width, height, SHAPE_LIGHT_SAMPLES, sampling(method, ss, levels, 0.05));
                    let w = format!("{backend:?} {what} {}", label(&s.sampling));
                    let (frame, cap) = r.render_captured(&s).unwrap_or_else(|e| panic!("{w}: {e:#}"));
                    assert_finite_frame(&frame, &w);
                    check_against_host(&frame, &cap, &s, &w);
                    let finest = frame.stats.levels.last().unwrap();
                    traced_share.push(frame.stats.samples_traced as f64 / finest.samples as f64);
                    configs += 1;
                }
            }
            // τ = 0 at the most levels: full sampling at the finest level, bit for bit (centred);
            // on the large shapes at S = 2 and 4 (both already swept above) only at S = 1, 2.
            if ss == 4 && u64::from(width) * u64::from(height) > 16_384 {
                continue;
            }
            let max = max_levels(width, height, ss, true);
            let full_quad = frame_settings(width, height, SHAPE_LIGHT_SAMPLES, sampling(Method::Ssaa, ss, 1, 0.0));
            let full_tri = frame_settings(width, height, SHAPE_LIGHT_SAMPLES, sampling(Method::Tri, ss, 1, 0.0));
            for (method, full) in [(Method::Quad, full_quad), (Method::Tri, full_tri)] {
                let mut s = frame_settings(width, height, SHAPE_LIGHT_SAMPLES, sampling(method, ss, max, 0.0));
                s.sampling.adaptive_mut().unwrap().lattice = Lattice::Centred;
                let w = format!("{backend:?} {what} {} centred", label(&s.sampling));
                let adaptive = render_checked(&mut r, &s, &w);
                let mut full = render_checked(&mut r, &full, &w);
                if max > 1 && ss == 1 && method == Method::Quad {
                    // Full sampling at S = 1 is classic, which writes the screen unquantized;
                    // the adaptive finest level stores the same rays as half floats (at exposure 1).
                    full.hdr = full.hdr.into_iter().map(stored).collect();
                }
                assert_eq!(bits(&adaptive.hdr), bits(&full.hdr), "{w}: τ = 0 is not full sampling");
            }
        }
        report(
            &format!("shape {what} quad+tri, every L at S=1,2,4 vs host twins"),
            backend,
            format!(
                "{configs} configs match (1e-5 rel); traced samples per finest sample {:.3}..{:.3}; τ=0 at L=max bit-equal to full sampling",
                traced_share.iter().cloned().fold(f64::MAX, f64::min),
                traced_share.iter().cloned().fold(0.0, f64::max)
            ),
        );
        assert_no_validation_messages(&r);
    }
    println!("[extremes-time] shape {what}: {:.1} s", started.elapsed().as_secs_f64());
}

#[test]
fn shape_1x1() {
    image_shape_case(1, 1);
}

#[test]
fn shape_2x1() {
    image_shape_case(2, 1);
}

#[test]
fn shape_1x4096() {
    image_shape_case(1, 4096);
}

#[test]
fn shape_4096x16() {
    image_shape_case(4096, 16);
}

#[test]
fn shape_333x197() {
    image_shape_case(333, 197);
}

// ---------------------------------------------------------------------------------------------
// τ at its limits: 0, 1e-6, 1e6, ∞ for both adaptive methods and lattices; negative and NaN are
// errors that name τ; the other methods ignore τ.

#[test]
fn tau_at_its_limits() {
    let (w, h) = (48u32, 40u32);
    for backend in BACKENDS {
        let mut r = renderer(backend, cornell_box());
        for method in [Method::Quad, Method::Tri] {
            for lattice in [Lattice::Centred, Lattice::Nested] {
                let at = |tau: f32| {
                    let mut s = frame_settings(w, h, 4, sampling(method, 2, 3, tau));
                    s.sampling.adaptive_mut().unwrap().lattice = lattice;
                    s
                };
                let name = |tau: &str| format!("{backend:?} {} {lattice:?} τ={tau}", method.name());
                let run = |r: &mut Renderer, tau: f32, tag: &str| {
                    let s = at(tau);
                    let (frame, cap) = r.render_captured(&s).unwrap_or_else(|e| panic!("{}: {e:#}", name(tag)));
                    assert_finite_frame(&frame, &name(tag));
                    check_against_host(&frame, &cap, &s, &name(tag));
                    (frame, cap)
                };
                // τ = 0: every sample that is not a reused coarse one is traced.
                let (zero, cap) = run(&mut r, 0.0, "0");
                for (l, lc) in cap.levels.iter().enumerate().skip(1) {
                    let reused = lc.state.iter().filter(|&&x| x == STATE_REUSED).count() as u64;
                    assert_eq!(zero.stats.levels[l].traced + reused, lc.level.samples(), "{}: level {l}", name("0"));
                }
                // ... which is full sampling: bit for bit on the centred lattice (the same rays);
                // nested reuses coarse rays whose positions equal the fine ones up to f32
                // rounding (< 1e-6 px), so at most 1 % of pixels may differ by > 1e-4 (a ray
                // grazing an edge).
                let full = if method == Method::Quad {
                    sampling(Method::Ssaa, 2, 1, 0.0)
                } else {
                    sampling(Method::Tri, 2, 1, 0.0)
                };
                let full = render_checked(&mut r, &frame_settings(w, h, 4, full), &name("full"));
                let full_rgb: Vec<[f32; 3]> = full.hdr.iter().map(rgb).collect();
                let (bad, _) = same_ray_mismatch(&zero.hdr, &full_rgb);
                if lattice == Lattice::Centred {
                    assert_eq!(bits(&zero.hdr), bits(&full.hdr), "{}: not full sampling", name("0"));
                } else {
                    assert!(bad <= zero.hdr.len() / 100, "{}: {bad} pixels differ from full sampling", name("0"));
                }
                // τ = 1e-6: only samples whose contrast is below 1e-6 (flat to the display's
                // float precision: the black ceiling, the light's saturated inside, linear
                // gradients) are interpolated, which moves a pixel by far less than one 8-bit
                // step: away from the border every pixel within 1/255 of τ = 0. At the border
                // only the pairs that exist count (ALGORITHM.md §2): a coarse sample on the
                // bottom row sees only its W–E pair, so the floor's front edge running along it
                // has contrast 0 at any τ > 0. That blind spot of the metric (a few pixels within
                // 2·h₀ = 4 px of the border) is reported as the PSNR, not bounded here.
                let (tiny, _) = run(&mut r, 1e-6, "1e-6");
                assert!(tiny.stats.samples_traced <= zero.stats.samples_traced);
                let p_tiny = trisample::metrics::psnr(&tiny.image, &zero.image).unwrap();
                let border = 4;
                for y in border..h - border {
                    for x in border..w - border {
                        let (p, q) = (tiny.image.pixel(x, y), zero.image.pixel(x, y));
                        let d = (0..3).map(|c| p[c].abs_diff(q[c])).max().unwrap();
                        assert!(d <= 1, "{}: interior pixel ({x}, {y}) differs by {d}/255 from τ = 0", name("1e-6"));
                    }
                }
                let border_px = tiny.image.pixels.iter().zip(&zero.image.pixels).filter(|(p, q)| p != q).count();
                // τ = 1e6 and ∞: the contrast is a mean L1 distance of display colours in [0, 1]³,
                // at most 3, so nothing is flagged: no ray after level 0, and the two frames are
                // the same (the host twin above checked them against level 0 interpolated up).
                let (huge, _) = run(&mut r, 1e6, "1e6");
                let (inf, _) = run(&mut r, f32::INFINITY, "inf");
                for f in [&huge, &inf] {
                    for l in &f.stats.levels[1..] {
                        assert_eq!((l.traced, l.rays), (0, 0), "{}: level {} shot rays", name("1e6/inf"), l.level);
                    }
                }
                assert_eq!(bits(&huge.hdr), bits(&inf.hdr), "{}: τ=1e6 differs from τ=∞", name("1e6"));
                let p_inf = trisample::metrics::psnr(&inf.image, &zero.image).unwrap();
                report(
                    &format!("τ limits {} {lattice:?} L=3 S=2 48x40", method.name()),
                    backend,
                    format!(
                        "τ=0: {} samples (= full{}); τ=1e-6: {} samples, interior within 1/255 of τ=0, {border_px} px differ at all, PSNR {p_tiny:.1} dB; τ=1e6 = τ=∞: {} samples (level 0 only), PSNR {p_inf:.1} dB vs τ=0",
                        zero.stats.samples_traced,
                        if lattice == Lattice::Centred { ", bit-equal" } else { "" },
                        tiny.stats.samples_traced,
                        inf.stats.samples_traced
                    ),
                );
            }
        }
        // Negative, -∞ and NaN τ: a clear error naming τ, for every method (the flat form checks
        // τ even where the method does not read it; only quad and tri carry one to render), and
        // the renderer still works afterwards.
        for bad in [-1.0f32, -f32::MIN_POSITIVE, f32::NEG_INFINITY, f32::NAN] {
            for p in every_method_params(w, h) {
                let what = label(&p.settings().unwrap());
                let err = SamplingParams { threshold: bad, ..p }.settings().err();
                let msg = format!("{:#}", err.unwrap_or_else(|| panic!("{backend:?} {what}: τ = {bad} accepted")));
                assert!(msg.contains('τ') && msg.contains("threshold"), "{backend:?} τ = {bad}: unclear error: {msg}");
            }
            for mut s in every_method(w, h).into_iter().filter(|s| s.method().is_adaptive()) {
                let what = label(&s);
                s.adaptive_mut().unwrap().threshold = bad;
                let err = r.render(&frame_settings(w, h, 4, s.clone())).err();
                let msg = format!("{:#}", err.unwrap_or_else(|| panic!("{backend:?} {what}: τ = {bad} accepted")));
                assert!(msg.contains('τ') && msg.contains("threshold"), "{backend:?} τ = {bad}: unclear error: {msg}");
            }
        }
        report(
            "τ negative / -inf / NaN, every method",
            backend,
            "Err naming τ (--threshold … τ must be a number >= 0)",
        );
        // -0.0 is zero.
        let neg_zero = render_checked(&mut r, &frame_settings(w, h, 4, sampling(Method::Tri, 2, 3, -0.0)), "τ=-0");
        let zero = render_checked(&mut r, &frame_settings(w, h, 4, sampling(Method::Tri, 2, 3, 0.0)), "τ=0");
        assert_eq!(bits(&neg_zero.hdr), bits(&zero.hdr), "{backend:?}: τ = -0 is not τ = 0");
        // Classic, ssaa and rgss do not read τ: the same image at every τ.
        for p in every_method_params(w, h).into_iter().filter(|p| !p.method.is_adaptive()) {
            let base = p.settings().unwrap();
            let reference = render_checked(&mut r, &frame_settings(w, h, 4, base.clone()), &label(&base));
            for tau in [0.0, 1e-6, 1e6, f32::INFINITY] {
                let s = SamplingParams { threshold: tau, ..p.clone() }.settings().unwrap();
                let f = render_checked(&mut r, &frame_settings(w, h, 4, s), &label(&base));
                assert_eq!(bits(&f.hdr), bits(&reference.hdr), "{backend:?} {} at τ = {tau}", label(&base));
            }
        }
        assert_no_validation_messages(&r);
    }
}

// ---------------------------------------------------------------------------------------------
// The Cornell box scaled by 1e-4 and 1e6 and moved 1e6 from the origin.

/// The Cornell box with `transform` applied to every instance and to the camera.
fn transformed_cornell(transform: Mat4) -> Scene {
    let mut scene = cornell_box();
    for inst in &mut scene.instances {
        inst.transform = transform * inst.transform;
    }
    scene.camera.eye = transform.transform_point3(scene.camera.eye);
    scene.camera.target = transform.transform_point3(scene.camera.target);
    scene
}

/// Compares a transformed Cornell box with the reference scene, for every method.
fn compare_scenes(case: &str, scene: Scene, reference: Scene, min_close: f64, max_mean: f64) {
    let (w, h) = (96u32, 96u32);
    for backend in BACKENDS {
        let mut test = renderer(backend, scene.clone());
        let mut refr = renderer(backend, reference.clone());
        let mut worst = (1.0f64, 0.0f64, f64::INFINITY);
        for s in every_method(w, h) {
            let settings = frame_settings(w, h, 8, s.clone());
            let what = format!("{backend:?} {case} {}", label(&s));
            let a = render_checked(&mut test, &settings, &what);
            let b = render_checked(&mut refr, &settings, &what);
            let (close, mean) = display_agreement(&a.image, &b.image, 2);
            let psnr = trisample::metrics::psnr(&a.image, &b.image).unwrap();
            if s.method() == Method::Classic {
                save_for_inspection(&a.image, &format!("extremes_{}_{backend:?}", case.replace(' ', "_")));
            }
            assert!(
                close >= min_close && mean <= max_mean,
                "{what}: {:.2} % of pixels within 2/255 (need {:.1} %), mean {mean:.3}/255 (at most {max_mean})",
                close * 100.0,
                min_close * 100.0
            );
            worst = (worst.0.min(close), worst.1.max(mean), worst.2.min(psnr));
        }
        report(
            case,
            backend,
            format!(
                "every method 96x96: ≥ {:.2} % of pixels within 2/255, mean diff ≤ {:.3}/255, PSNR ≥ {:.1} dB vs unscaled",
                worst.0 * 100.0,
                worst.1,
                worst.2
            ),
        );
        assert_no_validation_messages(&test);
        assert_no_validation_messages(&refr);
    }
}

// Scaling every coordinate (and the camera) by a power of ten changes nothing in exact
// arithmetic: the flattening composes transforms in f64 and rounds camera-relative coordinates to
// f32 once, so the relative rounding is that of the unscaled scene, and offset_ray's offset is a
// number of ulps of the position (plus a floor scaled to the scene near the eye). What may differ
// is which of two triangles an edge-grazing ray hits: the bound of `backends_agree` (engine.rs),
// 99 % of pixels within 2/255 and a mean difference under 0.5/255. Acne or a light leak at the
// blocks' feet would move whole regions (hundreds of pixels) and fail it.

#[test]
fn cornell_scaled_by_1e_minus_4() {
    compare_scenes(
        "cornell scaled 1e-4",
        transformed_cornell(Mat4::from_scale(Vec3::splat(1e-4))),
        cornell_box(),
        0.99,
        0.5,
    );
}

#[test]
fn cornell_scaled_by_1e6() {
    compare_scenes(
        "cornell scaled 1e6",
        transformed_cornell(Mat4::from_scale(Vec3::splat(1e6))),
        cornell_box(),
        0.99,
        0.5,
    );
}

// Past the brief: at 1e±12 a triangle's cross product squared (edge⁴) leaves the f32 range, which
// broke the geometric normal (half the walls black) and the light's area until both were
// computed scale-free (shade.glsl `triangle_normal`, flatten.rs area in f64).

#[test]
fn cornell_scaled_by_1e_minus_12() {
    compare_scenes(
        "cornell scaled 1e-12",
        transformed_cornell(Mat4::from_scale(Vec3::splat(1e-12))),
        cornell_box(),
        0.99,
        0.5,
    );
}

#[test]
fn cornell_scaled_by_1e12() {
    compare_scenes(
        "cornell scaled 1e12",
        transformed_cornell(Mat4::from_scale(Vec3::splat(1e12))),
        cornell_box(),
        0.99,
        0.5,
    );
}

/// Where each back-end stops rendering the scaled box correctly (classic 96×96 against the
/// unscaled box): the figures of docs/ROBUSTNESS.md's range table. Not a pass/fail test.
#[test]
#[ignore = "measurement for docs/ROBUSTNESS.md: cargo test --test extremes scale_range -- --ignored --nocapture"]
fn scale_range() {
    for k in [1e-16f32, 1e-15, 1e-14, 1e-13, 1e-12, 1e-8, 1e-4, 1e4, 1e8, 1e12, 1e13, 1e14, 1e15, 1e16] {
        for backend in BACKENDS {
            let mut t = renderer(backend, transformed_cornell(Mat4::from_scale(Vec3::splat(k))));
            let mut r = renderer(backend, cornell_box());
            let s = frame_settings(96, 96, 8, sampling(Method::Classic, 1, 1, 0.05));
            let (a, b) = (t.render(&s).unwrap(), r.render(&s).unwrap());
            let finite = a.hdr.iter().all(|p| p.iter().all(|c| c.is_finite()));
            let (close, mean) = display_agreement(&a.image, &b.image, 2);
            report(
                &format!("scale range {k:e}"),
                backend,
                format!("finite {finite}, {:.2} % within 2/255, mean {mean:.3}/255", close * 100.0),
            );
        }
    }
}

#[test]
fn cornell_translated_by_1e6() {
    // At 1e6 the f32 spacing is 0.0625: the camera itself (an f32 in the scene model) lands on
    // that grid, up to 3.1 cm per axis from where it was asked to be. The reference is therefore the
    // untranslated box seen from the camera where it really is, (eye_f32 − T) computed exactly in
    // f64. The flattening subtracts that eye from every vertex in f64 before rounding, so the GPU
    // sees the same camera-relative triangles as for the reference up to the rounding of f64
    // sums (1e-16 relative): the bound is the same as for scaling, and the measured figures are
    // far inside it.
    let t = Vec3::splat(1e6);
    let scene = transformed_cornell(Mat4::from_translation(t));
    let mut reference = cornell_box();
    let back = |p: Vec3| (p.as_dvec3() - t.as_dvec3()).as_vec3();
    reference.camera.eye = back(scene.camera.eye);
    reference.camera.target = back(scene.camera.target);
    let asked = cornell_box().camera.eye;
    println!(
        "[extremes] cornell translated 1e6 | - | camera lands {:.4} m from where it was asked (f32 spacing 0.0625 at 1e6)",
        (reference.camera.eye - asked).length()
    );
    compare_scenes("cornell translated 1e6", scene, reference, 0.99, 0.5);
}

// ---------------------------------------------------------------------------------------------
// Cameras at the edge: rays in the plane of a wall, the eye inside a closed block, the eye on a
// surface.

/// The Cornell box seen from `eye` towards `target`.
fn cornell_from(eye: Vec3, target: Vec3) -> Scene {
    let mut scene = cornell_box();
    scene.camera.eye = eye;
    scene.camera.target = target;
    scene
}

#[test]
fn grazing_rays_in_the_planes_of_the_floor_and_a_wall() {
    // The eye at x = 0, y = 0: in the plane of the green wall (x = 0) and of the floor (y = 0),
    // looking along +z. With odd sides the centre column's rays lie exactly in the wall's plane
    // and the centre row's exactly in the floor's (every ray with ndc.x = 0 has direction.x = 0).
    // Reference: the eye moved by δ = 1e-4 m outwards (x = y = −δ), where every ray has a clear
    // side. Outside the centre row and column the two see the same surfaces from 0.1 mm apart
    // (0.01 px at this size), so the bound of the scaled scenes holds there (99 % within 2/255,
    // mean under 0.5/255); in the cross itself (±1 px) the in-plane rays may hit the wall edge-on
    // or pass it, so there only finiteness and "no light from nowhere" (nothing brighter than
    // the brightest pixel of the reference) are required.
    let (w, h) = (63u32, 63u32);
    let d = 1e-4;
    let scene = cornell_from(Vec3::new(0.0, 0.0, -0.8), Vec3::new(0.0, 0.0, 0.5));
    let reference = cornell_from(Vec3::new(-d, -d, -0.8), Vec3::new(-d, -d, 0.5));
    for backend in BACKENDS {
        let mut test = renderer(backend, scene.clone());
        let mut refr = renderer(backend, reference.clone());
        let mut worst = (1.0f64, 0.0f64);
        let mut worst_cross = 0.0f32;
        for s in every_method(w, h) {
            let settings = frame_settings(w, h, 8, s.clone());
            let what = format!("{backend:?} grazing {}", label(&s));
            let a = render_checked(&mut test, &settings, &what);
            let b = render_checked(&mut refr, &settings, &what);
            let brightest = b.hdr.iter().flat_map(|p| p[..3].to_vec()).fold(0.0f32, f32::max);
            let off_cross = |img: &trisample::image_io::Rgba8Image| {
                let mut pixels = Vec::new();
                for y in 0..h {
                    for x in 0..w {
                        if x.abs_diff(w / 2) > 1 && y.abs_diff(h / 2) > 1 {
                            pixels.push(img.pixel(x, y));
                        }
                    }
                }
                trisample::image_io::Rgba8Image { width: pixels.len() as u32, height: 1, pixels }
            };
            let (close, mean) = display_agreement(&off_cross(&a.image), &off_cross(&b.image), 2);
            assert!(
                close >= 0.99 && mean <= 0.5,
                "{what}: off the cross {:.2} % within 2/255, mean {mean:.3}",
                close * 100.0
            );
            // In the cross: nothing brighter than the brightest radiance of the reference frame
            // (up to 1e-3: off the cross, pixels seen from 0.1 mm apart already differ by 5e-5).
            let mut cross_max = 0.0f32;
            for y in 0..h {
                for x in 0..w {
                    if x.abs_diff(w / 2) <= 1 || y.abs_diff(h / 2) <= 1 {
                        let p = a.hdr[(y * w + x) as usize];
                        cross_max = cross_max.max(p[0].max(p[1]).max(p[2]));
                    }
                }
            }
            assert!(
                cross_max <= brightest * (1.0 + 1e-3),
                "{what}: in-plane rays see {cross_max}, brighter than anything in the reference ({brightest})"
            );
            worst_cross = worst_cross.max(cross_max / brightest);
            worst = (worst.0.min(close), worst.1.max(mean));
            if s.method() == Method::Classic {
                save_for_inspection(&a.image, &format!("extremes_grazing_{backend:?}"));
            }
        }
        report(
            "grazing rays (eye in the planes of floor and green wall)",
            backend,
            format!(
                "every method 63x63: off the in-plane cross ≥ {:.2} % within 2/255, mean ≤ {:.3}/255 vs eye 0.1 mm outside; cross finite, brightest {:.4} × the reference's",
                worst.0 * 100.0,
                worst.1,
                worst_cross
            ),
        );
        assert_no_validation_messages(&test);
        assert_no_validation_messages(&refr);
    }
}

#[test]
fn camera_inside_the_tall_block_sees_only_black() {
    // The tall block is closed on five sides and stands on the floor: from inside, no surface
    // sees the light, so every pixel is exactly 0 for every method. Any light is a leak through
    // a seam between the block's quads (a watertightness failure) or a shadow ray that escapes.
    let eye = Vec3::new(0.3685, 0.165, 0.3515);
    let scene = cornell_from(eye, eye + Vec3::new(0.3, 0.25, -1.0));
    for backend in BACKENDS {
        let mut r = renderer(backend, scene.clone());
        for s in every_method(64, 64) {
            let what = format!("{backend:?} inside block {}", label(&s));
            let f = render_checked(&mut r, &frame_settings(64, 64, 16, s.clone()), &what);
            let brightest = f.hdr.iter().flat_map(|p| p[..3].to_vec()).fold(0.0f32, f32::max);
            assert_eq!(brightest, 0.0, "{what}: light leaks into the closed block");
            if s.method().is_adaptive() {
                // A black image has no contrast: nothing is refined at τ = 0.05.
                assert!(f.stats.levels[1..].iter().all(|l| l.traced == 0), "{what}: refined a black image");
            }
        }
        report(
            "camera inside the tall block",
            backend,
            "every method 64x64, 16 light samples: every pixel exactly 0 (no leak)",
        );
        assert_no_validation_messages(&r);
    }
}

#[test]
fn camera_exactly_on_a_surface() {
    // The eye exactly in the plane of the back wall (z = 559.2 mm, the same f32 expression as
    // the wall's vertices), inside its extent. Looking into the box (away from the wall) every
    // ray leaves the wall at t = 0 and must not hit it: the image must be that of an eye 0.1 mm
    // in front of the wall, to the bound of the scaled scenes (99 % within 2/255, mean < 0.5).
    // Looking out through the wall (nothing behind it), a ray may hit the wall at t = 0 or pass:
    // both are defensible for an eye inside a surface; only finiteness is required there, and
    // the figures are reported.
    let z = 559.2f32 * 0.001;
    let eye = Vec3::new(0.278, 0.273, z);
    let away = cornell_from(eye, Vec3::new(0.278, 0.273, 0.0));
    let reference = cornell_from(eye - Vec3::new(0.0, 0.0, 1e-4), Vec3::new(0.278, 0.273, 0.0));
    let through = cornell_from(eye, Vec3::new(0.278, 0.273, 1.0));
    for backend in BACKENDS {
        let mut a = renderer(backend, away.clone());
        let mut b = renderer(backend, reference.clone());
        let mut t = renderer(backend, through.clone());
        let mut worst = (1.0f64, 0.0f64);
        let mut through_lit = 0.0f64;
        for s in every_method(64, 64) {
            let settings = frame_settings(64, 64, 8, s.clone());
            let what = format!("{backend:?} eye on wall {}", label(&s));
            let fa = render_checked(&mut a, &settings, &what);
            let fb = render_checked(&mut b, &settings, &what);
            let (close, mean) = display_agreement(&fa.image, &fb.image, 2);
            assert!(
                close >= 0.99 && mean <= 0.5,
                "{what}: looking away: {:.2} % within 2/255, mean {mean:.3}",
                close * 100.0
            );
            worst = (worst.0.min(close), worst.1.max(mean));
            let ft = render_checked(&mut t, &settings, &format!("{what} looking through"));
            let lit = ft.hdr.iter().filter(|p| p[..3].iter().any(|&c| c > 0.0)).count();
            through_lit = through_lit.max(lit as f64 / ft.hdr.len() as f64);
        }
        report(
            "camera exactly on the back wall",
            backend,
            format!(
                "looking away: every method ≥ {:.2} % within 2/255, mean ≤ {:.3}/255 vs 0.1 mm in front; looking through: finite, {:.1} % of pixels lit (wall hit at t = 0)",
                worst.0 * 100.0,
                worst.1,
                through_lit * 100.0
            ),
        );
        for r in [&a, &b, &t] {
            assert_no_validation_messages(r);
        }
    }
}

// ---------------------------------------------------------------------------------------------
// Materials at the ends of their ranges.

/// A scene of the given meshes (identity instances), black background.
fn scene_of(meshes: Vec<Mesh>, materials: Vec<Material>, camera: Camera) -> Scene {
    let instances = (0..meshes.len() as u32).map(|mesh| Instance { mesh, transform: Mat4::IDENTITY }).collect();
    Scene { name: "extremes".into(), meshes, instances, materials, camera, background: Vec3::ZERO, ..cornell_box() }
}

fn glass(ior: f32, roughness: f32) -> Material {
    let mut m = Material::diffuse("glass", Vec3::ONE);
    m.transparency = 1.0;
    m.ior = ior;
    m.roughness = roughness;
    m
}

/// Unpolarised dielectric Fresnel reflectance (the formula of shade.glsl, in f64).
fn fresnel(cos_i: f64, eta: f64) -> f64 {
    let sin2_t = eta * eta * (1.0 - cos_i * cos_i);
    if sin2_t >= 1.0 {
        return 1.0;
    }
    let cos_t = (1.0 - sin2_t).sqrt();
    let rs = (eta * cos_i - cos_t) / (eta * cos_i + cos_t);
    let rp = (cos_i - eta * cos_t) / (cos_i + eta * cos_t);
    0.5 * (rs * rs + rp * rp)
}

/// Branches lighter than this are not traced (MIN_WEIGHT in shade.glsl).
const MIN_WEIGHT: f64 = 1e-3;

#[test]
fn ior_extremes_and_total_internal_reflection() {
    // An interface (a pane at y = 1) between two emitters: radiance 2 below (y = −1, facing up)
    // and 1 above (y = 2, facing down). The eye at the origin looks up at angle θ from the
    // pane's normal; the centre pixel (odd sides) shoots exactly the view direction, so it sees
    // F·2 + (1 − F)·1 with F the Fresnel reflectance at cos θ: the reflected ray ends on the lower
    // emitter, the refracted one on the upper. With the pane's normals pointing away from the
    // eye the ray leaves a dense medium (eta = IOR): past the critical angle F = 1 and the centre
    // must be exactly the lower emitter's 2, with no energy from above. Normals towards the eye:
    // the ray enters (eta = 1/IOR). A branch below MIN_WEIGHT is dropped by design. Expected
    // values in f64; the GPU's f32 chain: 1e-4 relative.
    let cases: [(f32, f32, bool); 12] = [
        (1.0, 0.0, true),
        (1.0, 80.0, false),
        (1.0001, 0.0, true),
        (1.0001, 80.0, false),
        (1.0001, 89.5, false),
        (1.5, 30.0, false),
        (1.5, 60.0, false), // TIR: sin 60° · 1.5 = 1.30
        (1.5, 80.0, false), // TIR, grazing
        (3.0, 0.0, true),
        (3.0, 10.0, false),
        (3.0, 30.0, false), // TIR: 3 · sin 30° = 1.5
        (3.0, 80.0, true),
    ];
    let (w, h) = (15u32, 15u32);
    for backend in BACKENDS {
        let mut lines = Vec::new();
        for (ior, theta, entering) in cases {
            let t = f64::from(theta).to_radians();
            let forward = Vec3::new(t.sin() as f32, t.cos() as f32, 0.0);
            let normal = if entering { Vec3::NEG_Y } else { Vec3::Y };
            let camera = Camera { eye: Vec3::ZERO, target: forward, up: Vec3::Z, fov_y_deg: 1.0 };
            let scene = scene_of(
                vec![
                    square_y("pane", 1000.0, 0.0, 1.0, normal, 0),
                    square_y("below", 1000.0, 0.0, -1.0, Vec3::Y, 1),
                    square_y("above", 1000.0, 0.0, 2.0, Vec3::NEG_Y, 2),
                ],
                vec![glass(ior, 0.0), emitter(2.0), emitter(1.0)],
                camera,
            );
            let mut r = renderer(backend, scene);
            let settings = RenderSettings { width: w, height: h, light_samples: 1, ..RenderSettings::default() };
            let what = format!("{backend:?} IOR {ior} θ {theta}° {}", if entering { "entering" } else { "leaving" });
            let f = render_checked(&mut r, &settings, &what);
            let cos_i = f64::from(forward.normalize().y);
            let eta = if entering { 1.0 / f64::from(ior) } else { f64::from(ior) };
            let fr = fresnel(cos_i, eta);
            let expect =
                if fr > MIN_WEIGHT { 2.0 * fr } else { 0.0 } + if 1.0 - fr > MIN_WEIGHT { 1.0 - fr } else { 0.0 };
            let got = f64::from(centre(&f, w, h)[0]);
            lines.push(format!(
                "IOR {ior} θ={theta}° {}: F={fr:.6} expect {expect:.6} got {got:.6}",
                if entering { "in" } else { "out" }
            ));
            assert!(
                (got - expect).abs() <= 1e-4 * expect,
                "{what}: centre radiance {got}, Fresnel {fr} predicts {expect}"
            );
            if fr == 1.0 {
                assert_eq!(got, 2.0, "{what}: total internal reflection must reflect everything, nothing from above");
            }
            assert_no_validation_messages(&r);
        }
        report("IOR 1 / 1.0001 / 1.5 / 3, entering and leaving, TIR", backend, lines.join("; "));
    }
}

/// The radiance a GGX lobe of roughness 1 (a = 1: D = 1/π, Smith-Schlick k = ½) sees at the
/// origin looking straight down at a floor (normal +y) under a square emitter of radiance `l`,
/// side 2·half at height `height`: ∫ L · f · cos_i · cos_l / r² dA, f = 1/(π (1 + cos_i)(1 + cos_o))
/// with cos_o = 1. Midpoint rule on a 400 × 400 grid (f64): converged to 1e-6.
fn ggx_rough_integral(l: f64, half: f64, height: f64) -> f64 {
    let n = 400;
    let cell = 2.0 * half / n as f64;
    let mut sum = 0.0;
    for i in 0..n {
        for j in 0..n {
            let x = -half + (i as f64 + 0.5) * cell;
            let z = -half + (j as f64 + 0.5) * cell;
            let r2 = x * x + z * z + height * height;
            let cos = height / r2.sqrt();
            let f = 1.0 / (std::f64::consts::PI * (1.0 + cos) * 2.0);
            sum += l * f * cos * cos / r2 * cell * cell;
        }
    }
    sum
}

#[test]
fn transparency_reflectance_and_roughness_at_0_and_1() {
    // The eye 0.5 above a floor (y = 0) looks straight down (odd sides: the centre ray is
    // exactly −y); a 2×2 emitter of radiance 3 faces down at height 1. The floor's material runs
    // through the corners of the model; each expected value is exact or a converged integral:
    // - diffuse (reflectance 0, transparency 0, roughness 0 or 1): ρ·L·F with the
    //   differential-area-to-rectangle form factor F = 0.554132 (roughness does not touch it);
    // - mirror (reflectance 1, roughness 0): base·L (the reflected ray hits the emitter);
    // - rough metal (reflectance 1, roughness 1): base · ∫ L f_GGX cos cos / r² (no mirror share);
    // - glass (transparency 1, roughness 0, IOR 1.5): F(0) = 0.04 of L, nothing transmitted
    //   (nothing below);
    // - rough glass (transparency 1, roughness 1): F(0) · the GGX integral;
    // - reflectance 1 and transparency 1: the metal share wins, a mirror.
    // 1024 stratified light samples: under 1 % quadrature error (as in shading.rs), so 1 %;
    // exact ones 1e-4.
    let (w, h) = (15u32, 15u32);
    let rho = 0.5f32;
    let l = 3.0f64;
    let form_factor = 4.0 * (1.0 / (2.0 * std::f64::consts::PI)) * 2.0 * (0.5f64.sqrt() * (0.5f64.sqrt()).atan());
    let ggx = ggx_rough_integral(l, 1.0, 1.0);
    let f0 = fresnel(1.0, 1.0 / 1.5);
    let material = |reflectance: f32, transparency: f32, roughness: f32| {
        let mut m = Material::diffuse("floor", Vec3::splat(rho));
        m.reflectance = reflectance;
        m.transparency = transparency;
        m.roughness = roughness;
        m
    };
    let cases: [(&str, Material, f64, f64); 7] = [
        ("diffuse r=0", material(0.0, 0.0, 0.0), f64::from(rho) * l * form_factor, 0.01),
        ("diffuse r=1", material(0.0, 0.0, 1.0), f64::from(rho) * l * form_factor, 0.01),
        ("mirror refl=1 r=0", material(1.0, 0.0, 0.0), f64::from(rho) * l, 1e-4),
        ("rough metal refl=1 r=1", material(1.0, 0.0, 1.0), f64::from(rho) * ggx, 0.01),
        ("glass trans=1 r=0", material(0.0, 1.0, 0.0), f0 * l, 1e-4),
        ("rough glass trans=1 r=1", material(0.0, 1.0, 1.0), f0 * ggx, 0.01),
        ("refl=1 trans=1", material(1.0, 1.0, 0.0), f64::from(rho) * l, 1e-4),
    ];
    let camera = Camera { eye: Vec3::new(0.0, 0.5, 0.0), target: Vec3::ZERO, up: Vec3::Z, fov_y_deg: 10.0 };
    for backend in BACKENDS {
        let mut lines = Vec::new();
        for (name, m, expect, tol) in cases.iter().cloned() {
            let m = Material { ior: 1.5, ..m };
            let scene = scene_of(
                vec![square_y("floor", 3.0, 0.0, 0.0, Vec3::Y, 0), square_y("light", 1.0, 0.0, 1.0, Vec3::NEG_Y, 1)],
                vec![m, emitter(l as f32)],
                camera.clone(),
            );
            let mut r = renderer(backend, scene);
            let settings = RenderSettings { width: w, height: h, light_samples: 1024, ..RenderSettings::default() };
            let f = render_checked(&mut r, &settings, &format!("{backend:?} {name}"));
            let got = f64::from(centre(&f, w, h)[0]);
            lines.push(format!("{name}: {got:.5} (expect {expect:.5}, {:.2e} rel)", (got - expect).abs() / expect));
            assert!((got - expect).abs() <= tol * expect, "{backend:?} {name}: radiance {got}, expect {expect}");
            assert_no_validation_messages(&r);
        }
        report("transparency / reflectance / roughness 0 and 1", backend, lines.join("; "));
    }
}

#[test]
fn emittance_from_1e_minus_6_to_1e6() {
    // Radiance is linear in emittance: the Cornell box with its light scaled by k = 2⁻²⁰ and 2²⁰
    // (about 1e-6 and 1e6) must be the unscaled frame times k (f32 products: 1e-5 relative) for
    // every method that shoots a fixed set of rays (classic, ssaa, rgss, and quad and tri at
    // τ = 0). Level images hold exposure-scaled radiance as half floats (2⁻²⁴ … 65504), so for this
    // the frame is exposed by 1/k, as a user brings a scene into range; k is a power of two so
    // that exposure × radiance is exact and the stored bits are the unscaled frame's. At
    // exposure 1 the display value is monotone in emittance pixel by pixel, and at 2²⁰ every
    // channel with radiance ≥ 8 (past the curve's shoulder at 7.24) is 255, not NaN. At
    // τ = 0.05 the adaptive methods decide on the tone-mapped colour, so they shoot different
    // rays at each scale: for them the decisions and interpolations are checked against the host
    // twins (no NaN contrast from a saturated or a 2⁻²⁰ image).
    const LOW: f32 = 1.0 / 1_048_576.0;
    const HIGH: f32 = 1_048_576.0;
    let (w, h) = (48u32, 48u32);
    let scaled = |k: f32| {
        let mut s = cornell_box();
        for m in &mut s.materials {
            m.emittance *= k;
        }
        s
    };
    let fixed_rays: Vec<SamplingSettings> = every_method(w, h)
        .into_iter()
        .map(|s| if s.method().is_adaptive() { s.with_threshold(0.0) } else { s })
        .collect();
    for backend in BACKENDS {
        let mut frames = Vec::new();
        for (k, what) in [(LOW, "2^-20"), (1.0, "1"), (HIGH, "2^20")] {
            let mut r = renderer(backend, scaled(k));
            for s in &fixed_rays {
                let name = format!("{backend:?} emittance ×{what} {}", label(s));
                let display = render_checked(&mut r, &frame_settings(w, h, 8, s.clone()), &name);
                let exposed = RenderSettings { exposure: 1.0 / k, ..frame_settings(w, h, 8, s.clone()) };
                let linear = render_checked(&mut r, &exposed, &format!("{name} exposure 1/k"));
                frames.push((k, s.method(), display, linear));
            }
            for method in [Method::Quad, Method::Tri] {
                let s = frame_settings(w, h, 8, sampling(method, 2, 3, 0.05));
                let name = format!("{backend:?} emittance ×{what} {}", label(&s.sampling));
                let (f, cap) = r.render_captured(&s).unwrap();
                assert_finite_frame(&f, &name);
                check_against_host(&f, &cap, &s, &name);
            }
            assert_no_validation_messages(&r);
        }
        let mut worst_rel = 0.0f64;
        for method in fixed_rays.iter().map(|s| s.method()) {
            let get = |k: f32| frames.iter().find(|(kk, m, _, _)| *kk == k && *m == method).unwrap();
            let (lo, one, hi) = (&get(LOW).2, &get(1.0).2, &get(HIGH).2);
            for k in [LOW, HIGH] {
                let (f, unscaled) = (&get(k).3, &get(1.0).3);
                for (p, q) in f.hdr.iter().zip(&unscaled.hdr) {
                    for c in 0..3 {
                        let expect = f64::from(q[c]) * f64::from(k);
                        if expect == 0.0 {
                            assert_eq!(p[c], 0.0, "{backend:?} {method:?} ×{k}: black became {}", p[c]);
                            continue;
                        }
                        let rel = (f64::from(p[c]) - expect).abs() / expect;
                        worst_rel = worst_rel.max(rel);
                        assert!(rel <= 1e-5, "{backend:?} {method:?} ×{k}: {} vs {expect}", p[c]);
                    }
                }
            }
            for ((a, b), c) in lo.image.pixels.iter().zip(&one.image.pixels).zip(&hi.image.pixels) {
                for ch in 0..3 {
                    assert!(
                        a[ch] <= b[ch] && b[ch] <= c[ch],
                        "{backend:?} {method:?}: display not monotone in emittance"
                    );
                }
            }
            for (p, q) in hi.image.pixels.iter().zip(&hi.hdr) {
                for ch in 0..3 {
                    if q[ch] >= 8.0 {
                        assert_eq!(p[ch], 255, "{backend:?} {method:?}: radiance {} does not saturate", q[ch]);
                    }
                }
            }
        }
        report(
            "emittance ×2^-20 / ×2^20 (Cornell light)",
            backend,
            format!("every method 48x48: radiance = k × unscaled to {worst_rel:.1e} rel (fixed rays, exposure 1/k); display monotone, saturates at 2^20; adaptive τ=0.05 match host twins"),
        );
    }
}

#[test]
fn tone_mapping_a_strip_of_emitters_from_1e_minus_6_to_1e6() {
    // 25 coplanar emitters side by side, emittance 10^(k/2 − 6) for k = 0 … 24, facing the eye
    // (coplanar emitters do not light each other: cos = 0). Each one's centre pixel shows its
    // emittance exactly, and its display value is the host twin's (src/tonemap.rs) to one 8-bit
    // step (rounding): in [0, 255], monotone, no NaN at 1e6, no band where the curve is steep.
    let n = 25usize;
    let (w, h) = (25 * 5u32, 5u32);
    let levels: Vec<f32> = (0..n).map(|k| 10f32.powf(k as f32 / 2.0 - 6.0)).collect();
    let meshes: Vec<Mesh> = (0..n)
        .map(|k| {
            let x0 = k as f32 - n as f32 / 2.0;
            Mesh {
                name: format!("e{k}"),
                positions: vec![
                    Vec3::new(x0, -0.5, 0.0),
                    Vec3::new(x0 + 1.0, -0.5, 0.0),
                    Vec3::new(x0 + 1.0, 0.5, 0.0),
                    Vec3::new(x0, 0.5, 0.0),
                ],
                normals: vec![Vec3::Z; 4],
                indices: vec![[0, 1, 2], [0, 2, 3]],
                material: k as u32,
                ..Default::default()
            }
        })
        .collect();
    let materials = levels.iter().map(|&e| emitter(e)).collect();
    // The view spans 25 units across and 1 unit up: fov_y = 2·atan(0.5 / 10) at distance 10.
    let camera = Camera {
        eye: Vec3::new(0.0, 0.0, 10.0),
        target: Vec3::ZERO,
        up: Vec3::Y,
        fov_y_deg: 2.0 * (0.05f32).atan().to_degrees(),
    };
    let scene = scene_of(meshes, materials, camera);
    for backend in BACKENDS {
        let mut r = renderer(backend, scene.clone());
        for exposure in [1.0f32, 1e-3, 1e3] {
            let s = RenderSettings { width: w, height: h, light_samples: 1, exposure, ..RenderSettings::default() };
            let f = render_checked(&mut r, &s, &format!("{backend:?} strip"));
            let mut last = 0u8;
            let mut shown = Vec::new();
            for (k, &e) in levels.iter().enumerate() {
                let (x, y) = (5 * k as u32 + 2, 2);
                let hdr = f.hdr[(y * w + x) as usize][0];
                assert!((hdr - e).abs() <= 1e-6 * e, "{backend:?}: emitter {k} radiance {hdr}, emittance {e}");
                let got = f.image.pixel(x, y)[0];
                let expect = (trisample::tonemap::display(e, exposure) * 255.0).round() as i32;
                assert!(
                    (i32::from(got) - expect).abs() <= 1,
                    "{backend:?} exposure {exposure}: emittance {e} shows {got}, host {expect}"
                );
                assert!(
                    got >= last,
                    "{backend:?} exposure {exposure}: display falls from {last} to {got} at emittance {e}"
                );
                last = got;
                shown.push(got.to_string());
            }
            report(
                &format!("tone curve, emittance 1e-6 … 1e6, exposure {exposure}"),
                backend,
                format!("8-bit values {}", shown.join(" ")),
            );
        }
        assert_no_validation_messages(&r);
    }
}

// ---------------------------------------------------------------------------------------------
// Bounce limits: 0 and 64 in a hall of mirrors; more than 64 is an error.

/// Two parallel mirrors (y = 0 facing up, y = 1 facing down, base colour `base`, reflectance 1,
/// roughness 0), 101 long and 2·`wide` wide, and an emitter of radiance 1 closing the hall at
/// x = `wall`, facing −x. The eye sits half-way at the origin's end and looks along
/// (1, 1, 0)/√2: the centre ray (odd sides) meets the mirrors at x = 0.5, 1.5, … and reaches the
/// emitter after ⌊wall + 0.5⌋ reflections. With `wide` = 2 each reflected ray starts offset_ray's
/// 100/65536 = 1.5e-3 off the mirror (the offset scales with the triangle), which shortens the
/// zig-zag by 1.5e-3 per bounce: 0.09 after 60, inside the 0.25 margin of a wall at k + 0.25.
fn hall_of_mirrors(base: f32, wall: f32, wide: f32) -> Scene {
    let mut mirror = Material::diffuse("mirror", Vec3::splat(base));
    mirror.reflectance = 1.0;
    mirror.roughness = 0.0;
    let long = 100.0;
    let floor = Mesh {
        name: "lower".into(),
        positions: vec![
            Vec3::new(-1.0, 0.0, -wide),
            Vec3::new(long, 0.0, -wide),
            Vec3::new(long, 0.0, wide),
            Vec3::new(-1.0, 0.0, wide),
        ],
        normals: vec![Vec3::Y; 4],
        indices: vec![[0, 1, 2], [0, 2, 3]],
        material: 0,
        ..Default::default()
    };
    let ceiling = Mesh {
        name: "upper".into(),
        positions: floor.positions.iter().map(|p| Vec3::new(p.x, 1.0, p.z)).collect(),
        normals: vec![Vec3::NEG_Y; 4],
        ..floor.clone()
    };
    let end = Mesh {
        name: "end".into(),
        positions: vec![
            Vec3::new(wall, 0.0, -wide),
            Vec3::new(wall, 1.0, -wide),
            Vec3::new(wall, 1.0, wide),
            Vec3::new(wall, 0.0, wide),
        ],
        normals: vec![Vec3::NEG_X; 4],
        indices: vec![[0, 1, 2], [0, 2, 3]],
        material: 1,
        ..Default::default()
    };
    let camera =
        Camera { eye: Vec3::new(0.0, 0.5, 0.0), target: Vec3::new(1.0, 1.5, 0.0), up: Vec3::Z, fov_y_deg: 20.0 };
    scene_of(vec![floor, ceiling, end], vec![mirror, emitter(1.0)], camera)
}

#[test]
fn bounce_limits_0_and_64_in_a_hall_of_mirrors() {
    within(Duration::from_secs(300), "hall of mirrors", || {
        let (w, h) = (33u32, 33u32);
        for backend in BACKENDS {
            let mut lines = Vec::new();
            // 60 reflections with base 0.99: 0.99^60 (f32 products of 60 factors: 1e-5 rel).
            // 70 reflections are past the limit: 0 exactly. Bounces 0: the mirror alone, 0.
            for (wall, bounces, reflections) in
                [(60.25f32, 64u32, 60i32), (70.25, 64, 70), (60.25, 0, 60), (0.75, 1, 1)]
            {
                let mut r = renderer(backend, hall_of_mirrors(0.99, wall, 2.0));
                let s = RenderSettings { width: w, height: h, bounces, light_samples: 4, ..RenderSettings::default() };
                let what = format!("{backend:?} hall wall {wall} bounces {bounces}");
                let f = render_checked(&mut r, &s, &what);
                let expect = if reflections as u32 <= bounces { 0.99f64.powi(reflections) } else { 0.0 };
                let got = f64::from(centre(&f, w, h)[0]);
                assert!(
                    (got - expect).abs() <= 1e-5 * expect.max(1e-30) || got == expect,
                    "{what}: centre {got}, expect {expect}"
                );
                // Mirrors of reflectance ≤ 1 cannot amplify: nothing brighter than the emitter.
                let brightest = f.hdr.iter().flat_map(|p| p[..3].to_vec()).fold(0.0f32, f32::max);
                assert!(brightest <= 1.0 + 1e-6, "{what}: {brightest} brighter than the only emitter");
                // At most 1 + bounces rays per path (no diffuse surface: no shadow rays).
                assert!(f.stats.rays <= u64::from(w * h) * u64::from(1 + bounces), "{what}: {} rays", f.stats.rays);
                lines.push(format!(
                    "{reflections} reflections, limit {bounces}: {got:.6} (expect {expect:.6}), {:.1} rays/px",
                    f.stats.rays as f64 / f64::from(w * h)
                ));
                assert_no_validation_messages(&r);
            }
            // Lossless mirrors (base 1), 2000 wide so that no ray leaves through the sides: every
            // path runs to the limit of 64 and ends (65 rays a path).
            let mut r = renderer(backend, hall_of_mirrors(1.0, 99.25, 1000.0));
            for s in every_method(w, h) {
                let settings = RenderSettings {
                    width: w,
                    height: h,
                    bounces: 64,
                    light_samples: 4,
                    sampling: s.clone(),
                    ..RenderSettings::default()
                };
                let t = Instant::now();
                let f = render_checked(&mut r, &settings, &format!("{backend:?} lossless hall {}", label(&s)));
                let brightest = f.hdr.iter().flat_map(|p| p[..3].to_vec()).fold(0.0f32, f32::max);
                assert!(brightest <= 1.0 + 1e-6, "{backend:?}: lossless hall {brightest}");
                if s.method() == Method::Classic {
                    assert_eq!(f.stats.rays, 65 * u64::from(w * h), "{backend:?}: a lossless path is not 65 rays");
                    lines.push(format!(
                        "lossless 64 bounces: {:.1} rays/px, {:.0} ms",
                        f.stats.rays as f64 / f64::from(w * h),
                        t.elapsed().as_secs_f64() * 1e3
                    ));
                }
            }
            // 65 bounces: a clear error.
            let err = r
                .render(&RenderSettings { width: w, height: h, bounces: 65, ..RenderSettings::default() })
                .err()
                .expect("65 bounces accepted");
            assert!(format!("{err:#}").contains("bounces"), "{err:#}");
            assert_no_validation_messages(&r);
            report("bounce limit 0 / 64, hall of mirrors", backend, lines.join("; "));
        }
    });
}

#[test]
fn a_stack_of_glass_panes_branches_and_stays_bounded() {
    // Eight parallel panes of IOR 3 (F = 0.25 at normal incidence) between the eye and an
    // emitter of radiance 1: every interface splits the path, far more branches than the stack
    // of 4 holds. Reflection and transmission weights sum to at most the incoming one, so no
    // pixel may exceed 1; the straight-through path alone carries 0.75^8 = 0.100, a lower bound
    // for the centre. 64 bounces, every method.
    within(Duration::from_secs(300), "glass stack", || {
        let mut meshes: Vec<Mesh> =
            (0..8).map(|k| square_y(&format!("pane{k}"), 100.0, 0.0, 1.0 + 0.1 * k as f32, Vec3::NEG_Y, 0)).collect();
        meshes.push(square_y("light", 100.0, 0.0, 3.0, Vec3::NEG_Y, 1));
        let camera = Camera { eye: Vec3::ZERO, target: Vec3::Y, up: Vec3::Z, fov_y_deg: 60.0 };
        let scene = scene_of(meshes, vec![glass(3.0, 0.0), emitter(1.0)], camera);
        for backend in BACKENDS {
            let mut r = renderer(backend, scene.clone());
            let mut centre_min = f32::MAX;
            for s in every_method(33, 33) {
                let settings = RenderSettings {
                    width: 33,
                    height: 33,
                    bounces: 64,
                    light_samples: 1,
                    sampling: s.clone(),
                    ..RenderSettings::default()
                };
                let f = render_checked(&mut r, &settings, &format!("{backend:?} glass stack {}", label(&s)));
                let brightest = f.hdr.iter().flat_map(|p| p[..3].to_vec()).fold(0.0f32, f32::max);
                assert!(brightest <= 1.0 + 1e-5, "{backend:?} {}: {brightest} > 1", label(&s));
                let c = centre(&f, 33, 33)[0];
                assert!(
                    c >= 0.75f32.powi(8) * (1.0 - 1e-4),
                    "{backend:?} {}: centre {c} below the straight path",
                    label(&s)
                );
                centre_min = centre_min.min(c);
            }
            report(
                "8 glass panes IOR 3, 64 bounces (branch stack overflow)",
                backend,
                format!("every method: ≤ 1 everywhere, centre ≥ {centre_min:.4} (straight path 0.1001)"),
            );
            assert_no_validation_messages(&r);
        }
    });
}

// ---------------------------------------------------------------------------------------------
// Degenerate geometry.

#[test]
fn degenerate_sliver_and_duplicate_triangles_change_nothing() {
    // The Cornell box plus: zero-area triangles (three equal vertices; three collinear ones),
    // some of them emissive (an emitter of zero area carries no power and must not be sampled);
    // slivers across the room 1e-7 m wide (about two f32 ulps at 0.3 m: a primary ray hits one
    // with probability ~1e-5 per pixel it crosses; an emissive one gets a power share of ~1e-7
    // that no stratum of 8 light samples lands in) and 1e-20 m wide (below an ulp: it rounds to a
    // line, a zero-area triangle with distinct vertices); and exact duplicates of the back wall, of the tall block and of
    // a triangle inside one mesh (the same surface twice, same material: same shading whichever
    // copy a ray reports). So the frame must equal the plain box's except on the odd pixel:
    // 99.9 % of pixels within 1/255 and no pixel further than 2/255 (one primary ray on a
    // sliver in a 96×96 frame would be one pixel; a shadow ray stopped by one moves a pixel by
    // at most 1/8 of its direct light).
    let plain = cornell_box();
    let mut scene = cornell_box();
    let white = 0u32;
    let mut glow = Material::diffuse("glow", Vec3::ONE);
    glow.emittance = Vec3::splat(5.0);
    scene.materials.push(glow);
    let glow = scene.materials.len() as u32 - 1;
    let a = Vec3::new(0.15, 0.25, 0.3);
    let b = Vec3::new(0.45, 0.35, 0.35);
    let perp = Vec3::new(0.0, 0.0, 1.0);
    let degenerate = Mesh {
        name: "degenerate".into(),
        positions: vec![a, a, a, a, (a + b) * 0.5, b, b, b],
        normals: Vec::new(),
        indices: vec![[0, 1, 2], [3, 4, 5], [5, 6, 7], [0, 4, 7]],
        material: white,
        ..Default::default()
    };
    let degenerate_light = Mesh { name: "degenerate_light".into(), material: glow, ..degenerate.clone() };
    let sliver = |name: &str, width: f32, material: u32| Mesh {
        name: name.into(),
        positions: vec![a, b, a + perp * width, b + Vec3::new(0.0, width, 0.0)],
        normals: Vec::new(),
        indices: vec![[0, 1, 2], [1, 0, 3]],
        material,
        ..Default::default()
    };
    let wall = plain.meshes.iter().position(|m| m.name == "back_wall").unwrap() as u32;
    let block = plain.meshes.iter().position(|m| m.name == "tall_block").unwrap() as u32;
    let mut doubled = plain.meshes[block as usize].clone();
    doubled.name = "tall_block_doubled_inside".into();
    let first = doubled.indices[0];
    doubled.indices.push(first);
    for mesh in [
        degenerate,
        degenerate_light,
        sliver("sliver_1e-7", 1e-7, white),
        sliver("sliver_1e-20", 1e-20, white),
        sliver("sliver_light", 1e-7, glow),
        doubled,
    ] {
        scene.meshes.push(mesh);
        scene.instances.push(Instance { mesh: scene.meshes.len() as u32 - 1, transform: Mat4::IDENTITY });
    }
    for mesh in [wall, block] {
        scene.instances.push(Instance { mesh, transform: Mat4::IDENTITY });
    }
    let (w, h) = (96u32, 96u32);
    for backend in BACKENDS {
        let mut test = renderer(backend, scene.clone());
        let mut refr = renderer(backend, plain.clone());
        let mut worst = (1.0f64, 0u8);
        for s in every_method(w, h) {
            let settings = frame_settings(w, h, 8, s.clone());
            let what = format!("{backend:?} degenerate {}", label(&s));
            let a = render_checked(&mut test, &settings, &what);
            let b = render_checked(&mut refr, &settings, &what);
            let (close, _) = display_agreement(&a.image, &b.image, 1);
            let max = a
                .image
                .pixels
                .iter()
                .zip(&b.image.pixels)
                .map(|(p, q)| (0..3).map(|c| p[c].abs_diff(q[c])).max().unwrap())
                .max()
                .unwrap();
            assert!(close >= 0.999 && max <= 2, "{what}: {:.3} % within 1/255, max diff {max}", close * 100.0);
            worst = (worst.0.min(close), worst.1.max(max));
        }
        report(
            "degenerate, sliver and duplicate triangles",
            backend,
            format!("every method 96x96 vs plain box: ≥ {:.2} % within 1/255, max diff {}/255; {} world triangles, {} sampled lights", worst.0 * 100.0, worst.1, test.accel_stats.triangles, trisample::scene::WorldGeometry::from_scene(&scene).lights.len()),
        );
        assert_no_validation_messages(&test);
        assert_no_validation_messages(&refr);
    }
}

#[test]
fn a_scene_whose_only_emitter_is_degenerate_is_black() {
    // The light list is empty (zero-area emitters are dropped): nothing lights anything, every
    // pixel is 0, and no shadow ray is cast.
    let mut scene = cornell_box();
    let light = scene.meshes.iter_mut().find(|m| m.name == "light").unwrap();
    let p = light.positions[0];
    light.positions = vec![p; light.positions.len()];
    for backend in BACKENDS {
        let mut r = renderer(backend, scene.clone());
        for s in every_method(32, 32) {
            let f = render_checked(
                &mut r,
                &frame_settings(32, 32, 8, s.clone()),
                &format!("{backend:?} no light {}", label(&s)),
            );
            assert!(
                f.hdr.iter().all(|p| p[..3] == [0.0; 3]),
                "{backend:?} {}: light from a zero-area emitter",
                label(&s)
            );
            assert_eq!(f.stats.rays, f.stats.samples_traced, "{backend:?}: shadow rays without a light");
        }
        report("only emitter degenerate (empty light list)", backend, "every method: all pixels 0, 1 ray per sample");
        assert_no_validation_messages(&r);
    }
}

#[test]
fn a_million_overlapping_triangles_build_and_render_in_bounded_time() {
    // 1 000 000 equilateral triangles of circumradius 1 in the plane z = 0, each rotated about
    // the z axis by its own angle: every one contains the disk of radius 0.5 that the camera
    // sees, so every primary ray hits all of them at the same t (the worst case for any
    // hierarchy: no box can be skipped, and closest-hit ties everywhere). Lit by an emitter
    // behind the eye. Classic, 8×8, both back-ends. Reference: the same plane as one triangle;
    // the shading of a hit on any copy is the same (same plane, normal and material), so the
    // frames agree to the rounding of the hit point (1e-4 relative). Time limit 240 s for build
    // and render (2-core CI); the measured time goes to docs/ROBUSTNESS.md.
    let n = 1_000_000u32;
    let tri = |phi: f32| -> [Vec3; 3] {
        let v = |k: f32| {
            let a = phi + k * std::f32::consts::TAU / 3.0;
            Vec3::new(a.cos(), a.sin(), 0.0)
        };
        [v(0.0), v(1.0), v(2.0)]
    };
    let mut positions = Vec::with_capacity(3 * n as usize);
    for k in 0..n {
        positions.extend(tri(k as f32 * std::f32::consts::TAU / 3.0 / n as f32));
    }
    let mesh = |positions: Vec<Vec3>| {
        let count = positions.len() as u32 / 3;
        Mesh {
            name: "overlap".into(),
            positions,
            normals: Vec::new(),
            indices: (0..count).map(|k| [3 * k, 3 * k + 1, 3 * k + 2]).collect(),
            material: 0,
            ..Default::default()
        }
    };
    let light = Mesh {
        name: "light".into(),
        positions: vec![
            Vec3::new(-2.0, -2.0, 3.0),
            Vec3::new(2.0, -2.0, 3.0),
            Vec3::new(2.0, 2.0, 3.0),
            Vec3::new(-2.0, 2.0, 3.0),
        ],
        normals: vec![Vec3::NEG_Z; 4],
        indices: vec![[0, 1, 2], [0, 2, 3]],
        material: 1,
        ..Default::default()
    };
    let camera = Camera {
        eye: Vec3::new(0.0, 0.0, 2.0),
        target: Vec3::ZERO,
        up: Vec3::Y,
        fov_y_deg: 2.0 * (0.2f32 / 2.0).atan().to_degrees(),
    };
    let materials = vec![Material::diffuse("white", Vec3::splat(0.8)), emitter(1.0)];
    let heavy = scene_of(vec![mesh(positions), light.clone()], materials.clone(), camera.clone());
    let single = scene_of(vec![mesh(tri(0.0).to_vec()), light], materials, camera);
    let s = RenderSettings { width: 8, height: 8, light_samples: 4, ..RenderSettings::default() };
    for backend in BACKENDS {
        let (heavy, s2) = (heavy.clone(), s.clone());
        let (frame, build_s, render_s, accel_ms, triangles, nodes) =
            within(Duration::from_secs(240), "1M overlapping triangles", move || {
                let t = Instant::now();
                let mut r = renderer(backend, heavy);
                let build_s = t.elapsed().as_secs_f64();
                let t = Instant::now();
                let frame = render_checked(&mut r, &s2, &format!("{backend:?} 1M overlapping"));
                let render_s = t.elapsed().as_secs_f64();
                assert_no_validation_messages(&r);
                (frame, build_s, render_s, r.accel_stats.build_ms, r.accel_stats.triangles, r.accel_stats.nodes)
            });
        let mut r = renderer(backend, single.clone());
        let reference = render_checked(&mut r, &s, &format!("{backend:?} single triangle"));
        let rgb_ref: Vec<[f32; 3]> = reference.hdr.iter().map(rgb).collect();
        let (bad, worst) = same_ray_mismatch(&frame.hdr, &rgb_ref);
        assert_eq!(bad, 0, "{backend:?}: 1M overlapping triangles shade differently from one (max rel {worst})");
        assert!(reference.hdr.iter().all(|p| p[0] > 0.0), "{backend:?}: the reference plane is not lit");
        report(
            "1,000,000 overlapping triangles, classic 8x8",
            backend,
            format!(
                "{triangles} triangles, {nodes} BVH nodes; renderer (flatten + upload + accel {accel_ms:.0} ms + pipelines) {build_s:.1} s, frame {render_s:.2} s ({} rays); max rel diff vs one triangle {worst:.1e}",
                frame.stats.rays
            ),
        );
        assert_no_validation_messages(&r);
    }
}
