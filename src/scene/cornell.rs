//! The Cornell box: the measured geometry published by the Cornell Program of Computer Graphics
//! (millimetres, converted to metres), with the reflectances and light radiance commonly used by
//! physically based renderers for it (as in Bitterli's and Mitsuba's Cornell box scenes).

use super::{Camera, Instance, Material, Mesh, Scene};
use glam::{Mat4, Vec3};

const MM: f32 = 0.001;

/// Quads as four corners in the published order (millimetres).
type Quad = [[f32; 3]; 4];

const FLOOR: Quad = [[552.8, 0.0, 0.0], [0.0, 0.0, 0.0], [0.0, 0.0, 559.2], [549.6, 0.0, 559.2]];
const CEILING: Quad = [[556.0, 548.8, 0.0], [556.0, 548.8, 559.2], [0.0, 548.8, 559.2], [0.0, 548.8, 0.0]];
const BACK_WALL: Quad = [[549.6, 0.0, 559.2], [0.0, 0.0, 559.2], [0.0, 548.8, 559.2], [556.0, 548.8, 559.2]];
const GREEN_WALL: Quad = [[0.0, 0.0, 559.2], [0.0, 0.0, 0.0], [0.0, 548.8, 0.0], [0.0, 548.8, 559.2]];
const RED_WALL: Quad = [[552.8, 0.0, 0.0], [549.6, 0.0, 559.2], [556.0, 548.8, 559.2], [556.0, 548.8, 0.0]];
/// The light sits 0.5 mm below the ceiling (the published data puts it in the ceiling's plane,
/// which would make the two surfaces fight).
const LIGHT: Quad = [[343.0, 548.3, 227.0], [343.0, 548.3, 332.0], [213.0, 548.3, 332.0], [213.0, 548.3, 227.0]];
const SHORT_BLOCK: [Quad; 5] = [
    [[130.0, 165.0, 65.0], [82.0, 165.0, 225.0], [240.0, 165.0, 272.0], [290.0, 165.0, 114.0]],
    [[290.0, 0.0, 114.0], [290.0, 165.0, 114.0], [240.0, 165.0, 272.0], [240.0, 0.0, 272.0]],
    [[130.0, 0.0, 65.0], [130.0, 165.0, 65.0], [290.0, 165.0, 114.0], [290.0, 0.0, 114.0]],
    [[82.0, 0.0, 225.0], [82.0, 165.0, 225.0], [130.0, 165.0, 65.0], [130.0, 0.0, 65.0]],
    [[240.0, 0.0, 272.0], [240.0, 165.0, 272.0], [82.0, 165.0, 225.0], [82.0, 0.0, 225.0]],
];
const TALL_BLOCK: [Quad; 5] = [
    [[423.0, 330.0, 247.0], [265.0, 330.0, 296.0], [314.0, 330.0, 456.0], [472.0, 330.0, 406.0]],
    [[423.0, 0.0, 247.0], [423.0, 330.0, 247.0], [472.0, 330.0, 406.0], [472.0, 0.0, 406.0]],
    [[472.0, 0.0, 406.0], [472.0, 330.0, 406.0], [314.0, 330.0, 456.0], [314.0, 0.0, 456.0]],
    [[314.0, 0.0, 456.0], [314.0, 330.0, 456.0], [265.0, 330.0, 296.0], [265.0, 0.0, 296.0]],
    [[265.0, 0.0, 296.0], [265.0, 330.0, 296.0], [423.0, 330.0, 247.0], [423.0, 0.0, 247.0]],
];

const WHITE: Vec3 = Vec3::new(0.725, 0.71, 0.68);
const RED: Vec3 = Vec3::new(0.63, 0.065, 0.05);
const GREEN: Vec3 = Vec3::new(0.14, 0.45, 0.091);
const LIGHT_RADIANCE: Vec3 = Vec3::new(17.0, 12.0, 4.0);

/// The built-in Cornell box, camera looking in through the open side.
pub fn cornell_box() -> Scene {
    let mut light = Material::diffuse("light", Vec3::splat(0.78));
    light.emittance = LIGHT_RADIANCE;
    let materials = vec![
        Material::diffuse("white", WHITE),
        Material::diffuse("red", RED),
        Material::diffuse("green", GREEN),
        light,
    ];
    let meshes = vec![
        quads_mesh("floor", &[FLOOR], 0),
        quads_mesh("ceiling", &[CEILING], 0),
        quads_mesh("back_wall", &[BACK_WALL], 0),
        quads_mesh("red_wall", &[RED_WALL], 1),
        quads_mesh("green_wall", &[GREEN_WALL], 2),
        quads_mesh("short_block", &SHORT_BLOCK, 0),
        quads_mesh("tall_block", &TALL_BLOCK, 0),
        light_mesh(),
    ];
    let instances = (0..meshes.len() as u32).map(|mesh| Instance { mesh, transform: Mat4::IDENTITY }).collect();
    Scene {
        textures: Vec::new(),
        name: "cornell".to_string(),
        meshes,
        instances,
        materials,
        camera: Camera {
            eye: Vec3::new(278.0, 273.0, -800.0) * MM,
            target: Vec3::new(278.0, 273.0, 0.0) * MM,
            up: Vec3::Y,
            // Published: 35 mm focal length, 25 mm film: 2·atan(12.5 / 35).
            fov_y_deg: 2.0 * (12.5f32 / 35.0).atan().to_degrees(),
        },
        background: Vec3::ZERO,
        punctual_lights: Vec::new(),
        sky: None,
    }
}

fn quads_mesh(name: &str, quads: &[Quad], material: u32) -> Mesh {
    let mut positions = Vec::new();
    let mut indices = Vec::new();
    for q in quads {
        let base = positions.len() as u32;
        positions.extend(q.iter().map(|p| Vec3::from_array(*p) * MM));
        indices.push([base, base + 1, base + 2]);
        indices.push([base, base + 2, base + 3]);
    }
    Mesh { name: name.to_string(), positions, normals: Vec::new(), indices, material, ..Default::default() }
}

/// The light emits downwards only, so it carries explicit normals.
fn light_mesh() -> Mesh {
    let mut mesh = quads_mesh("light", &[LIGHT], 3);
    mesh.normals = vec![Vec3::NEG_Y; 4];
    mesh
}
