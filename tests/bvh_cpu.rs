//! The CPU BVH against the brute-force watertight reference: random scenes, shared edges and
//! vertices, degenerate input, and the structural invariants the GPU traversal relies on.

use std::time::{Duration, Instant};

use glam::Vec3;
use trisample::accel::bvh::{self, Bvh, Hit, Traverse, WideBvh, MAX_DEPTH, MAX_LEAF, MAX_LEAF_COINCIDENT};
use trisample::accel::watertight;
use trisample::layout;

/// SplitMix64: small, seeded, good enough for test geometry.
struct Rng(u64);

impl Rng {
    fn next(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }

    /// Uniform in [0, 1).
    fn unit(&mut self) -> f32 {
        (self.next() >> 40) as f32 / (1u64 << 24) as f32
    }

    fn range(&mut self, lo: f32, hi: f32) -> f32 {
        lo + (hi - lo) * self.unit()
    }

    fn below(&mut self, n: usize) -> usize {
        (self.next() % n as u64) as usize
    }

    fn vec(&mut self, lo: f32, hi: f32) -> Vec3 {
        Vec3::new(self.range(lo, hi), self.range(lo, hi), self.range(lo, hi))
    }
}

struct Ray {
    origin: Vec3,
    dir: Vec3,
    tmax: f32,
}

fn random_triangles(rng: &mut Rng, n: usize, extent: f32, size: f32) -> Vec<[Vec3; 3]> {
    (0..n)
        .map(|_| {
            let c = rng.vec(-extent, extent);
            let s = rng.range(0.05, 1.0) * size;
            [c + rng.vec(-s, s), c + rng.vec(-s, s), c + rng.vec(-s, s)]
        })
        .collect()
}

/// Rays from a shell around the scene towards random points in it; some with zeroed direction
/// components (the slab test's flat-axis path), some with a finite tmax.
fn random_rays(rng: &mut Rng, n: usize, extent: f32) -> Vec<Ray> {
    (0..n)
        .map(|i| {
            let origin = rng.vec(-1.5 * extent, 1.5 * extent);
            let mut dir = rng.vec(-extent, extent) - origin;
            if i % 5 == 0 {
                dir[rng.below(3)] = 0.0;
            }
            if i % 17 == 0 {
                let keep = rng.below(3);
                dir = Vec3::ZERO.with_element(keep, if i % 2 == 0 { 1.0 } else { -1.0 });
            }
            let tmax = if i % 3 == 0 { rng.range(0.1, 2.0) } else { f32::INFINITY };
            Ray { origin, dir, tmax }
        })
        .collect()
}

trait WithElement {
    fn with_element(self, i: usize, v: f32) -> Self;
}

impl WithElement for Vec3 {
    fn with_element(mut self, i: usize, v: f32) -> Self {
        self[i] = v;
        self
    }
}

fn same_hit(a: Option<Hit>, b: Option<Hit>) -> bool {
    match (a, b) {
        (None, None) => true,
        (Some(a), Some(b)) => a.triangle == b.triangle && (a.t - b.t).abs() <= 1e-5 * a.t.abs(),
        _ => false,
    }
}

/// Checks BVH == brute force and occluded == intersect for every ray, on the binary tree and on
/// its 4-wide collapse (the tree the shader traverses); returns the hit count.
fn check_rays(bvh: &Bvh, tris: &[[Vec3; 3]], rays: &[Ray]) -> usize {
    let wide = bvh.wide();
    check_wide(&wide, bvh, tris);
    let mut hits = 0;
    for (i, r) in rays.iter().enumerate() {
        let reference = watertight::brute_force(tris, r.origin, r.dir, r.tmax);
        let got = bvh.intersect(tris, r.origin, r.dir, r.tmax);
        assert!(
            same_hit(got, reference),
            "ray {i} ({}, {}, {}): bvh {got:?} != brute force {reference:?}",
            r.origin,
            r.dir,
            r.tmax
        );
        let occluded = bvh.occluded(tris, r.origin, r.dir, r.tmax);
        assert_eq!(occluded, got.is_some(), "ray {i}: occluded disagrees");
        let wide_hit = wide.intersect(tris, r.origin, r.dir, r.tmax);
        assert!(same_hit(wide_hit, reference), "ray {i}: wide {wide_hit:?} != brute force {reference:?}");
        assert_eq!(wide.occluded(tris, r.origin, r.dir, r.tmax), got.is_some(), "ray {i}: wide occluded disagrees");
        hits += usize::from(got.is_some());
    }
    hits
}

/// The wide tree's shape: the binary tree's triangle order, every triangle in exactly one leaf,
/// and a depth within what the traversal stack was sized for.
fn check_wide(wide: &WideBvh, bvh: &Bvh, tris: &[[Vec3; 3]]) {
    assert_eq!(wide.order, bvh.order);
    let mut seen = vec![0u32; tris.len()];
    for n in &wide.nodes {
        for &w in n.child.iter().filter(|&&w| w != layout::BVH_WIDE_EMPTY && w & layout::BVH_WIDE_LEAF != 0) {
            let first = (w & layout::BVH_WIDE_FIRST_MASK) as usize;
            let count = ((w >> layout::BVH_WIDE_COUNT_SHIFT) & 15) as usize + 1;
            for k in first..first + count {
                seen[wide.order[k] as usize] += 1;
            }
        }
    }
    assert!(seen.iter().all(|&c| c == 1), "a triangle in no leaf or in two");
    // Wide interior nodes stand at binary depths 1, 3, 5, ...: at most MAX_DEPTH / 2 on a path.
    assert!(wide.depth() <= MAX_DEPTH / 2, "wide depth {} for binary {}", wide.depth(), bvh.depth());
}

fn node_box(n: &bvh::BvhNode) -> (Vec3, Vec3) {
    (Vec3::from(n.bmin), Vec3::from(n.bmax))
}

fn inside(p: (Vec3, Vec3), outer: (Vec3, Vec3)) -> bool {
    p.0.cmpge(outer.0).all() && p.1.cmple(outer.1).all()
}

/// The structure the GLSL relies on: left child next, right child later, boxes nested, leaves
/// tiling BVH order exactly once, leaf sizes and depth capped, `order` a permutation.
fn check_invariants(bvh: &Bvh, tris: &[[Vec3; 3]]) {
    let mut seen = bvh.order.clone();
    seen.sort_unstable();
    assert!(
        seen.iter().enumerate().all(|(k, &i)| i == k as u32) && seen.len() == tris.len(),
        "order is not a permutation of the triangles"
    );
    assert!(bvh.depth() <= MAX_DEPTH, "depth {}", bvh.depth());
    if tris.is_empty() {
        assert!(bvh.is_empty());
        return;
    }
    let mut covered = vec![0u8; tris.len()];
    let mut visited = 0;
    let mut stack = vec![0usize];
    while let Some(i) = stack.pop() {
        visited += 1;
        let n = &bvh.nodes[i];
        let b = node_box(n);
        if n.count == 0 {
            let (l, r) = (i + 1, n.left_or_first as usize);
            assert!(r > l && r < bvh.nodes.len(), "node {i}: bad right child {r}");
            for c in [l, r] {
                assert!(inside(node_box(&bvh.nodes[c]), b), "node {i}: child {c} sticks out");
            }
            stack.extend([l, r]);
            continue;
        }
        let count = n.count as usize;
        assert!(count <= MAX_LEAF_COINCIDENT, "node {i}: leaf of {count}");
        let range = n.left_or_first as usize..n.left_or_first as usize + count;
        let leaf: Vec<[Vec3; 3]> = range.clone().map(|k| tris[bvh.order[k] as usize]).collect();
        for k in range {
            covered[k] += 1;
        }
        let centroids: Vec<Vec3> = leaf
            .iter()
            .map(|t| {
                assert!(t.iter().all(|p| inside((*p, *p), b)), "node {i}: triangle outside");
                (t[0].min(t[1]).min(t[2]) + t[0].max(t[1]).max(t[2])) * 0.5
            })
            .collect();
        if count > MAX_LEAF {
            assert!(centroids.iter().all(|c| *c == centroids[0]), "node {i}: leaf of {count} with distinct centroids");
        }
    }
    assert_eq!(visited, bvh.nodes.len(), "unreachable nodes");
    assert!(covered.iter().all(|&c| c == 1), "BVH order not tiled once");
}

#[test]
fn random_scene_matches_brute_force() {
    let mut rng = Rng(1);
    let tris = random_triangles(&mut rng, 3000, 10.0, 1.5);
    let bvh = bvh::build(&tris);
    check_invariants(&bvh, &tris);
    let rays = random_rays(&mut rng, 3000, 10.0);
    let hits = check_rays(&bvh, &tris, &rays);
    assert!(hits > 500, "too few hits ({hits}) to mean anything");
}

/// A planar N x N grid on [0, N]^2 at z = 0; interior vertices jittered, boundary straight, so
/// the triangles tile the square exactly. Returns the triangles and the shared vertices' grid.
fn planar_grid(rng: &mut Rng, n: usize) -> (Vec<[Vec3; 3]>, Vec<Vec<Vec3>>) {
    let v: Vec<Vec<Vec3>> = (0..=n)
        .map(|i| {
            (0..=n)
                .map(|j| {
                    let interior = i > 0 && i < n && j > 0 && j < n;
                    let jitter = |r: &mut Rng| if interior { r.range(-0.3, 0.3) } else { 0.0 };
                    Vec3::new(i as f32 + jitter(rng), j as f32 + jitter(rng), 0.0)
                })
                .collect()
        })
        .collect();
    let mut tris = Vec::new();
    for i in 0..n {
        for j in 0..n {
            let (a, b, c, d) = (v[i][j], v[i + 1][j], v[i + 1][j + 1], v[i][j + 1]);
            if (i + j) % 2 == 0 {
                tris.extend([[a, b, c], [a, c, d]]);
            } else {
                tris.extend([[a, b, d], [b, c, d]]);
            }
        }
    }
    (tris, v)
}

/// Points on the mesh's shared features: vertices, edge midpoints and other points on edges.
fn grid_targets(v: &[Vec<Vec3>]) -> Vec<Vec3> {
    let n = v.len() - 1;
    let mut targets = Vec::new();
    for i in 0..=n {
        for j in 0..=n {
            targets.push(v[i][j]);
            for (di, dj) in [(1, 0), (0, 1), (1, 1)] {
                if i + di <= n && j + dj <= n {
                    let (p, q) = (v[i][j], v[i + di][j + dj]);
                    targets.extend([(p + q) * 0.5, p.lerp(q, 0.25), p.lerp(q, 0.8)]);
                }
            }
        }
    }
    targets
}

#[test]
fn planar_grid_is_watertight_on_shared_edges_and_vertices() {
    let mut rng = Rng(2);
    let n = 24;
    let (tris, v) = planar_grid(&mut rng, n);
    let bvh = bvh::build(&tris);
    check_invariants(&bvh, &tris);
    let mut rays = Vec::new();
    for target in grid_targets(&v) {
        // Straight down (two flat axes, through the feature exactly), and slanted.
        rays.push(Ray { origin: target + Vec3::Z, dir: Vec3::NEG_Z, tmax: f32::INFINITY });
        let off = Vec3::new(rng.range(-2.0, 2.0), rng.range(-2.0, 2.0), rng.range(0.2, 3.0));
        rays.push(Ray { origin: target + off, dir: -off, tmax: f32::INFINITY });
        let below = Vec3::new(0.0, rng.range(-1.0, 1.0), -2.0);
        rays.push(Ray { origin: target + below, dir: -below, tmax: 10.0 });
    }
    // Every such ray crosses the interior of the tiled square (or its closed boundary).
    let strictly_inside = |p: Vec3| p.x > 0.0 && p.x < n as f32 && p.y > 0.0 && p.y < n as f32;
    for (i, r) in rays.iter().enumerate() {
        let plane_hit = r.origin - r.dir * (r.origin.z / r.dir.z);
        if strictly_inside(plane_hit) {
            let hit = bvh.intersect(&tris, r.origin, r.dir, r.tmax);
            assert!(hit.is_some(), "ray {i} fell through at {plane_hit}");
        }
    }
    check_rays(&bvh, &tris, &rays);
    // Rays in the mesh's plane see every triangle edge-on: no hits, and no disagreement.
    let grazing: Vec<Ray> = (0..=n)
        .flat_map(|j| {
            let y = v[0][j].y;
            [
                Ray { origin: Vec3::new(-1.0, y, 0.0), dir: Vec3::X, tmax: f32::INFINITY },
                Ray { origin: Vec3::new(-1.0, y + 0.37, 0.0), dir: Vec3::new(1.0, 0.1, 0.0), tmax: f32::INFINITY },
            ]
        })
        .collect();
    assert_eq!(check_rays(&bvh, &tris, &grazing), 0);
}

/// A closed, warped, subdivided cube: every face an m x m grid whose vertices come from integer
/// lattice points by one formula, so shared vertices are bit-identical across faces.
fn closed_blob(m: usize) -> (Vec<[Vec3; 3]>, Vec<Vec3>) {
    let coord = |i: usize| 2.0 * i as f32 / m as f32 - 1.0;
    let warp = |p: Vec3| p * (1.0 + 0.15 * (3.0 * p.x + 2.0 * p.y + p.z).sin());
    let mut tris = Vec::new();
    let mut verts = Vec::new();
    for axis in 0..3 {
        let (u, w) = ((axis + 1) % 3, (axis + 2) % 3);
        for side in [0, m] {
            let at = |i: usize, j: usize| {
                let mut p = Vec3::ZERO;
                p[axis] = coord(side);
                p[u] = coord(i);
                p[w] = coord(j);
                warp(p)
            };
            for i in 0..m {
                for j in 0..m {
                    let (a, b, c, d) = (at(i, j), at(i + 1, j), at(i + 1, j + 1), at(i, j + 1));
                    tris.extend([[a, b, c], [a, c, d]]);
                    verts.push(a);
                }
            }
        }
    }
    (tris, verts)
}

#[test]
fn closed_mesh_never_lets_a_ray_escape() {
    let mut rng = Rng(3);
    let (tris, verts) = closed_blob(12);
    let bvh = bvh::build(&tris);
    check_invariants(&bvh, &tris);
    let mut rays = Vec::new();
    for (k, &v) in verts.iter().enumerate() {
        let o = rng.vec(-0.3, 0.3);
        let q = tris[k * 2][1];
        let mut to_vertex = v - o;
        if k % 7 == 0 {
            // Exercise a flat axis on the way to a shared feature.
            to_vertex[rng.below(3)] = 0.0;
        }
        rays.extend([
            Ray { origin: o, dir: to_vertex, tmax: f32::INFINITY },
            Ray { origin: o, dir: (v + q) * 0.5 - o, tmax: f32::INFINITY },
            Ray { origin: Vec3::ZERO, dir: v, tmax: f32::INFINITY },
            Ray { origin: v * 3.0, dir: -v, tmax: f32::INFINITY },
        ]);
    }
    for _ in 0..2000 {
        rays.push(Ray { origin: rng.vec(-0.3, 0.3), dir: rng.vec(-1.0, 1.0), tmax: f32::INFINITY });
    }
    let hits = check_rays(&bvh, &tris, &rays);
    assert_eq!(hits, rays.len(), "a ray escaped the closed mesh");
    // From outside through vertices and edge midpoints at random angles: many of these only
    // graze the surface there; nothing is required but agreement with brute force.
    let grazing: Vec<Ray> = verts
        .iter()
        .enumerate()
        .map(|(k, &v)| {
            let target = if k % 2 == 0 { v } else { (v + tris[k * 2][2]) * 0.5 };
            let origin = target + rng.vec(-1.0, 1.0).normalize_or(Vec3::X) * 3.0;
            Ray { origin, dir: target - origin, tmax: f32::INFINITY }
        })
        .collect();
    check_rays(&bvh, &tris, &grazing);
}

#[test]
fn degenerate_triangles_build_and_trace_like_brute_force() {
    let mut rng = Rng(4);
    let mut tris = random_triangles(&mut rng, 2000, 8.0, 1.0);
    for k in 0..1500 {
        let p = rng.vec(-8.0, 8.0);
        let q = p + rng.vec(-1.0, 1.0);
        let t = match k % 5 {
            0 => [p, p, p],                                  // a point
            1 => [p, q, p.lerp(q, 0.3)],                     // collinear
            2 => [p, q, p.lerp(q, 0.5) + Vec3::splat(1e-6)], // sliver
            3 => [p, q, q],                                  // repeated vertex
            _ => tris[rng.below(2000)],                      // exact duplicate
        };
        tris.push(t);
    }
    // Shuffle so that degenerate and duplicate triangles are spread over the index range.
    for i in (1..tris.len()).rev() {
        tris.swap(i, rng.below(i + 1));
    }
    let bvh = bvh::build(&tris);
    check_invariants(&bvh, &tris);
    let rays = random_rays(&mut rng, 2500, 8.0);
    check_rays(&bvh, &tris, &rays);
}

#[test]
fn identical_and_overlapping_triangles_build_bounded() {
    let base = [Vec3::new(-1.0, -1.0, 0.0), Vec3::new(1.0, -1.0, 0.2), Vec3::new(0.0, 1.0, -0.2)];
    let identical = vec![base; 100_000];
    let mut rng = Rng(5);
    // Concentric copies scaled about one point: their centroids (nearly) coincide.
    let concentric: Vec<[Vec3; 3]> = (0..100_000).map(|i| base.map(|p| p * (1.0 + i as f32 * 1e-4))).collect();
    // Big triangles at random orientations through a common region.
    let crossing: Vec<[Vec3; 3]> = (0..100_000)
        .map(|_| {
            let (a, b) = (rng.vec(-1.0, 1.0) * 5.0, rng.vec(-1.0, 1.0) * 5.0);
            [a, b, -(a + b) + rng.vec(-0.01, 0.01)]
        })
        .collect();
    for (name, tris) in [("identical", &identical), ("concentric", &concentric), ("crossing", &crossing)] {
        let start = Instant::now();
        let bvh = bvh::build(tris);
        let took = start.elapsed();
        assert!(took < Duration::from_secs(5), "{name}: build took {took:?}");
        check_invariants(&bvh, tris);
        let rays = random_rays(&mut rng, 40, 2.0);
        check_rays(&bvh, tris, &rays);
        let down = bvh.intersect(tris, Vec3::new(0.0, -0.2, 5.0), Vec3::NEG_Z, f32::INFINITY);
        assert!(down.is_some(), "{name}: missed the stack");
        if name == "identical" {
            // All t are equal: the lowest index wins, in any visiting order.
            assert_eq!(down.map(|h| h.triangle), Some(0));
        }
    }
}

#[test]
fn exponentially_spread_scene_is_depth_capped_and_correct() {
    // SAH alone would peel one triangle per level here. The far end stays near 1e17: the edge
    // functions multiply two coordinates, and past ~1e19 those products overflow f32.
    let tris: Vec<[Vec3; 3]> = (0..450)
        .map(|i| {
            let x = 1.09f32.powi(i);
            let s = 0.3 * x;
            [Vec3::new(x, -s, -s), Vec3::new(x + s, s, 0.0), Vec3::new(x, 0.0, s)]
        })
        .collect();
    let bvh = bvh::build(&tris);
    check_invariants(&bvh, &tris);
    let rays: Vec<Ray> = (0..450)
        .step_by(3)
        .map(|i| Ray {
            origin: Vec3::new(1.09f32.powi(i) * 1.05, 0.0, -10.0 * 1.09f32.powi(i)),
            dir: Vec3::Z,
            tmax: f32::INFINITY,
        })
        .chain(std::iter::once(Ray { origin: Vec3::new(-1.0, 0.01, 0.02), dir: Vec3::X, tmax: f32::INFINITY }))
        .collect();
    let hits = check_rays(&bvh, &tris, &rays);
    assert!(hits > 100, "hits {hits}");
}

#[test]
fn tight_depth_cap_forces_median_splits_and_stays_correct() {
    let mut rng = Rng(7);
    let tris = random_triangles(&mut rng, 3000, 10.0, 1.5);
    // 3000 triangles need 1 + 10 levels of halving; ask for less and get exactly that.
    for (cap, expect) in [(1, 11), (13, 13)] {
        let bvh = bvh::build_with_max_depth(&tris, cap);
        check_invariants(&bvh, &tris);
        assert!(bvh.depth() <= expect, "cap {cap}: depth {}", bvh.depth());
        check_rays(&bvh, &tris, &random_rays(&mut rng, 500, 10.0));
    }
    assert!(bvh::build(&tris).depth() > 13, "the cap was not binding");
}

/// The tree's SAH cost (traversal 1, intersection 1) relative to its root box.
fn sah_cost(bvh: &Bvh) -> f64 {
    let area = |n: &bvh::BvhNode| {
        let (lo, hi) = node_box(n);
        let d = (hi - lo).as_dvec3();
        d.x * d.y + d.y * d.z + d.z * d.x
    };
    let total: f64 = bvh.nodes.iter().map(|n| area(n) * if n.count == 0 { 1.0 } else { f64::from(n.count) }).sum();
    total / area(&bvh.nodes[0])
}

/// `cargo test --release --test bvh_cpu -- --ignored --nocapture`
#[test]
#[ignore]
fn bench_build_1m_random_triangles() {
    let mut rng = Rng(6);
    let tris = random_triangles(&mut rng, 1_000_000, 100.0, 0.5);
    // One thread and every core, alternating, best of three each: the ratio is what travels.
    let one = rayon::ThreadPoolBuilder::new().num_threads(1).build().unwrap();
    let (mut t_one, mut t_all) = (Duration::MAX, Duration::MAX);
    let mut bvh = Bvh::default();
    for _ in 0..3 {
        let start = Instant::now();
        let single = one.install(|| bvh::build(&tris));
        t_one = t_one.min(start.elapsed());
        let start = Instant::now();
        bvh = bvh::build(&tris);
        t_all = t_all.min(start.elapsed());
        assert_eq!(single, bvh, "the parallel build is the one-thread tree");
    }
    let cores = rayon::current_num_threads();
    let speedup = t_one.as_secs_f64() / t_all.as_secs_f64();
    println!("1M triangles: build {t_all:?} on {cores} threads, {t_one:?} on one ({speedup:.2}x)");
    println!("{} nodes, depth {}", bvh.nodes.len(), bvh.depth());
    check_invariants(&bvh, &tris);
    println!("SAH cost {:.1}", sah_cost(&bvh));
    let rays = random_rays(&mut rng, 200_000, 100.0);
    let start = Instant::now();
    let hits = rays.iter().filter(|r| bvh.intersect(&tris, r.origin, r.dir, r.tmax).is_some()).count();
    println!("200k rays: {:?}, {hits} hits", start.elapsed());
    // The 4-wide collapse the shader traverses: its cost in the build, and on the same rays.
    let mut t_wide = Duration::MAX;
    let mut wide = WideBvh::default();
    for _ in 0..3 {
        let start = Instant::now();
        wide = bvh.wide();
        t_wide = t_wide.min(start.elapsed());
    }
    println!(
        "4-wide collapse: {t_wide:?}, {} nodes, depth {}, cost {:.1}",
        wide.nodes.len(),
        wide.depth(),
        wide.sah_cost()
    );
    let start = Instant::now();
    let wide_hits = rays.iter().filter(|r| wide.intersect(&tris, r.origin, r.dir, r.tmax).is_some()).count();
    println!("200k rays on the 4-wide tree: {:?}", start.elapsed());
    assert_eq!(wide_hits, hits);
}
