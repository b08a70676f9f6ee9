//! Tangents for normal maps when a glTF primitive has none: MikkTSpace (as glTF asks), from the
//! positions, the normals (the flat face normal where the mesh has none) and the uv set that the
//! normal map reads.

use super::Mesh;
use bevy_mikktspace::{Geometry, TangentSpace};
use glam::{Vec2, Vec3, Vec4};

struct Input<'a> {
    mesh: &'a Mesh,
    uvs: &'a [Vec2],
    out: Vec<Vec4>,
}

impl Input<'_> {
    fn vertex(&self, face: usize, vert: usize) -> usize {
        self.mesh.indices[face][vert] as usize
    }
}

impl Geometry for Input<'_> {
    fn num_faces(&self) -> usize {
        self.mesh.indices.len()
    }

    fn num_vertices_of_face(&self, _face: usize) -> usize {
        3
    }

    fn position(&self, face: usize, vert: usize) -> [f32; 3] {
        self.mesh.positions[self.vertex(face, vert)].to_array()
    }

    fn normal(&self, face: usize, vert: usize) -> [f32; 3] {
        match self.mesh.normals.get(self.vertex(face, vert)) {
            Some(n) => n.to_array(),
            None => {
                let [a, b, c] = self.mesh.indices[face].map(|i| self.mesh.positions[i as usize]);
                (b - a).cross(c - a).normalize_or_zero().to_array()
            }
        }
    }

    fn tex_coord(&self, face: usize, vert: usize) -> [f32; 2] {
        self.uvs.get(self.vertex(face, vert)).copied().unwrap_or(Vec2::ZERO).to_array()
    }

    fn set_tangent(&mut self, tangent_space: Option<TangentSpace>, face: usize, vert: usize) {
        let v = self.vertex(face, vert);
        if let Some(ts) = tangent_space {
            let t = Vec4::from_array(ts.tangent_encoded());
            if t.is_finite() && t.truncate() != Vec3::ZERO {
                self.out[v] = t;
            }
        }
    }
}

/// Per-vertex tangents (xyz, w = bitangent sign) of `mesh` for the uv set `uvs` (one per
/// position). A vertex that no face gives a tangent keeps (1, 0, 0, 1); where faces sharing a
/// vertex disagree (mirrored uvs on one vertex), the last face's tangent is kept.
pub fn generate_tangents(mesh: &Mesh, uvs: &[Vec2]) -> Vec<Vec4> {
    let mut input = Input { mesh, uvs, out: vec![Vec4::new(1.0, 0.0, 0.0, 1.0); mesh.positions.len()] };
    // The crate's error type has no variants: generation cannot fail.
    let _ = bevy_mikktspace::generate_tangents(&mut input);
    input.out
}
