//! A Sponza-class benchmark interior, generated (nothing third-party is committed): a courtyard
//! of 32 × 18 m with two storeys of arcades, open to the sky. About 262k triangles: finely
//! tessellated columns and arches, brick walls with a normal map, a tiled stone floor, striped
//! banners, planters of alpha-masked foliage cards (cut-outs on both back-ends), and several
//! lights: a low sun through the open roof, five lanterns (point lights) with emissive shades.
//! All six textures are drawn procedurally here; light levels are in the default rig's range, so
//! exposure 1 suits it (as `bench` uses).
//!
//! `trisample generate interior --out interior.glb` writes it; `bench --scene interior.glb` runs on
//! it.

use super::{
    generate_tangents, AlphaMode, Camera, Instance, Material, Mesh, PunctualLight, Scene, Texture, TextureRef,
};
use glam::{Mat4, Vec2, Vec3};

/// A deterministic hash of a lattice point to [0, 1).
fn hash(x: i32, y: i32, seed: u32) -> f32 {
    let mut h =
        (x as u32).wrapping_mul(0x8da6_b343) ^ (y as u32).wrapping_mul(0xd816_3841) ^ seed.wrapping_mul(0xcb1a_b31f);
    h ^= h >> 13;
    h = h.wrapping_mul(0x5bd1_e995);
    h ^= h >> 15;
    (h & 0xff_ffff) as f32 / 16_777_216.0
}

/// Smooth value noise at (x, y), in [0, 1).
fn noise(x: f32, y: f32, seed: u32) -> f32 {
    let (xi, yi) = (x.floor() as i32, y.floor() as i32);
    let (fx, fy) = (x - x.floor(), y - y.floor());
    let s = |t: f32| t * t * (3.0 - 2.0 * t);
    let (a, b) = (hash(xi, yi, seed), hash(xi + 1, yi, seed));
    let (c, d) = (hash(xi, yi + 1, seed), hash(xi + 1, yi + 1, seed));
    let top = a + (b - a) * s(fx);
    let bottom = c + (d - c) * s(fx);
    top + (bottom - top) * s(fy)
}

fn fbm(x: f32, y: f32, seed: u32) -> f32 {
    (0..4).map(|o| noise(x * (1 << o) as f32, y * (1 << o) as f32, seed + o) / (1 << o) as f32).sum::<f32>() / 1.875
}

fn texture(name: &str, n: u32, texel: impl Fn(f32, f32) -> [f32; 4]) -> Texture {
    let mut rgba8 = Vec::with_capacity((n * n * 4) as usize);
    for y in 0..n {
        for x in 0..n {
            let c = texel((x as f32 + 0.5) / n as f32, (y as f32 + 0.5) / n as f32);
            rgba8.extend(c.map(|v| (v.clamp(0.0, 1.0) * 255.0).round() as u8));
        }
    }
    Texture { name: name.into(), width: n, height: n, rgba8 }
}

/// Distance to the nearest mortar line of a brick or slab pattern (u, v in units of the unit),
/// rows offset by half a unit when `staggered`.
fn mortar(u: f32, v: f32, cols: f32, rows: f32, staggered: bool) -> (f32, i32, i32) {
    let row = (v * rows).floor();
    let shift = if staggered && (row as i32) % 2 == 1 { 0.5 } else { 0.0 };
    let col = (u * cols + shift).floor();
    let fu = u * cols + shift - col;
    let fv = v * rows - row;
    let d = fu.min(1.0 - fu).min((fv.min(1.0 - fv)) * cols / rows);
    (d, col as i32, row as i32)
}

fn textures() -> Vec<Texture> {
    let stone = texture("stone_floor", 512, |u, v| {
        let (d, c, r) = mortar(u, v, 4.0, 4.0, false);
        let tint = 0.75 + 0.25 * hash(c, r, 1);
        let grain = 0.85 + 0.3 * fbm(u * 24.0, v * 24.0, 7);
        let k = if d < 0.015 { 0.45 } else { tint * grain };
        [0.62 * k, 0.58 * k, 0.52 * k, 1.0]
    });
    let height = |u: f32, v: f32| {
        let (d, _, _) = mortar(u, v, 4.0, 8.0, true);
        (d / 0.04).min(1.0) * (0.9 + 0.1 * fbm(u * 32.0, v * 32.0, 3))
    };
    let brick = texture("brick", 512, |u, v| {
        let (d, c, r) = mortar(u, v, 4.0, 8.0, true);
        if d < 0.03 {
            return [0.55, 0.53, 0.5, 1.0];
        }
        let t = 0.8 + 0.2 * hash(c, r, 2) + 0.1 * (fbm(u * 20.0, v * 20.0, 5) - 0.5);
        [0.58 * t, 0.32 * t, 0.24 * t, 1.0]
    });
    let brick_normal = texture("brick_normal", 512, |u, v| {
        let e = 1.0 / 512.0;
        let (dx, dy) =
            ((height(u + e, v) - height(u - e, v)) / (2.0 * e), (height(u, v + e) - height(u, v - e)) / (2.0 * e));
        // Tangent-space normal of the height field (strength 0.02); v grows down the image.
        let n = Vec3::new(-dx * 0.02, -dy * 0.02, 1.0).normalize();
        [n.x * 0.5 + 0.5, n.y * 0.5 + 0.5, n.z * 0.5 + 0.5, 1.0]
    });
    let marble = texture("marble", 256, |u, v| {
        let vein = ((u * 6.0 + 4.0 * fbm(u * 4.0, v * 4.0, 11)) * std::f32::consts::PI).sin().abs().powf(0.3);
        let k = 0.78 + 0.18 * vein;
        [0.93 * k, 0.88 * k, 0.8 * k, 1.0]
    });
    let fabric = texture("fabric", 256, |u, v| {
        let stripe = ((u * 5.0).floor() as i32) % 2 == 0;
        let weave = 0.9 + 0.1 * ((u * 256.0).sin() * (v * 256.0).sin()).abs();
        let c = if stripe { [0.62, 0.08, 0.06] } else { [0.85, 0.62, 0.15] };
        [c[0] * weave, c[1] * weave, c[2] * weave, 1.0]
    });
    // Leaves: ellipses on a 3×3 grid, jittered, on a transparent card.
    let leaf = texture("leaves", 256, |u, v| {
        let mut best = 0.0f32;
        for j in 0..3 {
            for i in 0..3 {
                let cx = (i as f32 + 0.5 + 0.3 * (hash(i, j, 9) - 0.5)) / 3.0;
                let cy = (j as f32 + 0.5 + 0.3 * (hash(i, j, 10) - 0.5)) / 3.0;
                let a = hash(i, j, 12) * std::f32::consts::PI;
                let (s, c) = a.sin_cos();
                let (dx, dy) = (u - cx, v - cy);
                let (x, y) = (c * dx + s * dy, -s * dx + c * dy);
                let r = (x / 0.15).powi(2) + (y / 0.07).powi(2);
                best = best.max(1.0 - r);
            }
        }
        let g = 0.6 + 0.4 * fbm(u * 16.0, v * 16.0, 13);
        [0.16 * g, 0.42 * g, 0.1 * g, if best > 0.0 { 1.0 } else { 0.0 }]
    });
    vec![stone, brick, brick_normal, marble, fabric, leaf]
}

/// Accumulates one mesh's vertices and triangles.
#[derive(Default)]
struct Builder {
    positions: Vec<Vec3>,
    normals: Vec<Vec3>,
    uvs: Vec<Vec2>,
    indices: Vec<[u32; 3]>,
}

impl Builder {
    fn vertex(&mut self, p: Vec3, n: Vec3, uv: Vec2) -> u32 {
        self.positions.push(p);
        self.normals.push(n);
        self.uvs.push(uv);
        self.positions.len() as u32 - 1
    }

    /// A quad from corner `o` along `a` and `b` (normal a × b), uv scaled by `uv_scale` per metre.
    fn quad(&mut self, o: Vec3, a: Vec3, b: Vec3, uv_scale: f32) {
        let n = a.cross(b).normalize();
        let (la, lb) = (a.length() * uv_scale, b.length() * uv_scale);
        let i = self.vertex(o, n, Vec2::new(0.0, lb));
        let j = self.vertex(o + a, n, Vec2::new(la, lb));
        let k = self.vertex(o + a + b, n, Vec2::new(la, 0.0));
        let l = self.vertex(o + b, n, Vec2::new(0.0, 0.0));
        self.indices.push([i, j, k]);
        self.indices.push([i, k, l]);
    }

    /// A planar four-cornered face with normal `n` (uv from its x and y).
    fn face(&mut self, p: [Vec3; 4], n: Vec3) {
        let v = p.map(|q| self.vertex(q, n, Vec2::new(q.x, q.y)));
        self.indices.push([v[0], v[1], v[2]]);
        self.indices.push([v[0], v[2], v[3]]);
    }

    /// An axis-aligned box between `lo` and `hi`, faces outward.
    fn cuboid(&mut self, lo: Vec3, hi: Vec3, uv_scale: f32) {
        let d = hi - lo;
        let (x, y, z) = (Vec3::X * d.x, Vec3::Y * d.y, Vec3::Z * d.z);
        self.quad(lo, z, y, uv_scale); // −x
        self.quad(lo + x, y, z, uv_scale); // +x
        self.quad(lo, x, z, uv_scale); // −y
        self.quad(lo + y, z, x, uv_scale); // +y
        self.quad(lo, y, x, uv_scale); // −z
        self.quad(lo + z, x, y, uv_scale); // +z
    }

    /// A vertical cylinder (side only) of radius `r` from `base` up `h`, with a slight entasis.
    fn column(&mut self, base: Vec3, r: f32, h: f32, segments: u32, rings: u32) {
        let first = self.positions.len() as u32;
        for j in 0..=rings {
            let t = j as f32 / rings as f32;
            let rr = r * (1.0 - 0.12 * t + 0.05 * (std::f32::consts::PI * t).sin());
            for i in 0..=segments {
                let a = std::f32::consts::TAU * i as f32 / segments as f32;
                // Flutes: a shallow groove every 1/16 turn.
                let flute = 1.0 - 0.03 * (16.0 * a).cos().max(0.0);
                let n = Vec3::new(a.cos(), 0.0, a.sin());
                self.vertex(base + n * rr * flute + Vec3::Y * h * t, n, Vec2::new(i as f32 / segments as f32, t * h));
            }
        }
        let row = segments + 1;
        for j in 0..rings {
            for i in 0..segments {
                let a = first + j * row + i;
                self.indices.push([a, a + row, a + 1]);
                self.indices.push([a + 1, a + row, a + row + 1]);
            }
        }
    }

    /// A semicircular arch of radius `r` about `c` in the plane z = c.z, springing at c.y, of
    /// thickness `t` (radial) and depth `depth` (along z), faces outward.
    fn arch(&mut self, c: Vec3, r: f32, t: f32, depth: f32, segments: u32) {
        for s in 0..segments {
            let a0 = std::f32::consts::PI * s as f32 / segments as f32;
            let a1 = std::f32::consts::PI * (s + 1) as f32 / segments as f32;
            let dir = |a: f32| Vec3::new(a.cos(), a.sin(), 0.0);
            let (d0, d1) = (dir(a0), dir(a1));
            let dz = Vec3::Z * depth;
            let half = -dz * 0.5;
            // Intrados (the arch's underside), extrados, and the two faces.
            self.quad(c + d1 * r + half, d0 * r - d1 * r, dz, 1.0);
            self.quad(c + d0 * (r + t) + half, d1 * (r + t) - d0 * (r + t), dz, 1.0);
            let ring = |z: Vec3| [c + d0 * r + z, c + d0 * (r + t) + z, c + d1 * (r + t) + z, c + d1 * r + z];
            self.face(ring(half), Vec3::NEG_Z);
            self.face(ring(-half), Vec3::Z);
        }
    }

    /// A banner: a vertical strip hanging from `top`, `w` wide and `h` long, rippled along x,
    /// subdivided `nx` × `ny`, facing +z (and seen from both sides).
    fn banner(&mut self, top: Vec3, w: f32, h: f32, nx: u32, ny: u32) {
        let first = self.positions.len() as u32;
        for j in 0..=ny {
            for i in 0..=nx {
                let (u, v) = (i as f32 / nx as f32, j as f32 / ny as f32);
                let ripple = 0.06 * (u * 12.0 + v * 3.0).sin();
                let slope = 0.06 * 12.0 / w * (u * 12.0 + v * 3.0).cos();
                let n = Vec3::new(-slope, 0.0, 1.0).normalize();
                self.vertex(top + Vec3::new((u - 0.5) * w, -v * h, ripple), n, Vec2::new(u, v));
            }
        }
        let row = nx + 1;
        for j in 0..ny {
            for i in 0..nx {
                let a = first + j * row + i;
                self.indices.push([a, a + row, a + 1]);
                self.indices.push([a + 1, a + row, a + row + 1]);
            }
        }
    }

    fn mesh(self, name: &str, material: u32) -> Mesh {
        Mesh {
            name: name.into(),
            positions: self.positions,
            normals: self.normals,
            uvs: self.uvs,
            indices: self.indices,
            material,
            ..Default::default()
        }
    }
}

/// Half extents of the courtyard (walls at ±HX, ±HZ).
const HX: f32 = 16.0;
const HZ: f32 = 9.0;
/// The upper gallery's floor height, and the walls' height.
const STOREY: f32 = 5.0;
const TOP: f32 = 11.0;
/// Arcades at z = ±GALLERY.
const GALLERY: f32 = 6.0;

/// The interior (module docs).
pub fn interior_scene() -> Scene {
    // Columns, arch springings and lanterns share one row of x positions.
    let xs: Vec<f32> = (0..9).map(|i| -14.0 + 3.5 * i as f32).collect();
    let (planters, leaves) = planters_and_foliage();
    let (shades, bronze, mut lights) = lanterns(&xs);
    let sun_dir = Vec3::new(0.45, -0.75, 0.35).normalize();
    lights.push(PunctualLight::directional(sun_dir, Vec3::new(1.0, 0.93, 0.82), 3.0));
    let meshes = vec![
        arcades(&xs).mesh("arcades", 2),
        floor().mesh("floor", 0),
        walls(),
        banners(&xs).mesh("banners", 3),
        leaves.mesh("foliage", 4),
        planters.mesh("planters", 5),
        shades.mesh("lantern_shades", 6),
        bronze.mesh("lantern_rods", 7),
    ];
    let instances = (0..meshes.len() as u32).map(|mesh| Instance { mesh, transform: Mat4::IDENTITY }).collect();
    Scene {
        name: "interior".into(),
        meshes,
        instances,
        materials: materials(),
        camera: Camera {
            eye: Vec3::new(-14.0, 2.0, 2.5),
            target: Vec3::new(4.0, 3.5, -1.0),
            up: Vec3::Y,
            fov_y_deg: 60.0,
        },
        background: Vec3::new(0.35, 0.45, 0.65),
        punctual_lights: lights,
        textures: textures(),
        sky: None,
    }
}

/// The materials, by the index the meshes use; textures by their index in [`textures`].
fn materials() -> Vec<Material> {
    let tex = |t: u32| Some(TextureRef::new(t));
    vec![
        Material { base_color_texture: tex(0), ..Material::diffuse("stone_floor", Vec3::ONE) },
        Material { base_color_texture: tex(1), normal_texture: tex(2), ..Material::diffuse("brick", Vec3::ONE) },
        Material { base_color_texture: tex(3), ..Material::diffuse("marble", Vec3::ONE) },
        Material { base_color_texture: tex(4), ..Material::diffuse("banner", Vec3::ONE) },
        Material {
            base_color_texture: tex(5),
            alpha_mode: AlphaMode::Mask { cutoff: 0.5 },
            ..Material::diffuse("leaves", Vec3::ONE)
        },
        Material::diffuse("planter", Vec3::new(0.35, 0.22, 0.14)),
        Material { emittance: Vec3::new(8.0, 6.0, 3.5), ..Material::diffuse("lantern_shade", Vec3::splat(0.9)) },
        Material { reflectance: 0.9, roughness: 0.35, ..Material::diffuse("bronze", Vec3::new(0.7, 0.45, 0.25)) },
    ]
}

/// The courtyard's stone floor and the upper galleries' slabs.
fn floor() -> Builder {
    let mut floor = Builder::default();
    floor.quad(Vec3::new(-HX, 0.0, HZ), Vec3::X * 2.0 * HX, Vec3::NEG_Z * 2.0 * HZ, 0.5);
    // Upper gallery floors (slabs) and their undersides.
    for s in [-1.0f32, 1.0] {
        let (z0, z1) = if s > 0.0 { (GALLERY - 0.4, HZ) } else { (-HZ, -GALLERY + 0.4) };
        floor.cuboid(Vec3::new(-HX, STOREY - 0.3, z0), Vec3::new(HX, STOREY, z1), 0.5);
    }
    floor
}

/// The four brick walls and the parapets, with tangents for the brick normal map.
fn walls() -> Mesh {
    let mut walls = Builder::default();
    walls.quad(Vec3::new(-HX, 0.0, -HZ), Vec3::X * 2.0 * HX, Vec3::Y * TOP, 0.25); // back (+z facing)
    walls.quad(Vec3::new(HX, 0.0, HZ), Vec3::NEG_X * 2.0 * HX, Vec3::Y * TOP, 0.25); // front
    walls.quad(Vec3::new(-HX, 0.0, HZ), Vec3::NEG_Z * 2.0 * HZ, Vec3::Y * TOP, 0.25); // left
    walls.quad(Vec3::new(HX, 0.0, -HZ), Vec3::Z * 2.0 * HZ, Vec3::Y * TOP, 0.25); // right

    // Parapets above the arcades.
    for s in [-1.0f32, 1.0] {
        let z = s * (GALLERY - 0.2);
        walls.cuboid(Vec3::new(-HX, TOP - 1.2, z - 0.2), Vec3::new(HX, TOP - 0.4, z + 0.2), 0.25);
    }
    let mut walls = walls.mesh("walls", 1);
    walls.tangents = generate_tangents(&walls, &walls.uvs.clone());
    walls
}

/// Two storeys of arcades on each long side: columns on plinths and capitals at `xs`, arches
/// between them.
fn arcades(xs: &[f32]) -> Builder {
    let mut stone = Builder::default();
    for s in [-1.0f32, 1.0] {
        let z = s * GALLERY;
        for (level, (y0, h)) in [(0.0f32, 2.6f32), (STOREY, 2.6)].into_iter().enumerate() {
            for &x in xs {
                stone.column(Vec3::new(x, y0 + 0.3, z), 0.3, h, 64, 52);
                stone.cuboid(Vec3::new(x - 0.45, y0, z - 0.45), Vec3::new(x + 0.45, y0 + 0.3, z + 0.45), 1.0);
                stone.cuboid(
                    Vec3::new(x - 0.45, y0 + 0.3 + h, z - 0.45),
                    Vec3::new(x + 0.45, y0 + 0.6 + h, z + 0.45),
                    1.0,
                );
            }
            for w in xs.windows(2) {
                let span = (w[1] - w[0]) * 0.5 - 0.45;
                stone.arch(Vec3::new((w[0] + w[1]) * 0.5, y0 + 0.6 + h, z), span, 0.3, 0.8, 48);
            }
            let _ = level;
        }
    }
    stone
}

/// A banner between each pair of columns, hanging from the parapets, alternating sides.
fn banners(xs: &[f32]) -> Builder {
    let mut banners = Builder::default();
    for (k, &x) in xs.windows(2).map(|w| (w[0] + w[1]) * 0.5).collect::<Vec<_>>().iter().enumerate() {
        let z = if k % 2 == 0 { GALLERY - 0.45 } else { -(GALLERY - 0.45) };
        banners.banner(Vec3::new(x, TOP - 1.3, z), 1.2, 4.0, 32, 16);
    }
    banners
}

/// Ten planters down the courtyard's middle and their foliage: alpha-masked leaf cards.
/// Returns (planters, leaves).
fn planters_and_foliage() -> (Builder, Builder) {
    let mut leaves = Builder::default();
    let mut planters = Builder::default();
    for i in 0..10 {
        let c = Vec3::new(-12.0 + 2.7 * i as f32, 0.0, 0.0);
        planters.cuboid(c + Vec3::new(-0.5, 0.0, -0.5), c + Vec3::new(0.5, 0.6, 0.5), 1.0);
        for k in 0..24 {
            let a = std::f32::consts::TAU * (k as f32 + 0.37 * hash(i, k, 21)) / 24.0;
            let (dir, up) = (Vec3::new(a.cos(), 0.0, a.sin()), Vec3::new(0.0, 1.0 + 0.4 * hash(i, k, 22), 0.0));
            let side = dir.cross(Vec3::Y) * 0.5;
            let base = c + Vec3::Y * 0.55 + dir * 0.15;
            // A card leaning outwards: seen from both sides (one quad each way).
            let out = up + dir * 0.5;
            leaves.quad(base - side * 0.5, side, out, 1.0 / side.length());
            leaves.quad(base + side * 0.5, -side, out, 1.0 / side.length());
        }
    }
    // Leaf cards span uv 0..1 across and up: rescale the builder's metre-based uvs.
    for uv in &mut leaves.uvs {
        *uv = uv.clamp(Vec2::ZERO, Vec2::ONE);
    }
    (planters, leaves)
}

/// A lantern at every other column, in front of the arcades on alternating sides: an emissive
/// shade on a bronze rod from the gallery above, and the point light inside it. Returns
/// (shades, rods, lights).
fn lanterns(xs: &[f32]) -> (Builder, Builder, Vec<PunctualLight>) {
    let mut shades = Builder::default();
    let mut bronze = Builder::default();
    let mut lights = Vec::new();
    for (k, &x) in xs.iter().step_by(2).enumerate() {
        let z = if k % 2 == 0 { GALLERY + 1.2 } else { -(GALLERY + 1.2) };
        let p = Vec3::new(x, 3.2, z);
        shades.cuboid(p - Vec3::splat(0.18), p + Vec3::splat(0.18), 1.0);
        bronze.cuboid(p + Vec3::new(-0.03, 0.18, -0.03), Vec3::new(x + 0.03, STOREY - 0.3, z + 0.03), 1.0);
        lights.push(PunctualLight::point(p - Vec3::Y * 0.25, Vec3::new(1.0, 0.8, 0.55), 3.0));
    }
    (shades, bronze, lights)
}
