//! The compute-shader BVH traversal against its CPU twin: the first hit of every primary ray of a
//! frame (distance per pixel, from the level's hit texture) on the GPU equals what
//! `accel::bvh::WideBvh::intersect` (the 4-wide tree the shader traverses) finds on the host for
//! the same ray, and both equal brute force; so do the traversal counts.

mod common;

use common::*;
use glam::Vec3;
use trisample::accel::bvh::Traverse;
use trisample::accel::{bvh, watertight};
use trisample::render::{BackendChoice, RenderSettings, Renderer};
use trisample::scene::{cornell_box, heavy_scene, Scene, WorldGeometry};

/// The camera ray through a screen position, as camera.glsl builds it (camera-relative).
fn camera_ray(scene: &Scene, geo: &WorldGeometry, w: u32, h: u32, x: f32, y: f32) -> (Vec3, Vec3) {
    let c = &scene.camera;
    let forward = (c.target - c.eye).normalize();
    let right = forward.cross(c.up).normalize();
    let up = right.cross(forward);
    let tan_half = (c.fov_y_deg.to_radians() * 0.5).tan();
    let aspect = w as f32 / h as f32;
    let ndc = (2.0 * x / w as f32 - 1.0, 1.0 - 2.0 * y / h as f32);
    let dir = forward + ndc.0 * (right * tan_half * aspect) + ndc.1 * (up * tan_half);
    (geo.to_local(c.eye), dir)
}

fn check(scene: Scene, w: u32, h: u32) {
    let geo = WorldGeometry::from_scene(&scene);
    let tree = bvh::build(&geo.triangles).wide();
    let mut r = renderer(BackendChoice::Bvh, scene.clone());
    let s = RenderSettings { width: w, height: h, light_samples: 0, ..RenderSettings::default() };
    let (_, cap) = r.render_captured(&s).unwrap();
    let hits = &cap.levels[0].hit;
    let (mut misses, mut compared) = (0, 0);
    for y in 0..h {
        for x in 0..w {
            let (o, d) = camera_ray(&scene, &geo, w, h, x as f32 + 0.5, y as f32 + 0.5);
            let gpu = hits[(y * w + x) as usize][0];
            let cpu = tree.intersect(&geo.triangles, o, d, 1e30);
            let brute = watertight::brute_force(&geo.triangles, o, d, 1e30);
            assert_eq!(cpu.map(|h| h.triangle), brute.map(|h| h.triangle), "CPU BVH vs brute force at ({x},{y})");
            match cpu {
                None => {
                    assert_eq!(gpu, -1.0, "({x},{y}): GPU hit at {gpu}, CPU missed");
                    misses += 1;
                }
                Some(hit) => {
                    let depth = hit.t * d.length();
                    // Same traversal and test in f32 on both sides; the host builds the ray from
                    // the same formula but with its own rounding of the camera basis: 1e-4 rel.
                    assert!((gpu - depth).abs() <= 1e-4 * depth, "({x},{y}): GPU depth {gpu}, CPU {depth}");
                    compared += 1;
                }
            }
        }
    }
    assert!(compared > (w * h / 2) as usize, "only {compared} hits ({misses} misses)");
    assert_no_validation_messages(&r);
}

#[test]
fn gpu_bvh_first_hits_match_the_cpu_twin_on_the_cornell_box() {
    check(cornell_box(), 40, 40);
}

#[test]
fn gpu_bvh_first_hits_match_the_cpu_twin_on_a_heavy_scene() {
    check(heavy_scene(20_000), 32, 32);
}

/// The shader's traversal counts (COUNT_TRAVERSAL) against the CPU twin's, over the primary rays
/// of a frame with no shadow or secondary rays, and the SAH cost the renderer reports against
/// the tree's.
fn check_counts(scene: Scene, w: u32, h: u32) {
    let geo = WorldGeometry::from_scene(&scene);
    let binary = bvh::build(&geo.triangles);
    let tree = binary.wide();
    let desc = trisample::gpu::GpuDesc { validate: true, ..Default::default() };
    let mut r = Checked(Renderer::counting_traversal(&desc, BackendChoice::Bvh, scene.clone()).unwrap());
    assert_eq!(r.accel_stats.sah_cost, Some(binary.sah_cost()));
    assert_eq!(r.accel_stats.wide_sah_cost, Some(tree.sah_cost()));
    let s = RenderSettings { width: w, height: h, light_samples: 0, bounces: 0, ..RenderSettings::default() };
    let f = r.render(&s).unwrap();
    assert_eq!(f.stats.rays, u64::from(w * h), "primary rays only");
    let gpu = f.stats.traversal.expect("a counting renderer on the BVH reports its traversal");
    let mut cpu = bvh::Visits::default();
    for y in 0..h {
        for x in 0..w {
            let (o, d) = camera_ray(&scene, &geo, w, h, x as f32 + 0.5, y as f32 + 0.5);
            tree.intersect_counting(&geo.triangles, o, d, 1e30, &mut cpu);
        }
    }
    // The same traversal on both sides, but the host's camera basis rounds differently (see
    // `check`), so a ray grazing a box edge may enter it on one side only: a handful of visits
    // in thousands. 0.5 % of the total is far above that and far below any real difference (a
    // traversal that skipped ordering or culling would visit 20 % more or more). Measured: equal
    // to the visit on both scenes.
    let close = |g: u64, c: u64| (g as f64 - c as f64).abs() <= 0.005 * c as f64;
    assert!(close(gpu.node_visits, cpu.nodes), "node visits: GPU {}, CPU {}", gpu.node_visits, cpu.nodes);
    assert!(
        close(gpu.triangle_tests, cpu.triangles),
        "triangle tests: GPU {}, CPU {}",
        gpu.triangle_tests,
        cpu.triangles
    );
    assert!(cpu.nodes >= u64::from(w * h), "at least the root per ray");
    // The timed renderer does not count.
    let mut plain = renderer(BackendChoice::Bvh, scene);
    assert_eq!(plain.render(&s).unwrap().stats.traversal, None);
}

#[test]
fn gpu_traversal_counts_match_the_cpu_twin() {
    check_counts(cornell_box(), 40, 40);
    check_counts(heavy_scene(20_000), 32, 32);
}
