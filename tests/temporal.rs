//! Reuse across frames (`--temporal`): a still camera converges toward the SSAA 8×8
//! reference over the jittered lattices; the first frame after a reset is the frame alone (at its
//! jitter); behind a moving edge the output is this frame's alone wherever the reprojection twin
//! rejects history; a temporal path is deterministic and validation-clean on both back-ends; the
//! temporal bench runs every configuration with and without reuse.

mod common;

use common::*;
use glam::Vec3;
use std::process::Command;
use trisample::bench::csv::{columns, TemporalFrameRow, TemporalRow};
use trisample::bench::reference::reference_image;
use trisample::bench::temporal::render_sequence;
use trisample::image_io::Rgba8Image;
use trisample::layout::STATE_TRACED;
use trisample::metrics::compare;
use trisample::oracles::temporal::{History, HistoryTest, Rejection, Surfaces};
use trisample::render::temporal::{jitter, MAX_FRAMES};
use trisample::render::{BackendChoice, RenderSettings, Renderer};
use trisample::sampling::lattice::position;
use trisample::sampling::{Coverage, Lattice, Method, SamplingParams, SamplingSettings};
use trisample::scene::path::CameraPath;

use trisample::scene::{cornell_box, Camera, PunctualLight};

fn settings(method: Method, threshold: f32, temporal: bool) -> RenderSettings {
    RenderSettings {
        width: 48,
        height: 40,
        sampling: SamplingParams {
            method,
            ss: if method == Method::Classic { 1 } else { 2 },
            levels: if method.is_adaptive() { 3 } else { 1 }.into(),
            threshold,
            lattice: Lattice::Nested,
            temporal,
            ..SamplingParams::default()
        }
        .settings()
        .unwrap(),
        ..RenderSettings::default()
    }
}

/// Level 0 alone at `offset`: τ = ∞ without coverage, what a frame with complete history traces.
fn level0_alone(method: Method, offset: [f32; 2]) -> RenderSettings {
    let s = settings(method, f32::INFINITY, false);
    let p = SamplingParams { coverage: Some(Coverage::Off), offset, ..SamplingParams::from(&s.sampling) };
    RenderSettings { sampling: p.settings().unwrap(), ..s }
}

fn flip(r: &mut Renderer, s: &RenderSettings, reference: &Rgba8Image) -> (f64, u64) {
    let f = r.render(s).unwrap();
    (compare(&f.image, reference).unwrap().flip_mean, f.stats.rays)
}

/// Frame k (k = 1…11) of a still camera against the 8×8 reference. The first frame is not
/// jittered; from the second on the jitters are a 4×4 grid across one finest spacing, in pairs
/// mirrored through the centre. After each pair the mean is centred: every odd frame from the
/// third on is at least as good as the third, and the balanced subsets at frames 5 and 9 (the
/// first frame plus the centre 2×2, plus the corners) improve on each other. An even frame holds
/// one unpaired jitter and may be worse than the frame before it, so it is not asserted on. After
/// 9 frames both adaptive methods are at or below rgss's still FLIP, and history is complete:
/// frames 10 and 11 are frame 9's image, and the adaptive methods trace only level 0 there (a
/// still camera's pixel hits are the previous frame's).
#[test]
fn a_still_camera_converges_toward_the_reference() {
    let dir = std::env::temp_dir().join(format!("trisample-temporal-{}", std::process::id()));
    let mut r = renderer(BackendChoice::Bvh, cornell_box());
    let (reference, _) = reference_image(&mut r, &settings(Method::Classic, 0.0, false), 8, &dir).unwrap();
    let (rgss, _) = flip(&mut r, &settings(Method::Rgss, 0.0, false), &reference);
    let complete = MAX_FRAMES as usize;
    for (method, tau) in [(Method::Quad, 0.0), (Method::Tri, 0.05), (Method::Classic, 0.0)] {
        r.reset_history();
        let frames: Vec<_> = (0..complete + 2).map(|_| r.render(&settings(method, tau, true)).unwrap()).collect();
        let f: Vec<f64> = frames.iter().map(|frame| compare(&frame.image, &reference).unwrap().flip_mean).collect();
        let rays: Vec<u64> = frames.iter().map(|frame| frame.stats.rays).collect();
        eprintln!("{method:?} τ={tau}: rgss {rgss:.5}, temporal {f:.5?}, rays {rays:?}");
        // Tri at τ = 0.05 decides afresh on every jittered lattice, so its balanced frames are
        // not means of the same samples: within 1 % (measured: frame 5 0.07 % above frame 3).
        let slack = if method == Method::Tri { 1.01 } else { 1.0 };
        for k in (4..complete).step_by(2) {
            assert!(f[k] <= f[2] * slack, "{method:?}: frame {} FLIP {} above frame 3's {}", k + 1, f[k], f[2]);
        }
        assert!(f[8] < f[4], "{method:?}: frame 9 FLIP {} not below frame 5's {}", f[8], f[4]);
        let last = complete - 1;
        for k in complete..complete + 2 {
            assert!(frames[k].hdr == frames[last].hdr, "{method:?}: frame {} moved from the complete history", k + 1);
        }
        if method.is_adaptive() {
            assert!(f[last] <= rgss, "{method:?}: {complete} frames FLIP {} above rgss's {rgss}", f[last]);
            // Complete history: level 0 alone (τ = ∞, at the next frame's jitter).
            let want = r.render(&level0_alone(method, jitter(complete as u64 - 1, 0.5))).unwrap().stats.rays;
            assert_eq!(rays[complete], want, "{method:?}: frame {}'s rays with complete history", complete + 1);
            assert!(rays[complete] * 2 < rays[last], "{method:?}: rays {} then {}", rays[last], rays[complete]);
        }
        if method == Method::Quad {
            check_running_mean(&mut r, &frames[last].hdr);
        }
    }
    let _ = std::fs::remove_dir_all(dir);
    assert_no_validation_messages(&r);
}

/// Quad at τ = 0 with complete history holds the unjittered first frame and the first 8 jitters,
/// each at weight 1/9. Checked against that mean of the frames rendered alone, in linear
/// radiance: 9 f32 blends round to a few parts in 10⁷ (measured 2e-7).
fn check_running_mean(r: &mut Renderer, got: &[[f32; 4]]) {
    let alone = |r: &mut Renderer, offset: [f32; 2]| {
        let mut s = settings(Method::Quad, 0.0, false);
        s.sampling.offset = offset;
        r.render(&s).unwrap().hdr
    };
    let n = f64::from(MAX_FRAMES);
    let mut want = vec![[0.0f64; 3]; got.len()];
    for offset in std::iter::once([0.0, 0.0]).chain((0..u64::from(MAX_FRAMES) - 1).map(|k| jitter(k, 0.5))) {
        for (w, a) in want.iter_mut().zip(alone(r, offset)) {
            (0..3).for_each(|c| w[c] += f64::from(a[c]) / n);
        }
    }
    let worst = got
        .iter()
        .zip(&want)
        .flat_map(|(g, w)| (0..3).map(move |c| (f64::from(g[c]) - w[c]).abs() / w[c].abs().max(1e-3)))
        .fold(0.0, f64::max);
    eprintln!("quad τ=0, complete history: {worst:e} from the mean of the frames alone (relative)");
    assert!(worst < 1e-5, "quad τ=0, complete history: {worst:e} from the mean of the frames alone");
}

/// With reuse on, the first frame after a reset has no history and no jitter: it is the
/// non-temporal frame — bit-identical image, the same rays plus one pixel-hit ray per pixel.
#[test]
fn the_first_temporal_frame_is_the_frame_alone() {
    let mut r = renderer(BackendChoice::Bvh, cornell_box());
    for (method, tau) in [(Method::Tri, 0.05), (Method::Classic, 0.0)] {
        let want = r.render(&settings(method, tau, false)).unwrap();
        r.reset_history();
        let got = r.render(&settings(method, tau, true)).unwrap();
        assert!(got.image == want.image, "{method:?}: first temporal frame differs from the frame alone");
        assert_eq!(got.stats.rays, want.stats.rays + 48 * 40, "{method:?}: rays");
    }
    assert_no_validation_messages(&r);
}

/// The block over a floor under a point light, so the floor's radiance varies and a blend with
/// history shows.
fn lit_floor_and_block() -> trisample::scene::Scene {
    let mut scene = floor_and_block();
    scene.punctual_lights.push(PunctualLight::point(Vec3::new(1.0, 3.0, 1.0), Vec3::ONE, 20.0));
    scene
}

/// The camera slid sideways by 0.15 (the block uncovers a strip of floor).
fn slid(prev: &Camera) -> Camera {
    Camera { eye: prev.eye + Vec3::X * 0.15, target: prev.target + Vec3::X * 0.15, ..prev.clone() }
}

/// Each pixel centre's first hit, from a classic frame (its one sample a pixel is the centre).
fn surfaces(r: &mut Renderer, cam: &Camera, w: u32, h: u32) -> Surfaces {
    r.set_camera(cam.clone());
    let s = RenderSettings { width: w, height: h, ..settings(Method::Classic, 0.0, false) };
    let (_, capture) = r.render_captured(&s).unwrap();
    Surfaces::from_hits(w, h, &capture.levels[0].hit)
}

/// A camera sliding past a block over a floor: the GPU keeps a pixel's history (its frame count
/// above 1) exactly where the host twin's blend does, both ways; wherever the twin rejects it
/// (the floor the block uncovered, and every pixel whose 4×4 history fetch crosses the block's
/// outline) the temporal frame's radiance is exactly this frame's alone; where history is kept,
/// pixels blend it in. The GPU tests object keys, the
/// twin materials: in this scene each object has its own material. At most 3 % of either side may
/// differ (the twin rounds in f64, the GPU in f32: a reprojection within ~1e-3 px of a pixel
/// boundary can fall on either side); measured: none either way.
#[test]
fn history_is_rejected_where_the_twin_rejects_it() {
    let (w, h) = (48u32, 32u32);
    for backend in BACKENDS {
        let mut r = renderer(backend, lit_floor_and_block());
        let prev = r.scene().camera.clone();
        let cur = slid(&prev);
        let verdict =
            HistoryTest::default().blend(&cur, &surfaces(&mut r, &cur, w, h), &prev, &surfaces(&mut r, &prev, w, h));
        let footprint = verdict.iter().filter(|v| **v == History::Rejected(Rejection::Footprint)).count();
        let s = RenderSettings { width: w, height: h, ..settings(Method::Classic, 0.0, true) };
        r.reset_history();
        r.set_camera(prev.clone());
        r.render(&s).unwrap();
        r.set_camera(cur.clone());
        let frame = r.render(&s).unwrap();
        let (blended, frames) = (frame.hdr, frame.history_frames);
        assert_eq!(frames.len(), blended.len(), "{backend:?}: a frame count a pixel");
        // In motion the frame is not jittered.
        let alone_s = RenderSettings { width: w, height: h, ..settings(Method::Classic, 0.0, false) };
        let alone = r.render(&alone_s).unwrap().hdr;
        // The GPU's verdict: the frames a pixel's history holds, 1 where it rejected history.
        let (mut rejected, mut mismatched, mut blended_pixels) = (0, 0, 0);
        let (mut kept, mut kept_but_rejected) = (0, 0);
        for (i, v) in verdict.iter().enumerate() {
            let same = blended[i] == alone[i];
            let gpu_rejected = frames[i] == 1;
            if matches!(v, History::Rejected(_)) {
                rejected += 1;
                mismatched += usize::from(!same || !gpu_rejected);
            } else {
                kept += 1;
                kept_but_rejected += usize::from(gpu_rejected);
                blended_pixels += usize::from(!same);
            }
        }
        eprintln!(
            "{backend:?}: {rejected} rejected ({footprint} near an edge), {mismatched} of them kept; {kept} kept, \
             {kept_but_rejected} of them rejected; {blended_pixels} kept pixels blended"
        );
        assert!(rejected >= 20, "{backend:?}: only {rejected} pixels lose history: the block uncovers too little");
        assert!(footprint >= 20, "{backend:?}: only {footprint} pixels lose history near an edge");
        assert!(
            mismatched * 100 <= rejected * 3,
            "{backend:?}: {mismatched} of {rejected} rejected pixels kept history"
        );
        // Both directions: a GPU that rejected nearly everything would pass the test above.
        assert!(
            kept_but_rejected * 100 <= kept * 3,
            "{backend:?}: {kept_but_rejected} of {kept} pixels the twin keeps lost their history"
        );
        assert!(blended_pixels > 0, "{backend:?}: no pixel kept history");
        assert_no_validation_messages(&r);
    }
}

/// The same temporal path twice on a fresh renderer: identical images, frame by frame, on both
/// back-ends, with no validation message; reuse really changes the pictures.
#[test]
fn a_temporal_path_is_deterministic_on_both_backends() {
    let poses = CameraPath::parse("orbit", &cornell_box().camera).unwrap().poses(4).unwrap();
    let s = RenderSettings { width: 32, height: 24, ..settings(Method::Tri, 0.05, true) };
    let still = RenderSettings { sampling: SamplingSettings { temporal: false, ..s.sampling.clone() }, ..s.clone() };
    for backend in BACKENDS {
        let run = |s: &RenderSettings| {
            let mut r = renderer(backend, cornell_box());
            let seq = render_sequence(&mut r, s, &poses).unwrap();
            assert_no_validation_messages(&r);
            seq.images
        };
        let (a, b) = (run(&s), run(&s));
        assert!(a == b, "{backend:?}: a temporal path is not deterministic");
        assert!(run(&still)[1..] != a[1..], "{backend:?}: reuse changes nothing along the path");
    }
}

/// `bench --path … --temporal` follows each configuration that can reuse history with its
/// temporal twin: labelled, flagged in temporal.json and in both CSVs.
#[test]
fn the_temporal_bench_runs_each_configuration_with_and_without_reuse() {
    let out = std::env::temp_dir().join(format!("trisample-temporal-bench-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&out);
    let o = Command::new(env!("CARGO_BIN_EXE_trisample"))
        .args(["bench", "--path", "still", "--path-frames", "2", "--temporal", "--width", "24", "--height", "16"])
        .args(["--reference-ss", "2", "--thresholds", "0.05", "--levels", "2", "--rules", "support"])
        .args(["--baselines", "none", "--backend", "bvh", "--out-dir"])
        .arg(&out)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let json: serde_json::Value = serde_json::from_slice(&std::fs::read(out.join("temporal.json")).unwrap()).unwrap();
    let runs = json["runs"].as_array().unwrap();
    let flags: Vec<(String, bool)> =
        runs.iter().map(|r| (r["method"].as_str().unwrap().to_string(), r["temporal"].as_bool().unwrap())).collect();
    for m in ["classic", "ssaa", "rgss", "quad", "tri"] {
        for t in [false, true] {
            assert!(flags.contains(&(m.to_string(), t)), "{m} temporal={t} missing from {flags:?}");
        }
    }
    // The temporal column closes the columns each file has always had (the key columns it gained
    // follow it).
    let csv = std::fs::read_to_string(out.join("temporal.csv")).unwrap();
    let header = columns::<TemporalRow>();
    assert_eq!(csv.lines().next().unwrap(), header.join(","), "{csv}");
    let temporal = header.iter().position(|c| c == "temporal").expect("a temporal column");
    assert_eq!(temporal, 25, "temporal.csv: the temporal column moved: {header:?}");
    let flagged = csv.lines().skip(1).filter(|l| l.split(',').nth(temporal) == Some("true")).count();
    assert_eq!(flagged, runs.len() / 2, "{csv}");
    let frames = std::fs::read_to_string(out.join("temporal_frames.csv")).unwrap();
    let header = columns::<TemporalFrameRow>();
    assert_eq!(frames.lines().next().unwrap(), header.join(","), "{frames}");
    assert_eq!(header.iter().position(|c| c == "temporal"), Some(15), "temporal_frames.csv: {header:?}");
    let _ = std::fs::remove_dir_all(out);
}

/// The bench's reference is SSAA sub-frames, each alone: a frame setting with `--temporal` (the
/// temporal bench's) must not jitter or blend them.
#[test]
fn the_reference_ignores_temporal_reuse() {
    let base = std::env::temp_dir().join(format!("trisample-temporal-ref-{}", std::process::id()));
    let mut r = renderer(BackendChoice::Bvh, cornell_box());
    let s = RenderSettings { width: 24, height: 16, ..settings(Method::Tri, 0.05, false) };
    let t = RenderSettings { sampling: SamplingSettings { temporal: true, ..s.sampling.clone() }, ..s.clone() };
    let (plain, _) = reference_image(&mut r, &s, 4, &base.join("a")).unwrap();
    let (with_reuse, cached) = reference_image(&mut r, &t, 4, &base.join("b")).unwrap();
    assert!(!cached);
    assert!(plain == with_reuse, "the reference changed with --temporal");
    let _ = std::fs::remove_dir_all(base);
}

/// Rays where reuse fails: at τ = ∞ nothing is refined by contrast, so every refined sample of a
/// temporal frame is one whose pixel lost its history. A still camera loses none (the frame
/// traces what it traces alone, plus the pixel hits); sliding past the block, the uncovered
/// floor and the outline are refined — some samples, and no more than the rejected pixels'
/// neighbourhoods hold (each rejected pixel's coarse samples refine at most the 4×4 finest
/// samples around them at S = 2, L = 3, plus the level between: 20 a pixel), and each of them,
/// read from a capture, within one coarse spacing of a pixel the twin says lost its history
/// (measured: 0.41 spacings at most).
#[test]
fn the_decision_refines_where_history_was_lost() {
    let (w, h) = (48u32, 32u32);
    let mut r = renderer(BackendChoice::Bvh, lit_floor_and_block());
    let prev = r.scene().camera.clone();
    let cur = slid(&prev);
    let verdict =
        HistoryTest::default().history(&cur, &surfaces(&mut r, &cur, w, h), &prev, &surfaces(&mut r, &prev, w, h));
    let rejected = verdict.iter().filter(|v| matches!(v, History::Rejected(_))).count() as u64;
    let s = RenderSettings { width: w, height: h, ..settings(Method::Tri, f32::INFINITY, true) };
    // The second frame alone: jittered where the camera held still, not where it moved.
    let alone = RenderSettings { width: w, height: h, ..settings(Method::Tri, f32::INFINITY, false) };
    let mut still = alone.clone();
    still.sampling.offset = jitter(0, 0.5);
    let still_samples = r.render(&still).unwrap().stats.samples_traced;
    for (cam, moved) in [(&prev, false), (&cur, true)] {
        r.reset_history();
        r.set_camera(prev.clone());
        r.render(&s).unwrap();
        r.set_camera(cam.clone());
        // The pixel hits are traced where the camera moved (reused where it held still).
        let hits = if moved { u64::from(w * h) } else { 0 };
        let second = r.render(&s).unwrap().stats.samples_traced - hits;
        r.set_camera(cam.clone());
        let base = if moved { r.render(&alone).unwrap().stats.samples_traced } else { still_samples };
        let extra = second - base;
        eprintln!("moved {moved}: {extra} samples refined for {rejected} rejected pixels");
        if moved {
            assert!(extra > 0, "no sample refined where history was lost");
            assert!(extra <= 20 * rejected, "{extra} samples refined for {rejected} rejected pixels");
        } else {
            assert_eq!(extra, 0, "a still camera refined samples at τ = ∞");
        }
    }
    // Where: every sample the moved frame traces beyond the frame alone lies where history was
    // lost. A coarse sample is flagged when its own pixel lost history, and its flag reaches the
    // finer samples of the cells around it, at most one coarse spacing away on either axis.
    // Both frames captured: a renderer switching between captured and plain frames makes new
    // images, and new images hold no history.
    r.reset_history();
    r.set_camera(prev.clone());
    r.render_captured(&s).unwrap();
    r.set_camera(cur.clone());
    let (_, with) = r.render_captured(&s).unwrap();
    let (_, without) = r.render_captured(&alone).unwrap();
    let lost: Vec<[f32; 2]> = (0..w * h)
        .filter(|&i| matches!(verdict[i as usize], History::Rejected(_)))
        .map(|i| [(i % w) as f32, (i / w) as f32])
        .collect();
    // Chebyshev distance from p to the nearest lost pixel's square.
    let to_lost = |p: [f32; 2]| {
        let gap = |v: f32, lo: f32| (lo - v).max(v - lo - 1.0).max(0.0);
        lost.iter().map(|q| gap(p[0], q[0]).max(gap(p[1], q[1]))).fold(f32::INFINITY, f32::min)
    };
    let (mut checked, mut farthest) = (0, 0.0f32);
    for l in 1..with.levels.len() {
        let (a, b, reach) = (&with.levels[l], &without.levels[l], with.levels[l - 1].level.spacing);
        for (k, _) in
            a.state.iter().zip(&b.state).enumerate().filter(|(_, (&x, &y))| x == STATE_TRACED && y != STATE_TRACED)
        {
            let (i, j) = ((k as u32 % a.level.width) as i32, (k as u32 / a.level.width) as i32);
            let p = position(&a.level, i, j);
            let d = to_lost(p);
            assert!(d <= reach, "level {l} sample ({i}, {j}) at {p:?}: {d} px from any pixel that lost history");
            checked += 1;
            farthest = farthest.max(d / reach);
        }
    }
    eprintln!("{checked} extra samples, the farthest {farthest} coarse spacings from lost history");
    assert!(checked > 0, "the capture shows no extra sample");
    assert_no_validation_messages(&r);
}

/// Hysteresis keeps a decision: the first frame after a reset decides afresh (bit-identical to
/// the frame without it); on the next frame of a still camera it only adds flags (samples whose
/// neighbourhood was refined, with contrast in [hysteresis·τ, τ)), so at least as many samples are
/// traced; along an orbit over the checkerboard fewer pixels change their refinement from frame
/// to frame (the decision churn the temporal bench measures).
#[test]
fn hysteresis_keeps_the_decision_from_frame_to_frame() {
    let mut r = renderer(BackendChoice::Bvh, cornell_box());
    let plain = settings(Method::Tri, 0.05, false);
    let kept =
        RenderSettings { sampling: SamplingSettings { hysteresis: 0.25, ..plain.sampling.clone() }, ..plain.clone() };
    let want = r.render(&plain).unwrap();
    r.reset_history();
    let first = r.render(&kept).unwrap();
    assert!(first.image == want.image && first.stats.samples_traced == want.stats.samples_traced);
    let second = r.render(&kept).unwrap();
    assert!(second.stats.samples_traced > want.stats.samples_traced, "hysteresis added no sample");
    assert_no_validation_messages(&r);
    let churn = |h: &str| {
        let out = std::env::temp_dir().join(format!("trisample-hyst-{h}-{}", std::process::id()));
        let o = Command::new(env!("CARGO_BIN_EXE_trisample"))
            .args(["bench", "--suite", "--suite-only", "checker", "--path", "orbit", "--path-frames", "6"])
            .args(["--width", "64", "--height", "64", "--reference-ss", "2", "--thresholds", "0.05", "--levels", "3"])
            .args(["--rules", "support", "--finests", "lattice", "--baselines", "none", "--backend", "bvh"])
            .args(["--decision-churn", "--hysteresis", h, "--out-dir"])
            .arg(&out)
            .output()
            .unwrap();
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        let v: serde_json::Value =
            serde_json::from_slice(&std::fs::read(out.join("checker/temporal.json")).unwrap()).unwrap();
        let _ = std::fs::remove_dir_all(&out);
        let tri = v["runs"].as_array().unwrap().iter().find(|r| r["method"] == "tri").unwrap().clone();
        tri["decision_churn"]["changed_share"].as_f64().unwrap()
    };
    let (off, on) = (churn("0"), churn("0.25"));
    eprintln!("changed share: off {off:.4}, hysteresis 0.25 {on:.4}");
    assert!(on < off, "hysteresis did not steady the decision: {on} vs {off}");
}

/// In motion a pixel whose first hit is a mirror keeps no history: what a reflection shows moves
/// with the view, not with the surface. The floor under the block, the camera sliding sideways:
/// diffuse, most floor pixels keep history; a mirror, none does (each is this frame's alone).
/// (A flat mirror, as a curved one's pixels already fail the tangent-plane test of the 4×4 fetch
/// in motion.)
#[test]
fn mirrors_keep_no_history_in_motion() {
    let (w, h) = (48u32, 32u32);
    for mirror in [false, true] {
        let mut scene = lit_floor_and_block();
        if mirror {
            scene.materials[0].reflectance = 1.0;
            scene.materials[0].roughness = 0.0;
        }
        let mut r = renderer(BackendChoice::Bvh, scene);
        let prev = r.scene().camera.clone();
        let cur = slid(&prev);
        let seen = surfaces(&mut r, &cur, w, h).material.expect("materials");
        let s = RenderSettings { width: w, height: h, ..settings(Method::Tri, 0.05, true) };
        r.reset_history();
        r.set_camera(prev);
        r.render(&s).unwrap();
        r.set_camera(cur);
        let frames = r.render(&s).unwrap().history_frames;
        let floor: Vec<usize> = (0..frames.len()).filter(|&i| seen[i] == 0).collect();
        let kept = floor.iter().filter(|&&i| frames[i] > 1).count();
        eprintln!("mirror {mirror}: {kept} of {} floor pixels kept history", floor.len());
        assert!(floor.len() >= 1000, "only {} pixels see the floor", floor.len());
        if mirror {
            assert_eq!(kept, 0, "mirror pixels kept history in motion");
        } else {
            assert!(kept * 10 > floor.len() * 9, "{kept} of {} diffuse floor pixels kept history", floor.len());
        }
        assert_no_validation_messages(&r);
    }
}

/// History completes on a still camera however it got there, and only with the settings it was
/// made with. After a move, the still frames restart the mean from the last moving frame, which
/// stands for a reset's unjittered first frame: the 8th still frame completes it and the 9th is
/// frozen (level 0 alone), as the 9th and 10th frames after a reset. A new τ with the camera still
/// starts history afresh: the next frame is the frame alone at that τ, and refines again.
#[test]
fn history_completes_after_motion_and_restarts_with_new_settings() {
    let mut r = renderer(BackendChoice::Bvh, cornell_box());
    let s = settings(Method::Tri, 0.05, true);
    let start = r.scene().camera.clone();
    let moved = Camera { eye: start.eye + Vec3::X * 0.02, target: start.target + Vec3::X * 0.02, ..start.clone() };
    r.reset_history();
    r.render(&s).unwrap();
    r.set_camera(moved);
    r.render(&s).unwrap();
    let complete = MAX_FRAMES as usize;
    let still: Vec<_> = (0..complete).map(|_| r.render(&s).unwrap()).collect();
    let rays: Vec<u64> = still.iter().map(|f| f.stats.rays).collect();
    eprintln!("still frames after a move: rays {rays:?}");
    let (last, frozen) = (&still[complete - 2], &still[complete - 1]);
    assert!(last.history_frames.iter().all(|&n| n == MAX_FRAMES), "history incomplete after 8 still frames");
    assert!(frozen.hdr == last.hdr, "the 9th still frame moved from the complete history");
    let want = r.render(&level0_alone(Method::Tri, jitter(complete as u64 - 1, 0.5))).unwrap().stats.rays;
    assert_eq!(rays[complete - 1], want, "rays with complete history after a move");
    assert!(rays[complete - 2] > want * 2, "the 8th still frame refined nothing: {rays:?}");
    // A new τ on the same camera: afresh, unjittered, refining.
    let finer = settings(Method::Tri, 0.02, true);
    let first = r.render(&finer).unwrap();
    let alone = r.render(&settings(Method::Tri, 0.02, false)).unwrap();
    assert!(first.image == alone.image, "a new τ kept the frozen history");
    assert!(first.stats.rays > want * 2, "a new τ refined nothing: {} rays", first.stats.rays);
    assert_no_validation_messages(&r);
}

/// A denser finest pattern completes history with fewer frames (`complete_frames`): N-rooks 8
/// (8 samples a pixel) at the 5th still frame, where rgss takes 9. The 6th frame is the 5th's
/// image and traces level 0 alone (a quarter of a sample a pixel at S = 4, L = 4, against the
/// refined frames' several), and the 5th still refined.
#[test]
fn a_denser_finest_pattern_completes_history_sooner() {
    use trisample::render::temporal::complete_frames;
    use trisample::sampling::Finest;
    let mut r = renderer(BackendChoice::Bvh, cornell_box());
    let base = settings(Method::Quad, 0.05, true);
    let p = SamplingParams {
        ss: 4,
        levels: 4.into(),
        finest: Some(Finest::NRooks8),
        ..SamplingParams::from(&base.sampling)
    };
    let s = RenderSettings { sampling: p.settings().unwrap(), ..base };
    let complete = complete_frames(8) as usize;
    assert_eq!(complete, 5);
    r.reset_history();
    let frames: Vec<_> = (0..complete + 2).map(|_| r.render(&s).unwrap()).collect();
    let rays: Vec<u64> = frames.iter().map(|f| f.stats.rays).collect();
    eprintln!("N-rooks 8, still: rays {rays:?}");
    let (last, frozen) = (&frames[complete - 1], &frames[complete]);
    assert!(last.history_frames.iter().all(|&n| n == complete as u32), "history incomplete after {complete} frames");
    // Frozen at that count (the 9-frame rule would count on to 6 and 7).
    assert!(frames[complete + 1].history_frames.iter().all(|&n| n == complete as u32), "history went on counting");
    assert!(frozen.hdr == last.hdr, "frame {} moved from the complete history", complete + 1);
    // Rays count shadow rays too: level 0 alone is a sixteenth of the refined frame's samples
    // here (2.5 k rays against 41 k), an eighth leaves room for the jitter's different level 0.
    assert!(
        rays[complete] * 8 < rays[complete - 1] && rays[complete + 1] * 8 < rays[complete - 1],
        "frozen frames refined: {rays:?}"
    );
    assert!(
        rays[complete - 2] * 8 > rays[complete - 1] * 7,
        "the {complete}th frame refined less than the one before: {rays:?}"
    );
    assert_no_validation_messages(&r);
}
