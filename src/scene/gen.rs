//! Scene generators: [`checker_scene`] is the paper's figure 2 scene, [`heavy_scene`] a scene
//! of any size for scaling benchmarks, [`uv_sphere`] a sphere mesh (and
//! [`crate::scene::interior_scene`] the textured benchmark interior). [`crate::scene::write_gltf`]
//! writes any of them as glTF.

use super::{Camera, Instance, Material, Mesh, Scene};
use glam::{Mat4, Quat, Vec3};

/// A unit UV sphere with smooth normals: `slices · (2 · stacks − 2)` triangles, outward-facing.
pub fn uv_sphere(name: &str, stacks: u32, slices: u32, material: u32) -> Mesh {
    let (stacks, slices) = (stacks.max(2), slices.max(3));
    let mut positions = Vec::new();
    for i in 0..=stacks {
        let theta = std::f32::consts::PI * i as f32 / stacks as f32;
        for j in 0..=slices {
            let phi = std::f32::consts::TAU * j as f32 / slices as f32;
            positions.push(Vec3::new(theta.sin() * phi.cos(), theta.cos(), theta.sin() * phi.sin()));
        }
    }
    let mut indices = Vec::new();
    for i in 0..stacks {
        for j in 0..slices {
            let a = i * (slices + 1) + j;
            let b = a + slices + 1;
            if i != 0 {
                indices.push([a, a + 1, b]);
            }
            if i != stacks - 1 {
                indices.push([a + 1, b + 1, b]);
            }
        }
    }
    Mesh { name: name.to_string(), normals: positions.clone(), positions, indices, material, ..Default::default() }
}

/// An axis-aligned quad grid in y = `y`, cells of `size`, keeping the cells `keep(ix, iz)` says.
fn floor_cells(name: &str, material: u32, n: (i32, i32), z0: i32, size: f32, keep: impl Fn(i32, i32) -> bool) -> Mesh {
    let mut positions = Vec::new();
    let mut indices = Vec::new();
    for iz in z0..z0 + n.1 {
        for ix in -n.0 / 2..n.0 - n.0 / 2 {
            if !keep(ix, iz) {
                continue;
            }
            let (x0, x1) = (ix as f32 * size, (ix + 1) as f32 * size);
            let (za, zb) = (iz as f32 * size, (iz + 1) as f32 * size);
            let base = positions.len() as u32;
            // Counter-clockwise seen from above: the geometric normal is +Y.
            positions.extend([
                Vec3::new(x0, 0.0, za),
                Vec3::new(x0, 0.0, zb),
                Vec3::new(x1, 0.0, zb),
                Vec3::new(x1, 0.0, za),
            ]);
            indices.push([base, base + 1, base + 2]);
            indices.push([base, base + 2, base + 3]);
        }
    }
    Mesh { name: name.to_string(), positions, normals: Vec::new(), indices, material, ..Default::default() }
}

/// A rectangle facing down (−Y) at height `y`, with explicit downward normals, for lights.
fn ceiling_quad(name: &str, material: u32, center: Vec3, half: f32) -> Mesh {
    let (x0, x1, z0, z1, y) = (center.x - half, center.x + half, center.z - half, center.z + half, center.y);
    Mesh {
        name: name.to_string(),
        positions: vec![Vec3::new(x1, y, z0), Vec3::new(x1, y, z1), Vec3::new(x0, y, z1), Vec3::new(x0, y, z0)],
        normals: vec![Vec3::NEG_Y; 4],
        indices: vec![[0, 1, 2], [0, 2, 3]],
        material,
        ..Default::default()
    }
}

/// A unit cube centred on the origin (12 triangles, outward-facing, flat).
fn cube(name: &str, material: u32) -> Mesh {
    let mut positions = Vec::new();
    let mut indices = Vec::new();
    for axis in 0..3 {
        for sign in [-1.0f32, 1.0] {
            let n = Vec3::from_array(std::array::from_fn(|k| if k == axis { sign } else { 0.0 }));
            let u = Vec3::from_array(std::array::from_fn(|k| if k == (axis + 1) % 3 { 1.0 } else { 0.0 }));
            let v = n.cross(u);
            let base = positions.len() as u32;
            for (a, b) in [(-1.0, -1.0), (1.0, -1.0), (1.0, 1.0), (-1.0, 1.0)] {
                positions.push((n + u * a + v * b) * 0.5);
            }
            indices.push([base, base + 1, base + 2]);
            indices.push([base, base + 2, base + 3]);
        }
    }
    Mesh { name: name.to_string(), positions, normals: Vec::new(), indices, material, ..Default::default() }
}

/// The paper's figure 2: a checkerboard floor of 1 m cells to near the horizon, a mirror
/// sphere, a glass sphere and a glossy cube under a sky, lit by a large emissive panel high
/// overhead (a stand-in for the sun: the renderer has area lights only).
pub fn checker_scene() -> Scene {
    let glass = Material {
        transparency: 1.0,
        ior: 1.5,
        roughness: 0.0,
        reflectance: 0.0,
        ..Material::diffuse("glass", Vec3::ONE)
    };
    let mirror = Material { reflectance: 1.0, roughness: 0.0, ..Material::diffuse("mirror", Vec3::splat(0.95)) };
    let glossy =
        Material { reflectance: 0.5, roughness: 0.3, ..Material::diffuse("glossy", Vec3::new(0.85, 0.55, 0.2)) };
    let sun = Material { emittance: Vec3::new(30.0, 28.0, 25.0), ..Material::diffuse("sun", Vec3::splat(0.8)) };
    let materials = vec![
        Material::diffuse("checker_light", Vec3::splat(0.8)),
        Material::diffuse("checker_dark", Vec3::splat(0.06)),
        mirror,
        glass,
        glossy,
        sun,
    ];
    // 64 × 64 cells: x in [−32, 32), z in [−56, 8): from under the camera to ~56 m away.
    let cells = (64, 64);
    let meshes = vec![
        floor_cells("checker_light", 0, cells, -56, 1.0, |x, z| (x + z).rem_euclid(2) == 0),
        floor_cells("checker_dark", 1, cells, -56, 1.0, |x, z| (x + z).rem_euclid(2) == 1),
        uv_sphere("mirror_sphere", 12, 24, 2),
        uv_sphere("glass_sphere", 12, 24, 3),
        cube("glossy_cube", 4),
        ceiling_quad("sun", 5, Vec3::new(0.0, 40.0, -16.0), 6.0),
    ];
    let place = |s: f32, r: Quat, t: Vec3| Mat4::from_scale_rotation_translation(Vec3::splat(s), r, t);
    let instances = vec![
        Instance { mesh: 0, transform: Mat4::IDENTITY },
        Instance { mesh: 1, transform: Mat4::IDENTITY },
        Instance { mesh: 2, transform: place(0.6, Quat::IDENTITY, Vec3::new(-1.4, 0.6, -0.6)) },
        Instance { mesh: 3, transform: place(0.55, Quat::IDENTITY, Vec3::new(0.15, 0.55, 0.8)) },
        Instance {
            mesh: 4,
            transform: place(0.9, Quat::from_rotation_y(35f32.to_radians()), Vec3::new(1.5, 0.45, -0.5)),
        },
        Instance { mesh: 5, transform: Mat4::IDENTITY },
    ];
    Scene {
        textures: Vec::new(),
        name: "checker".to_string(),
        meshes,
        instances,
        materials,
        camera: Camera {
            eye: Vec3::new(0.0, 1.15, 4.0),
            target: Vec3::new(0.0, 0.45, 0.0),
            up: Vec3::Y,
            fov_y_deg: 45.0,
        },
        background: Vec3::new(0.45, 0.62, 0.95),
        punctual_lights: Vec::new(),
        sky: None,
    }
}

/// A scene of at least `triangles` triangles (and at most about `1.5·sqrt(triangles)` more) for
/// scaling benchmarks: a displaced, smoothly shaded terrain grid inside an open box (floor,
/// ceiling, back and coloured side walls) lit by a ceiling light. 1M triangles and more work.
pub fn heavy_scene(triangles: usize) -> Scene {
    let fixed = 12; // five walls and the light, two triangles each
    let wanted = triangles.saturating_sub(fixed).max(2);
    let w = ((wanted as f64 / 2.0).sqrt().ceil() as usize).max(1);
    let h = wanted.div_ceil(2 * w).max(1);
    let materials = vec![
        Material::diffuse("white", Vec3::new(0.73, 0.71, 0.68)),
        Material::diffuse("red", Vec3::new(0.63, 0.065, 0.05)),
        Material::diffuse("green", Vec3::new(0.14, 0.45, 0.091)),
        Material { reflectance: 0.2, roughness: 0.5, ..Material::diffuse("terrain", Vec3::new(0.55, 0.5, 0.42)) },
        Material { emittance: Vec3::splat(15.0), ..Material::diffuse("light", Vec3::splat(0.78)) },
    ];
    let quad = |name: &str, material: u32, p: [Vec3; 4]| Mesh {
        name: name.to_string(),
        positions: p.to_vec(),
        normals: Vec::new(),
        indices: vec![[0, 1, 2], [0, 2, 3]],
        material,
        ..Default::default()
    };
    let (s, top) = (5.0f32, 6.0f32);
    let v = Vec3::new;
    let mut meshes = vec![
        quad("floor", 0, [v(-s, 0.0, -s), v(-s, 0.0, s), v(s, 0.0, s), v(s, 0.0, -s)]),
        quad("ceiling", 0, [v(s, top, -s), v(s, top, s), v(-s, top, s), v(-s, top, -s)]),
        quad("back_wall", 0, [v(-s, 0.0, -s), v(s, 0.0, -s), v(s, top, -s), v(-s, top, -s)]),
        quad("left_wall", 1, [v(-s, 0.0, s), v(-s, 0.0, -s), v(-s, top, -s), v(-s, top, s)]),
        quad("right_wall", 2, [v(s, 0.0, -s), v(s, 0.0, s), v(s, top, s), v(s, top, -s)]),
        ceiling_quad("light", 4, v(0.0, top - 0.01, 0.0), 1.5),
        terrain(w, h, 4.6, 3),
    ];
    meshes.rotate_right(1); // the terrain first: the big mesh leads, as in most real scenes
    let instances = (0..meshes.len() as u32).map(|mesh| Instance { mesh, transform: Mat4::IDENTITY }).collect();
    Scene {
        textures: Vec::new(),
        name: format!("heavy-{triangles}"),
        meshes,
        instances,
        materials,
        camera: Camera { eye: v(0.0, 4.6, 12.5), target: v(0.0, 1.3, 0.0), up: Vec3::Y, fov_y_deg: 45.0 },
        background: Vec3::ZERO,
        punctual_lights: Vec::new(),
        sky: None,
    }
}

/// A `w × h`-cell height field over [−half, half]², 2·w·h triangles with analytic normals.
fn terrain(w: usize, h: usize, half: f32, material: u32) -> Mesh {
    let height = |x: f32, z: f32| {
        0.5 + 0.45 * (1.3 * x).sin() * (0.9 * z).cos()
            + 0.12 * (4.1 * x + 2.7 * z).sin()
            + 0.05 * (9.0 * z - 7.0 * x).cos()
    };
    let grad = |x: f32, z: f32| {
        let dx = 0.45 * 1.3 * (1.3 * x).cos() * (0.9 * z).cos()
            + 0.12 * 4.1 * (4.1 * x + 2.7 * z).cos()
            + 0.05 * 7.0 * (9.0 * z - 7.0 * x).sin();
        let dz = -0.45 * 0.9 * (1.3 * x).sin() * (0.9 * z).sin() + 0.12 * 2.7 * (4.1 * x + 2.7 * z).cos()
            - 0.05 * 9.0 * (9.0 * z - 7.0 * x).sin();
        (dx, dz)
    };
    let mut positions = Vec::with_capacity((w + 1) * (h + 1));
    let mut normals = Vec::with_capacity((w + 1) * (h + 1));
    for j in 0..=h {
        let z = -half + 2.0 * half * j as f32 / h as f32;
        for i in 0..=w {
            let x = -half + 2.0 * half * i as f32 / w as f32;
            positions.push(Vec3::new(x, height(x, z), z));
            let (dx, dz) = grad(x, z);
            normals.push(Vec3::new(-dx, 1.0, -dz).normalize());
        }
    }
    let mut indices = Vec::with_capacity(2 * w * h);
    let row = (w + 1) as u32;
    for j in 0..h as u32 {
        for i in 0..w as u32 {
            let a = j * row + i;
            let b = a + row;
            // Counter-clockwise seen from above (+Y).
            indices.push([a, b, b + 1]);
            indices.push([a, b + 1, a + 1]);
        }
    }
    Mesh { name: "terrain".to_string(), positions, normals, indices, material, ..Default::default() }
}
