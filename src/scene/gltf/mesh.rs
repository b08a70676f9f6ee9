//! glTF meshes → trisample meshes: one per triangle primitive, with positions, normals, two uv
//! sets, vertex colours and tangents (MikkTSpace when a normal-mapped primitive has none).

use super::{Loader, MAX_COORDINATE};
use crate::scene::{generate_tangents, Mesh};
use anyhow::{bail, Result};
use glam::{Vec2, Vec3, Vec4};
use gltf::json::accessor::Type;
use gltf::json::mesh::{Mode, Primitive, Semantic};
use gltf::json::validation::Checked;

/// Triangles of a primitive's vertex (or index) sequence in `mode` (None: not triangles).
fn triangles(mode: Mode, flat: &[u32]) -> Option<Vec<[u32; 3]>> {
    match mode {
        Mode::Triangles => Some(flat.chunks_exact(3).map(|t| [t[0], t[1], t[2]]).collect()),
        // glTF: triangle i is (v_i, v_{i+1+i%2}, v_{i+2−i%2}), keeping the winding.
        Mode::TriangleStrip => Some(
            (0..flat.len().saturating_sub(2))
                .map(|i| {
                    let o = i % 2;
                    [flat[i], flat[i + 1 + o], flat[i + 2 - o]]
                })
                .collect(),
        ),
        // glTF: triangle i is (v_{i+1}, v_{i+2}, v_0).
        Mode::TriangleFan => Some((1..flat.len().saturating_sub(1)).map(|i| [flat[i], flat[i + 1], flat[0]]).collect()),
        _ => None,
    }
}

/// A primitive mode's glTF name.
fn mode_name(m: gltf::json::mesh::Mode) -> &'static str {
    use gltf::json::mesh::Mode;
    match m {
        Mode::Points => "POINTS",
        Mode::Lines => "LINES",
        Mode::LineLoop => "LINE_LOOP",
        Mode::LineStrip => "LINE_STRIP",
        Mode::Triangles => "TRIANGLES",
        Mode::TriangleStrip => "TRIANGLE_STRIP",
        Mode::TriangleFan => "TRIANGLE_FAN",
    }
}

/// The per-vertex attributes of a primitive besides its positions (each empty when absent).
struct Attributes {
    normals: Vec<Vec3>,
    uvs: Vec<Vec2>,
    uvs1: Vec<Vec2>,
    colors: Vec<Vec4>,
    tangents: Vec<Vec4>,
}

impl Loader<'_> {
    /// Reads a per-vertex attribute accessor and checks its count and finiteness.
    fn attribute<const N: usize>(&mut self, a: usize, what: &str, types: &[Type], n: usize) -> Result<Vec<[f32; N]>> {
        let v = self.buffers.read_floats::<N>(a, what, types)?;
        if v.len() != n {
            bail!("{what}: {} values for {n} positions", v.len());
        }
        if let Some(i) = v.iter().position(|x| !x.iter().all(|c| c.is_finite())) {
            bail!("{what}: value {i} is not finite ({:?})", v[i]);
        }
        Ok(v)
    }

    /// The trisample meshes of glTF mesh `m` (one per triangle primitive), converted on first use.
    pub(super) fn convert_mesh(&mut self, m: usize) -> Result<Vec<u32>> {
        if let Some(ids) = &self.mesh_map[m] {
            return Ok(ids.clone());
        }
        let root = self.root;
        let mesh = &root.meshes[m];
        let mesh_label = match &mesh.name {
            Some(name) => format!("meshes[{m}] ('{name}')"),
            None => format!("meshes[{m}]"),
        };
        if mesh.primitives.is_empty() {
            bail!("{mesh_label}: no primitives (empty geometry)");
        }
        let mut ids = Vec::new();
        for (p, prim) in mesh.primitives.iter().enumerate() {
            if let Some(out) = self.convert_primitive(m, p, prim)? {
                ids.push(self.meshes.len() as u32);
                self.meshes.push(out);
            }
        }
        self.mesh_map[m] = Some(ids.clone());
        Ok(ids)
    }

    /// meshes[`m`].primitives[`p`] as a trisample mesh; None when it is skipped (not triangles,
    /// Draco without uncompressed data, no whole triangle: each noted).
    fn convert_primitive(&mut self, m: usize, p: usize, prim: &Primitive) -> Result<Option<Mesh>> {
        let root = self.root;
        let mesh = &root.meshes[m];
        let here = format!("meshes[{m}].primitives[{p}]");
        let mode = match prim.mode {
            Checked::Valid(mode) => mode,
            Checked::Invalid => bail!("{here}: mode is not a glTF primitive mode"),
        };
        if !matches!(mode, Mode::Triangles | Mode::TriangleStrip | Mode::TriangleFan) {
            self.ignored.note(
                &format!("{} primitives skipped (only triangles are drawn)", mode_name(mode)),
                Some(here.clone()),
            );
            return Ok(None);
        }
        let Some(pos) = prim.attributes.get(&Checked::Valid(Semantic::Positions)) else {
            bail!("{here}: no POSITION attribute");
        };
        let raw_prim = &self.raw["meshes"][m]["primitives"][p];
        if raw_prim["extensions"]["KHR_draco_mesh_compression"].is_object()
            && self.raw["accessors"][pos.value()]["bufferView"].is_null()
            && self.raw["accessors"][pos.value()]["sparse"].is_null()
        {
            self.ignored.note(
                "Draco-compressed primitives without uncompressed data skipped (convert the file: see the Draco note in the docs)",
                Some(here.clone()),
            );
            return Ok(None);
        }
        let positions = self.positions(pos.value(), &here)?;
        let n = positions.len();
        let Attributes { normals, uvs, uvs1, colors, tangents } = self.attributes(prim, &here, n)?;
        for key in prim.attributes.keys() {
            if let Checked::Valid(Semantic::Colors(c)) = key {
                if *c > 0 {
                    self.ignored.note("vertex colours other than COLOR_0 ignored", Some(format!("meshes[{m}]")));
                }
            }
        }
        let indices = self.primitive_triangles(prim, mode, &here, n)?;
        if indices.is_empty() {
            self.ignored.note("primitives without a whole triangle skipped", Some(here.clone()));
            return Ok(None);
        }
        let material = match prim.material {
            Some(i) if i.value() < root.materials.len() => i.value() as u32,
            Some(i) => {
                bail!("{here}.material: material {} out of range for {} materials", i.value(), root.materials.len())
            }
            None => self.default_material(),
        };
        if prim.targets.as_ref().is_some_and(|t| !t.is_empty()) {
            self.ignored.note("morph targets ignored", Some(format!("meshes[{m}]")));
        }
        let base = mesh.name.clone().unwrap_or_else(|| format!("mesh{m}"));
        let name = if mesh.primitives.len() == 1 { base } else { format!("{base}.{p}") };
        let mut out = Mesh { name, positions, normals, indices, material, uvs, uvs1, colors, tangents: Vec::new() };
        self.attach_tangents(&mut out, tangents, &here);
        Ok(Some(out))
    }

    /// POSITION (accessor `a`), each vertex finite and within ±[`MAX_COORDINATE`].
    fn positions(&mut self, a: usize, here: &str) -> Result<Vec<Vec3>> {
        let what = format!("{here}.attributes.POSITION");
        let positions: Vec<Vec3> = self.buffers.read_vec3(a, &what)?;
        for (i, v) in positions.iter().enumerate() {
            if !v.is_finite() {
                bail!("{what}: vertex {i} is not finite ({v})");
            }
            if f64::from(v.abs().max_element()) > MAX_COORDINATE {
                bail!("{what}: vertex {i} ({v}) is beyond ±{MAX_COORDINATE:e}");
            }
        }
        Ok(positions)
    }

    /// NORMAL, TEXCOORD_0/1, COLOR_0 and TANGENT of a primitive with `n` vertices, each checked
    /// for count and finiteness.
    fn attributes(&mut self, prim: &Primitive, here: &str, n: usize) -> Result<Attributes> {
        let get = |s: Semantic| prim.attributes.get(&Checked::Valid(s)).map(|a| a.value());
        let normals = match get(Semantic::Normals) {
            Some(a) => {
                let what = format!("{here}.attributes.NORMAL");
                let v = self.buffers.read_vec3(a, &what)?;
                if v.len() != n {
                    bail!("{what}: {} normals for {n} positions", v.len());
                }
                if let Some(i) = v.iter().position(|v| !v.is_finite()) {
                    bail!("{what}: normal {i} is not finite ({})", v[i]);
                }
                v
            }
            None => Vec::new(),
        };
        let mut uv_sets = [Vec::new(), Vec::new()];
        for (k, set) in uv_sets.iter_mut().enumerate() {
            if let Some(a) = get(Semantic::TexCoords(k as u32)) {
                let what = format!("{here}.attributes.TEXCOORD_{k}");
                let v = self.buffers.read_vec2(a, &what)?;
                if v.len() != n {
                    bail!("{what}: {} uvs for {n} positions", v.len());
                }
                if let Some(i) = v.iter().position(|v| !v.is_finite()) {
                    bail!("{what}: uv {i} is not finite ({})", v[i]);
                }
                *set = v;
            }
        }
        let [uvs, uvs1] = uv_sets;
        let colors: Vec<Vec4> = match get(Semantic::Colors(0)) {
            Some(a) => self
                .attribute::<4>(a, &format!("{here}.attributes.COLOR_0"), &[Type::Vec3, Type::Vec4], n)?
                .into_iter()
                .map(|c| Vec4::from_array(c).max(Vec4::ZERO))
                .collect(),
            None => Vec::new(),
        };
        let tangents: Vec<Vec4> = match get(Semantic::Tangents) {
            Some(a) => self
                .attribute::<4>(a, &format!("{here}.attributes.TANGENT"), &[Type::Vec4], n)?
                .into_iter()
                .map(Vec4::from_array)
                .collect(),
            None => Vec::new(),
        };
        Ok(Attributes { normals, uvs, uvs1, colors, tangents })
    }

    /// The primitive's triangles in `mode`: from its indices (or, without them, its `n`
    /// vertices in order), each index in range.
    fn primitive_triangles(&mut self, prim: &Primitive, mode: Mode, here: &str, n: usize) -> Result<Vec<[u32; 3]>> {
        let flat: Vec<u32> = match prim.indices {
            Some(a) => self.buffers.read_indices(a.value(), &format!("{here}.indices"))?,
            None => (0..n as u32).collect(),
        };
        if mode == Mode::Triangles && !flat.len().is_multiple_of(3) {
            let what = if prim.indices.is_some() { "indices" } else { "vertices (non-indexed)" };
            bail!("{here}: {} {what} is not a multiple of 3 for TRIANGLES", flat.len());
        }
        if let Some(&bad) = flat.iter().find(|&&i| i as usize >= n) {
            bail!("{here}: index {bad} out of range for {n} vertices");
        }
        Ok(triangles(mode, &flat).unwrap_or_default())
    }

    /// Gives `out` tangents where its material has a normal map (the file's `tangents` are
    /// dropped otherwise).
    fn attach_tangents(&mut self, out: &mut Mesh, mut tangents: Vec<Vec4>, here: &str) {
        // A normal map needs tangents: the file's, else MikkTSpace on the map's uv set.
        let normal_map = self.materials.get(out.material as usize).and_then(|mat| mat.normal_texture);
        match normal_map {
            Some(t) => {
                let set = if t.tex_coord == 1 { &out.uvs1 } else { &out.uvs };
                if set.is_empty() {
                    self.ignored
                        .note("normal maps on primitives without the uv set they name ignored", Some(here.to_string()));
                } else if tangents.is_empty() {
                    tangents = generate_tangents(out, set);
                }
                out.tangents = tangents;
            }
            None => drop(tangents),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn strips_and_fans_keep_the_winding() {
        assert_eq!(triangles(Mode::TriangleStrip, &[0, 1, 2, 3, 4]).unwrap(), [[0, 1, 2], [1, 3, 2], [2, 3, 4]]);
        assert_eq!(triangles(Mode::TriangleFan, &[0, 1, 2, 3]).unwrap(), [[1, 2, 0], [2, 3, 0]]);
        assert!(triangles(Mode::Lines, &[0, 1]).is_none());
        assert!(triangles(Mode::TriangleStrip, &[0, 1]).unwrap().is_empty());
    }
}
