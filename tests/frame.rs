//! The lean frame: memory that follows the screen (the documented `level_bytes`
//! formula, strips of the finest level that do not change the image), frames in flight that are
//! deterministic and really overlap (finishing one does not wait for the next), a trace list
//! longer than one indirect dispatch row of workgroups, and descriptor bindings that come from the
//! shaders.

mod common;

use common::*;
use trisample::gpu::{reflect_bindings, FRAMES_IN_FLIGHT};
use trisample::render::{BackendChoice, Readback, RenderSettings};
use trisample::sampling::{level_bytes, plan_frame, Coverage, Lattice, Method, SamplingParams, SamplingSettings};
use trisample::scene::cornell_box;

fn bits(hdr: &[[f32; 4]]) -> Vec<[u32; 4]> {
    hdr.iter().map(|p| p.map(f32::to_bits)).collect()
}

fn params(method: Method, ss: u32, levels: u32, threshold: f32) -> SamplingParams {
    // The lattice finest level, not the CLI's rotated grid: at τ = 0 these frames must equal
    // ssaa's grid sample for sample. Coverage off: the host twins checked here are the decision's.
    SamplingParams { method, ss, levels: levels.into(), threshold, ..SamplingParams::default() }.plain()
}

fn sampling(method: Method, ss: u32, levels: u32, threshold: f32) -> SamplingSettings {
    params(method, ss, levels, threshold).settings().unwrap()
}

/// The formula of sampling/memory.rs written out for one shape: screen W·H·20, levels above the
/// finest at 8 bytes a sample (three half floats), the finest level's strip, 8 bytes an 8×8 block for traced bits (levels ≥ 1)
/// and 16 for decision flags (levels < L − 1: the flags and the forced plane), a bit an 8×8 block of the finer level for the blocks the
/// flags reach, the trace list (4 bytes an entry, as many as the largest refinement) and its
/// 16-byte arguments.
#[test]
fn level_bytes_follow_the_documented_formula() {
    // 512², S = 2, L = 3: the finest level is 1024², each coarser one ⌊n/2⌋ + 1 rows and, tri,
    // ⌈n/2⌉ + 2 columns (levels.rs: it covers the finer level's extent); strips of one screen's
    // worth (1024 × 256).
    let plan = plan_frame(512, 512, &sampling(Method::Tri, 2, 3, 0.05)).unwrap();
    let dims: Vec<(u64, u64)> = plan.levels.iter().map(|l| (u64::from(l.width), u64::from(l.height))).collect();
    assert_eq!(dims, [(259, 257), (514, 513), (1024, 1024)]);
    assert_eq!(plan.strip_rows, 256);
    let blocks = |n: u64| n.div_ceil(8);
    let bit_bytes = |(w, h): (u64, u64)| (8 * blocks(w) * blocks(h)).max(16);
    let flag_bytes = |(w, h): (u64, u64)| 16 * blocks(w) * blocks(h);
    let map_bytes = |(w, h): (u64, u64)| (4 * (blocks(w) * blocks(h)).div_ceil(32)).max(16);
    let expect = 512 * 512 * 20
        + (259 * 257 + 514 * 513) * 8
        + 1024 * 256 * 8
        + bit_bytes(dims[1])
        + bit_bytes(dims[2])
        + flag_bytes(dims[0])
        + flag_bytes(dims[1])
        + map_bytes(dims[1])
        + map_bytes(dims[2])
        + 4 * (514 * 513)
        + 16; // the list: level 1 (514 × 513) is longer than a strip (1024 × 256)
    assert_eq!(level_bytes(&plan, 512, 512), expect);
    let classic = plan_frame(512, 512, &sampling(Method::Classic, 1, 1, 0.05)).unwrap();
    assert_eq!(level_bytes(&classic, 512, 512), 512 * 512 * 20, "classic holds the screen alone");
    // Memory follows the screen: at S = 2 the adaptive frame holds under 2.5× classic's, and
    // 3840×2160 at S = 4, L = 4 fits 1.5 GiB (it held 6.9 GiB when every level was RGBA32F
    // colour and hit data in full).
    assert!(expect * 10 <= 25 * 512 * 512 * 20, "{expect} bytes at S = 2");
    let uhd = plan_frame(3840, 2160, &sampling(Method::Tri, 4, 4, 0.05)).unwrap();
    let uhd_bytes = level_bytes(&uhd, 3840, 2160);
    eprintln!("level bytes: 512² S=2 L=3 tri {expect}, 3840x2160 S=4 L=4 tri {uhd_bytes}");
    assert!(uhd_bytes <= 3 << 29, "3840x2160 S=4 L=4: {uhd_bytes} bytes");
    // What the renderer allocates and reports is the formula (small frames, every shape).
    let mut r = renderer(BackendChoice::Bvh, cornell_box());
    for s in [
        sampling(Method::Classic, 1, 1, 0.05),
        sampling(Method::Ssaa, 2, 1, 0.05),
        sampling(Method::Rgss, 2, 1, 0.05),
        sampling(Method::Quad, 2, 3, 0.05),
        sampling(Method::Tri, 4, 4, 0.05),
        sampling(Method::Tri, 1, 2, 0.05),
    ] {
        let settings =
            RenderSettings { width: 40, height: 24, light_samples: 1, sampling: s.clone(), ..Default::default() };
        let f = r.render(&settings).unwrap();
        let plan = plan_frame(40, 24, &s).unwrap();
        assert_eq!(f.stats.level_bytes, level_bytes(&plan, 40, 24), "{s:?}");
    }
    assert_no_validation_messages(&r);
}

#[test]
fn strips_of_the_finest_level_do_not_change_the_image() {
    for backend in BACKENDS {
        let mut r = renderer(backend, cornell_box());
        for method in [Method::Ssaa, Method::Quad, Method::Tri, Method::Rgss] {
            let one = RenderSettings {
                width: 48,
                height: 40,
                sampling: SamplingSettings { strip_samples: u64::MAX, ..sampling(method, 2, 3, 0.05) },
                ..Default::default()
            };
            // One block row (8 finest rows, 4 screen rows) a strip: ten strips.
            let mut many = one.clone();
            many.sampling.strip_samples = 1;
            let (a, b) = (r.render(&one).unwrap(), r.render(&many).unwrap());
            assert_eq!(plan_frame(48, 40, &many.sampling).unwrap().strip_rows, 8);
            assert_eq!(bits(&a.hdr), bits(&b.hdr), "{backend:?} {method:?}: strips changed the image");
            assert_eq!(a.stats.rays, b.stats.rays, "{backend:?} {method:?}");
            assert!(b.stats.level_bytes < a.stats.level_bytes, "{backend:?} {method:?}: strips should save memory");
        }
        assert_no_validation_messages(&r);
    }
}

/// A frame's finest level keeps only its traced samples and the resolve computes the others
/// from the coarser level (support.glsl); a captured frame stores every sample, as the host twin
/// reads it. Both must give the same image bit for bit — every pattern, lattice and strip size,
/// τ from 0 (everything traced) to ∞ (nothing) — and the block maps the refinement skips by must
/// be what the flags reach (sampling/lattice.rs `block_footprint`).
#[test]
fn a_lazy_finest_level_resolves_to_the_stored_one() {
    for backend in BACKENDS {
        let mut r = renderer(backend, cornell_box());
        lazy_equals_stored(&mut r);
        assert_no_validation_messages(&r);
    }
}

fn lazy_equals_stored(r: &mut trisample::render::Renderer) {
    use trisample::sampling::bits::block_set;
    use trisample::sampling::lattice::{block_footprint, reach, support_table};
    use trisample::sampling::Finest;
    let mut checked_blocks = 0;
    for (method, finest, ss, levels) in [
        (Method::Tri, Finest::Lattice, 2, 3),
        (Method::Quad, Finest::Lattice, 2, 3),
        (Method::Quad, Finest::Rgss, 2, 3),
        (Method::Tri, Finest::Rgss, 2, 3),
        (Method::Quad, Finest::NRooks16, 4, 3),
        (Method::Tri, Finest::NRooks16, 4, 3),
        (Method::Quad, Finest::NRooks8, 4, 3),
        (Method::Tri, Finest::NRooks8, 4, 3),
        (Method::Tri, Finest::Lattice, 4, 2),
        (Method::Tri, Finest::Lattice, 8, 4),
    ] {
        for lattice in [Lattice::Nested, Lattice::Centred] {
            for threshold in [0.0, 0.05, f32::INFINITY] {
                for strip_samples in [u64::MAX, 1] {
                    let s = RenderSettings {
                        width: 44,
                        height: 28,
                        light_samples: 2,
                        sampling: SamplingParams {
                            finest: Some(finest),
                            lattice,
                            strip_samples,
                            ..params(method, ss, levels, threshold)
                        }
                        .settings()
                        .unwrap(),
                        ..Default::default()
                    };
                    let what = format!("{method:?} {finest:?} S={ss} {lattice:?} τ={threshold} strips {strip_samples}");
                    let lazy = r.render(&s).unwrap();
                    let (stored, capture) = r.render_captured(&s).unwrap();
                    assert_eq!(bits(&lazy.hdr), bits(&stored.hdr), "{what}: the lazy finest level differs");
                    assert_eq!(lazy.stats.rays, stored.stats.rays, "{what}");
                    for pair in capture.levels.windows(2) {
                        let (coarse, fine) = (&pair[0], &pair[1]);
                        let (flags, map) = (coarse.flags.as_ref().unwrap(), coarse.block_map.as_ref().unwrap());
                        let reach = reach(&support_table(&fine.level, &coarse.level));
                        for by in 0..fine.level.height.div_ceil(8) {
                            for bx in 0..fine.level.width.div_ceil(8) {
                                let p0 = (8 * bx as i32, 8 * by as i32);
                                let (lo, hi) = block_footprint(p0, reach, &coarse.level);
                                let w = coarse.level.width as i32;
                                let reached = (lo.1..=hi.1).any(|j| (lo.0..=hi.0).any(|i| flags[(j * w + i) as usize]));
                                assert_eq!(
                                    block_set(map, bx, by, fine.level.width),
                                    reached,
                                    "{what}: block ({bx}, {by})"
                                );
                                checked_blocks += usize::from(reached);
                            }
                        }
                    }
                }
            }
        }
    }
    assert!(checked_blocks > 0, "no block was reached by a flag");
    // Coverage's flags mark the block map too (cover.comp).
    let s = RenderSettings {
        width: 44,
        height: 28,
        light_samples: 2,
        sampling: SamplingParams { coverage: Some(Coverage::Thin), ..params(Method::Tri, 2, 3, 0.05) }
            .settings()
            .unwrap(),
        ..Default::default()
    };
    let (lazy, (stored, _)) = (r.render(&s).unwrap(), r.render_captured(&s).unwrap());
    assert_eq!(bits(&lazy.hdr), bits(&stored.hdr), "coverage: the lazy finest level differs");
}

#[test]
fn frames_in_flight_are_deterministic_and_validation_clean() {
    for backend in BACKENDS {
        let mut r = renderer(backend, cornell_box());
        let s =
            RenderSettings { width: 40, height: 32, sampling: sampling(Method::Tri, 2, 3, 0.05), ..Default::default() };
        let single = r.render(&s).unwrap();
        // Ten frames, two in flight, each reading its own image back; the reads of frame N happen
        // after frame N + 1 was submitted.
        let mut frames = Vec::new();
        for _ in 0..10 {
            if r.in_flight() >= FRAMES_IN_FLIGHT {
                frames.push(r.finish().unwrap());
            }
            r.submit(&s, Readback::ALL).unwrap();
        }
        while r.in_flight() > 0 {
            frames.push(r.finish().unwrap());
        }
        assert_eq!(frames.len(), 10);
        for (n, f) in frames.iter().enumerate() {
            assert_eq!(f.image.as_ref().unwrap(), &single.image, "{backend:?}: frame {n} of the loop");
            assert_eq!(bits(f.hdr.as_ref().unwrap()), bits(&single.hdr), "{backend:?}: frame {n} radiance");
            assert_eq!(f.stats.rays, single.stats.rays, "{backend:?}: frame {n} rays");
        }
        // A third submission is refused rather than overwriting a frame in flight.
        r.submit(&s, Readback::NONE).unwrap();
        r.submit(&s, Readback::NONE).unwrap();
        let err = r.submit(&s, Readback::NONE).unwrap_err().to_string();
        assert!(err.contains("in flight"), "{err}");
        // A frame of another shape finishes the frames before it, whose results stay readable.
        let other = RenderSettings { width: 24, ..s.clone() };
        let e = r.render(&other).err().expect("render with frames in flight").to_string();
        assert!(e.contains("in flight"), "render with frames in flight: {e}");
        while r.in_flight() > 0 {
            r.finish().unwrap();
        }
        r.render(&other).unwrap();
        assert_no_validation_messages(&r);
    }
}

/// Finishing frame N does not wait for frame N + 1: reading a frame's timestamps waited for the
/// whole queue on lavapipe (its `vkGetQueryPoolResults`), so with two in flight the host saw each
/// frame one frame late. Frame N + 1 is held back on the GPU by a host gate, so it has not run
/// when `finish` returns frame N, however fast the device, unless `finish` waited for it, which
/// means waiting for the gate: a watchdog opens it after 20 s, so that failure ends as a failed
/// assertion (frame N + 1 no longer running), not a hang.
#[test]
fn finishing_a_frame_does_not_wait_for_the_next() {
    let mut r = renderer(BackendChoice::Bvh, cornell_box());
    let s = RenderSettings { width: 64, height: 64, ..Default::default() };
    r.render(&s).unwrap();
    let gate = r.gpu().create_host_gate("test.next_frame_gate").unwrap();
    let (done, wait) = std::sync::mpsc::channel::<()>();
    let watchdog = {
        let gate = gate.clone();
        std::thread::spawn(move || {
            if wait.recv_timeout(std::time::Duration::from_secs(20)).is_err() {
                gate.open().unwrap();
            }
        })
    };
    r.submit(&s, Readback::NONE).unwrap();
    r.submit_gated(&s, Readback::NONE, &gate).unwrap();
    let first = r.finish().unwrap();
    assert!(first.stats.gpu_ms() > 0.0, "the first frame's timestamps were read");
    assert_eq!(r.running().unwrap(), 1, "finish waited for the frame after the one it returned");
    done.send(()).unwrap();
    watchdog.join().unwrap();
    gate.open().unwrap();
    let second = r.finish().unwrap();
    assert_eq!(second.stats.rays, first.stats.rays);
    assert_eq!(r.running().unwrap(), 0);
    assert_no_validation_messages(&r);
}

/// More than 65535 workgroups of 64 (4,194,240 samples) in one trace list: the indirect dispatch
/// goes 2D instead of past maxComputeWorkGroupCount[0], and the level still equals full sampling.
#[test]
fn a_refined_level_beyond_one_row_of_workgroups_equals_full_sampling() {
    let mut r = renderer(BackendChoice::RayQuery, cornell_box());
    // Primary rays only (no light samples, diffuse box: no bounces) keep 2·4.8M rays quick.
    let base = RenderSettings { width: 1100, height: 1100, light_samples: 0, bounces: 0, ..Default::default() };
    let adaptive = RenderSettings {
        sampling: SamplingParams {
            lattice: Lattice::Centred,
            strip_samples: u64::MAX,
            ..params(Method::Quad, 2, 2, 0.0)
        }
        .settings()
        .unwrap(),
        ..base.clone()
    };
    let full = RenderSettings { sampling: sampling(Method::Ssaa, 2, 1, 0.0), ..base };
    let a = r.render(&adaptive).unwrap();
    let finest = a.stats.levels.last().unwrap();
    assert_eq!(finest.samples, 2200 * 2200);
    assert!(finest.traced > 65535 * 64, "the list must be longer than one row of workgroups: {}", finest.traced);
    assert_eq!(finest.traced, finest.samples, "centred τ = 0 traces every finest sample");
    let f = r.render(&full).unwrap();
    assert_eq!(bits(&a.hdr), bits(&f.hdr), "τ = 0 past 65535 workgroups is not full sampling");
    assert_no_validation_messages(&r);
}

/// The shaders declare their bindings; the host binds by those names. The reflection reads the
/// names, numbers and kinds a real shader has, and a set that misses or adds a name is refused.
#[test]
fn descriptor_bindings_come_from_the_shaders() {
    let refine = reflect_bindings(trisample::shaders::REFINE).unwrap();
    let names: Vec<(&str, u32)> = refine.iter().map(|b| (b.name.as_str(), b.binding)).collect();
    assert_eq!(
        names,
        [
            ("coarse_color", 0),
            ("fine_color", 1),
            ("Flags", 2),
            ("Traced", 3),
            ("List", 4),
            ("Args", 5),
            ("SupportTable", 6),
            ("coarse_geo", 7),
            ("fine_geo", 8),
            ("BlockBits", 9),
            ("coarse_prefiltered", 10),
            ("fine_prefiltered", 11)
        ]
    );
    let trace = reflect_bindings(trisample::shaders::level_trace(trisample::shaders::Backend::Bvh)).unwrap();
    for name in ["FrameBlock", "Triangles", "textures", "BvhNodes", "BvhTris", "List", "CounterBlock", "screen_display"]
    {
        assert!(trace.iter().any(|b| b.name == name), "level_trace.bvh lacks {name}: {trace:?}");
    }
    let textures = trace.iter().find(|b| b.name == "textures").unwrap();
    assert_eq!(textures.count, trisample::gpu::SAMPLED_ARRAY_LEN);
    let rq = reflect_bindings(trisample::shaders::level_trace(trisample::shaders::Backend::RayQuery)).unwrap();
    assert!(rq.iter().any(|b| b.name == "tlas") && !rq.iter().any(|b| b.name == "BvhNodes"));
    assert!(reflect_bindings(&[0u8; 20]).is_err(), "not SPIR-V");
    assert!(r_decide_with(&["coarse_color", "Flags"]).contains("'Decisions' of pipeline 'decide' not given"));
    assert!(r_decide_with(&["coarse_color", "Flags", "Decisions", "Extra"]).contains("has no binding 'Extra'"));
}

/// Tries to make a decide set that binds exactly `names` (all to one buffer or image).
fn r_decide_with(names: &[&str]) -> String {
    use trisample::gpu::{
        Binding, BufferDesc, BufferUsage, ComputePipelineDesc, Format, ImageDesc, ImageUsage, MemoryLocation,
    };
    let r = renderer(BackendChoice::Bvh, cornell_box());
    let gpu = r.gpu();
    let buffer =
        gpu.create_buffer(&BufferDesc::new("t.buffer", 64, BufferUsage::STORAGE, MemoryLocation::GpuOnly)).unwrap();
    let image = gpu
        .create_image(&ImageDesc {
            name: "t.image",
            width: 4,
            height: 4,
            format: Format::R32Uint,
            usage: ImageUsage::STORAGE,
            mip_levels: 1,
        })
        .unwrap();
    let bindings: Vec<(&str, Binding)> = names
        .iter()
        .map(|&n| (n, if n == "coarse_color" { Binding::Image(&image) } else { Binding::Storage(&buffer) }))
        .collect();
    let pipeline = gpu
        .create_compute_pipeline(&ComputePipelineDesc {
            name: "decide",
            spirv: trisample::shaders::DECIDE,
            push_constant_size: std::mem::size_of::<trisample::layout::DecidePush>() as u32,
            specialization: &[],
        })
        .unwrap();
    let err = gpu.create_descriptor_set("t", &pipeline, &bindings).err().expect("refused");
    format!("{err:#}")
}
