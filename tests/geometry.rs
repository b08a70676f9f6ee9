//! Geometry-aware decisions (`--metric geometry|both`): the GPU decision pass against
//! its host twin (oracles/geometry.rs) and against the definition on hand-made hits, the hits
//! refinement hands down to interpolated coarse samples, and a silhouette only geometry can see.

mod common;

use common::*;
use glam::{Mat4, Vec3};
use trisample::oracles::geometry;
use trisample::oracles::{
    decide,
    refine::{self, Fate},
};
use trisample::render::{DecideInput, RenderSettings};
use trisample::sampling::geometry::{PackedGeo, MISS};
use trisample::sampling::lattice::support;
use trisample::sampling::{plan_levels, Lattice, Method, Metric, Rule};
use trisample::scene::{cornell_box, Camera, Instance, Material, Mesh, Scene};

/// A unit normal packed as the trace pass packs it (octahedral, snorm8) with inverse distance w.
fn pack(object: u32, n: Vec3, w: f32) -> PackedGeo {
    let n = n.normalize();
    let l1 = n.x.abs() + n.y.abs() + n.z.abs();
    let (mut x, mut y) = (n.x / l1, n.y / l1);
    if n.z < 0.0 {
        let sign = |v: f32| if v >= 0.0 { 1.0 } else { -1.0 };
        (x, y) = ((1.0 - y.abs()) * sign(x), (1.0 - x.abs()) * sign(y));
    }
    let snorm = |v: f32| ((v.clamp(-1.0, 1.0) * 127.0).round() as i8 as u8) as u32;
    [object, snorm(x) | (snorm(y) << 8) | (u32::from(half::f16::from_f32(w).to_bits()) << 16)]
}

fn tilted(deg: f32) -> Vec3 {
    Vec3::new(deg.to_radians().sin(), 0.0, deg.to_radians().cos())
}

/// A 24×8 level of hand-made hits: a plane seen at an angle (inverse distance linear in x and y)
/// with, column by column: a normal 20° off (no edge) and 30° off (edge), an inverse-distance
/// step of 1 % (none) and 5 % (edge), another object, and a miss.
fn hand_made(i: u32, j: u32) -> PackedGeo {
    let w = 0.5 + 0.01 * i as f32 + 0.004 * j as f32;
    match i {
        4 => pack(7, tilted(20.0), w),
        8 => pack(7, tilted(30.0), w),
        12 => pack(7, Vec3::Z, w * 1.01),
        16 => pack(7, Vec3::Z, w * 1.05),
        19 => pack(8, Vec3::Z, w),
        22 => [MISS, 0],
        _ => pack(7, Vec3::Z, w),
    }
}

#[test]
fn gpu_geometric_edges_follow_their_definition_and_the_host_twin() {
    let r = renderer(trisample::render::BackendChoice::Bvh, cornell_box());
    let (w, h) = (24u32, 8u32);
    let geo: Vec<PackedGeo> = (0..h).flat_map(|j| (0..w).map(move |i| hand_made(i, j))).collect();
    // One flat colour: colour contrast is 0 everywhere, only geometry can flag.
    let colors = vec![[0.5, 0.5, 0.5, 1.0]; (w * h) as usize];
    for tri in [false, true] {
        let level = plan_levels(w, h, 1, 1, tri, Lattice::Centred).unwrap()[0];
        for metric in [Metric::Colour, Metric::Geometry, Metric::Both] {
            let input = DecideInput { tri, width: w, height: h, colors: &colors, geo: Some(&geo), metric };
            let gpu = r.gpu_decide(&input, 0.5).unwrap();
            let twin = decide::decide_with(&level, &colors, Some(&geo), metric, 0.5);
            // Integer and correctly rounded arithmetic on both sides: exactly equal.
            assert_eq!(gpu, twin, "tri={tri} {metric:?}");
            // Which columns are flagged in a middle row: each marked column and its neighbours on
            // the row (tri's diagonal pairs reach one column either side too).
            let flagged: Vec<u32> = (0..w).filter(|&i| gpu[(3 * w + i) as usize].1).collect();
            let expect: Vec<u32> = match metric {
                Metric::Colour => vec![],
                _ => [7, 8, 9, 15, 16, 17, 18, 19, 20, 21, 22, 23].into(),
            };
            assert_eq!(flagged, expect, "tri={tri} {metric:?}: flagged columns of row 3");
            for (k, &(d, _)) in gpu.iter().enumerate() {
                assert!(d == 0.0 || d == 1.0, "tri={tri} {metric:?} sample {k}: contrast {d} on a flat colour");
            }
        }
    }
    assert_no_validation_messages(&r);
}

/// A grey emissive card in front of a grey emissive wall of the very same radiance: no colour
/// edge anywhere, a depth and object edge around the card.
fn card_scene() -> Scene {
    let mut grey = Material::diffuse("grey", Vec3::ZERO);
    grey.emittance = Vec3::splat(0.5);
    let square = |name: &str, half: f32| Mesh {
        uvs: Vec::new(),
        name: name.into(),
        positions: vec![
            Vec3::new(-half, -half, 0.0),
            Vec3::new(half, -half, 0.0),
            Vec3::new(half, half, 0.0),
            Vec3::new(-half, half, 0.0),
        ],
        normals: vec![Vec3::Z; 4],
        indices: vec![[0, 1, 2], [0, 2, 3]],
        material: 0,
        ..Default::default()
    };
    Scene {
        textures: Vec::new(),
        name: "card".into(),
        meshes: vec![square("wall", 4.0), square("card", 0.5)],
        instances: vec![
            Instance { mesh: 0, transform: Mat4::IDENTITY },
            Instance { mesh: 1, transform: Mat4::from_translation(Vec3::new(0.1, 0.0, 1.0)) },
        ],
        materials: vec![grey],
        camera: Camera { eye: Vec3::new(0.0, 0.0, 3.0), target: Vec3::ZERO, up: Vec3::Y, fov_y_deg: 50.0 },
        background: Vec3::ZERO,
        punctual_lights: Vec::new(),
        sky: None,
    }
}

fn settings(method: Method, metric: Metric, lattice: Lattice, threshold: f32) -> RenderSettings {
    RenderSettings {
        width: 48,
        height: 40,
        light_samples: 0,
        // Coverage off: the fates checked here follow the decision alone.
        sampling: decided_sampling(method, metric, lattice, threshold),
        ..RenderSettings::default()
    }
}

#[test]
fn geometry_sees_a_silhouette_that_colour_cannot() {
    for backend in BACKENDS {
        let mut r = renderer(backend, card_scene());
        for method in [Method::Quad, Method::Tri] {
            let colour = r.render(&settings(method, Metric::Colour, Lattice::Nested, 0.01)).unwrap();
            let finest = |f: &trisample::render::Frame| f.stats.levels[2].traced;
            assert_eq!(finest(&colour), 0, "{backend:?} {method:?}: colour refined a flat image");
            for metric in [Metric::Geometry, Metric::Both] {
                let geo = r.render(&settings(method, metric, Lattice::Nested, 0.01)).unwrap();
                // The card's outline at 48×40 is ~60 screen pixels long: its finest samples and
                // their neighbours are traced, and far fewer than the whole level.
                let traced = finest(&geo);
                let all = geo.stats.levels[2].samples;
                assert!(traced >= 100 && traced * 4 < all, "{backend:?} {method:?} {metric:?}: {traced} of {all}");
                // Nothing to see in colour, so the image is the same either way.
                assert_eq!(geo.image, colour.image, "{backend:?} {method:?} {metric:?}");
            }
            // τ = inf still traces nothing past level 0.
            let none = r.render(&settings(method, Metric::Both, Lattice::Nested, f32::INFINITY)).unwrap();
            assert!(none.stats.levels[1..].iter().all(|l| l.traced == 0), "{backend:?} {method:?}");
        }
        assert_no_validation_messages(&r);
    }
}

/// 1 f16 ulp around v (the GPU may round the interpolated inverse distance either way).
fn close_f16(gpu: f32, host: f32) -> bool {
    let h = half::f16::from_f32(host);
    let ulp = half::f16::from_bits(h.to_bits() + 1).to_f32() - h.to_f32();
    (gpu - host).abs() <= ulp
}

#[test]
fn gpu_decisions_and_handed_down_hits_match_the_host_twin() {
    for backend in BACKENDS {
        let mut r = renderer(backend, cornell_box());
        for method in [Method::Quad, Method::Tri] {
            for lattice in [Lattice::Centred, Lattice::Nested] {
                for metric in [Metric::Geometry, Metric::Both] {
                    let s = settings(method, metric, lattice, 0.05);
                    let (_, cap) = r.render_captured(&s).unwrap();
                    let what = format!("{backend:?} {method:?} {lattice:?} {metric:?}");
                    for l in 0..2 {
                        let lc = &cap.levels[l];
                        let geo = lc.geo.as_ref().expect("a decided level keeps its hits");
                        let gpu = lc.decision.as_ref().expect("decided");
                        let twin = decide::decide_with(&lc.level, &lc.color, Some(geo), metric, 0.05);
                        for (k, (g, t)) in gpu.iter().zip(&twin).enumerate() {
                            // Colour contrast: the GPU's tone curve may round 1e-5 away; geometry
                            // is exact, so a flag may differ only where colour sits at τ.
                            assert!((g.0 - t.0).abs() <= 1e-5, "{what} level {l} sample {k}: {g:?} {t:?}");
                            if (t.0 - 0.05).abs() > 1e-5 {
                                assert_eq!(g.1, t.1, "{what} level {l} sample {k}");
                            }
                        }
                        // The forced plane (flags no colour contrast set, which the straddle rule
                        // follows) is the geometric edges, exactly: coverage is off, nothing is
                        // textured and no history is kept.
                        let forced = lc.forced.as_ref().expect("a decided level's forced bits");
                        let (w, h) = (lc.level.width as i32, lc.level.height as i32);
                        let edges: Vec<bool> = (0..h)
                            .flat_map(|j| (0..w).map(move |i| (i, j)))
                            .map(|(i, j)| geometry::has_geometric_edge(&lc.level, geo, i, j))
                            .collect();
                        assert_eq!(forced, &edges, "{what} level {l}: forced plane");
                        assert!(edges.iter().any(|&e| e), "{what} level {l}: no geometric edge");
                    }
                    assert!(cap.levels[2].geo.is_none(), "{what}: the finest level keeps no hits");
                    // Level 1's samples that were not traced took their hits from level 0.
                    let (coarse, fine) = (&cap.levels[0], &cap.levels[1]);
                    let (cgeo, fgeo) = (coarse.geo.as_ref().unwrap(), fine.geo.as_ref().unwrap());
                    let flags: Vec<bool> = coarse.decision.as_ref().unwrap().iter().map(|d| d.1).collect();
                    let fates = refine::refine(&fine.level, &coarse.level, &flags, Rule::Support, lattice);
                    let mut handed = 0;
                    for j in 0..fine.level.height as i32 {
                        for i in 0..fine.level.width as i32 {
                            let k = (j as u32 * fine.level.width + i as u32) as usize;
                            let g = fgeo[k];
                            match fates[k] {
                                Fate::Traced => continue,
                                Fate::Reused => {
                                    let c = trisample::sampling::lattice::coincident(&fine.level, &coarse.level, i, j)
                                        .unwrap();
                                    assert_eq!(g, cgeo[(c.1 as u32 * coarse.level.width + c.0 as u32) as usize]);
                                }
                                Fate::Interpolated => {
                                    let sup = support(&fine.level, &coarse.level, i, j);
                                    let (parent, w) = geometry::interpolated_geo(&sup, &coarse.level, cgeo);
                                    assert_eq!(g[0], parent[0], "{what} ({i},{j}): object");
                                    assert_eq!(g[1] & 0xffff, parent[1] & 0xffff, "{what} ({i},{j}): normal");
                                    let gw = geometry::inv_distance(g);
                                    match w {
                                        Some(w) => assert!(close_f16(gw, w), "{what} ({i},{j}): 1/d {gw} vs {w}"),
                                        None => assert_eq!(g, parent, "{what} ({i},{j})"),
                                    }
                                }
                            }
                            handed += 1;
                        }
                    }
                    assert!(handed > 0, "{what}: every sample of level 1 was traced");
                }
            }
        }
        assert_no_validation_messages(&r);
    }
}

#[test]
fn geometry_hits_count_in_level_bytes() {
    let mut r = renderer(trisample::render::BackendChoice::Bvh, cornell_box());
    let colour = r.render(&settings(Method::Tri, Metric::Colour, Lattice::Nested, 0.05)).unwrap();
    let geo = r.render(&settings(Method::Tri, Metric::Both, Lattice::Nested, 0.05)).unwrap();
    let plan =
        trisample::sampling::plan_frame(48, 40, &settings(Method::Tri, Metric::Both, Lattice::Nested, 0.05).sampling)
            .unwrap();
    let hits: u64 = plan.levels[..2].iter().map(|l| l.samples() * 8).sum();
    assert_eq!(geo.stats.level_bytes, colour.stats.level_bytes + hits);
}
