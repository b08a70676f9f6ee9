//! The node hierarchy: checked to be a forest, walked from the scene's roots with transforms
//! (matrix or TRS) composed parent → child in f64, placing meshes (once per
//! `EXT_mesh_gpu_instancing` instance), cameras and lights; then every placed vertex is checked
//! against [`MAX_COORDINATE`] in world space.

use super::{Loader, MAX_COORDINATE};
use crate::scene::{Mesh, PunctualLight};
use anyhow::{anyhow, bail, Result};
use glam::{DMat4, DQuat, DVec3};
use gltf::json::accessor::Type;
use gltf::json::Root;

/// A mesh placement found while walking the hierarchy.
pub(super) struct Placed {
    pub node: usize,
    pub mesh: u32,
    pub world: DMat4,
}

/// What walking a scene's hierarchy found, in walk order.
pub(super) struct Walk {
    pub placed: Vec<Placed>,
    /// (camera, node, world transform) of each node that names a camera.
    pub cameras: Vec<(usize, usize, DMat4)>,
    pub lights: Vec<PunctualLight>,
}

impl Loader<'_> {
    /// Walks the hierarchy below `roots` (iteratively: a deep chain of nodes must not overflow
    /// the stack), converting each mesh on first use.
    pub(super) fn walk(&mut self, roots: &[usize]) -> Result<Walk> {
        let root = self.root;
        let mut walk = Walk { placed: Vec::new(), cameras: Vec::new(), lights: Vec::new() };
        let mut stack: Vec<(usize, DMat4)> = roots.iter().rev().map(|&n| (n, DMat4::IDENTITY)).collect();
        while let Some((n, parent)) = stack.pop() {
            let node = &root.nodes[n]; // in range: check_hierarchy / scene_roots
            let world = parent * local_transform(n, node)?;
            if !world.is_finite() {
                bail!("{}: the composed world transform is not finite", node_name(root, n));
            }
            if let Some(mesh) = node.mesh {
                self.place_mesh(n, mesh.value(), world, &mut walk.placed)?;
            }
            if let Some(cam) = node.camera {
                let c = cam.value();
                if c >= root.cameras.len() {
                    bail!("nodes[{n}].camera: camera {c} out of range for {} cameras", root.cameras.len());
                }
                walk.cameras.push((c, n, world));
            }
            if let Some(light) = node.extensions.as_ref().and_then(|e| e.khr_lights_punctual.as_ref()) {
                walk.lights.push(self.place_light(n, light.light.value(), world)?);
            }
            for child in node.children.iter().flatten().rev() {
                stack.push((child.value(), world));
            }
        }
        Ok(walk)
    }

    /// Places glTF mesh `m` (each of its kept primitives) at node `n`, whose world transform is
    /// `world`: once, or once per `EXT_mesh_gpu_instancing` instance.
    fn place_mesh(&mut self, n: usize, m: usize, world: DMat4, placed: &mut Vec<Placed>) -> Result<()> {
        let root = self.root;
        if m >= root.meshes.len() {
            bail!("nodes[{n}].mesh: mesh {m} out of range for {} meshes", root.meshes.len());
        }
        if root.nodes[n].skin.is_some() {
            self.ignored.note("skins ignored (meshes drawn in their bind pose)", Some(format!("nodes[{n}]")));
        }
        let ids = self.convert_mesh(m)?;
        let transforms = self.instancing(n)?;
        for local in transforms.as_deref().unwrap_or(&[DMat4::IDENTITY]) {
            let w = world * *local;
            if !w.is_finite() {
                bail!("nodes[{n}].extensions.EXT_mesh_gpu_instancing: an instance transform is not finite");
            }
            for &mesh in &ids {
                placed.push(Placed { node: n, mesh, world: w });
            }
        }
        Ok(())
    }

    /// `nodes[n].extensions.EXT_mesh_gpu_instancing`: one local transform per instance
    /// (translation × rotation × scale from its accessors), or None without the extension.
    fn instancing(&mut self, n: usize) -> Result<Option<Vec<DMat4>>> {
        let ext = &self.raw["nodes"][n]["extensions"]["EXT_mesh_gpu_instancing"];
        if !ext.is_object() {
            return Ok(None);
        }
        let here = format!("nodes[{n}].extensions.EXT_mesh_gpu_instancing");
        let attrs = &ext["attributes"];
        let accessor = |key: &str| -> Result<Option<usize>> {
            match &attrs[key] {
                serde_json::Value::Null => Ok(None),
                v => v
                    .as_u64()
                    .map(|a| Some(a as usize))
                    .ok_or_else(|| anyhow!("{here}.attributes.{key} is not an accessor index")),
            }
        };
        let (t, r, s) = (accessor("TRANSLATION")?, accessor("ROTATION")?, accessor("SCALE")?);
        let translation = match t {
            Some(a) => {
                Some(self.buffers.read_floats::<3>(a, &format!("{here}.attributes.TRANSLATION"), &[Type::Vec3])?)
            }
            None => None,
        };
        let rotation = match r {
            Some(a) => Some(self.buffers.read_floats::<4>(a, &format!("{here}.attributes.ROTATION"), &[Type::Vec4])?),
            None => None,
        };
        let scale = match s {
            Some(a) => Some(self.buffers.read_floats::<3>(a, &format!("{here}.attributes.SCALE"), &[Type::Vec3])?),
            None => None,
        };
        let counts: Vec<usize> =
            [translation.as_ref().map(Vec::len), rotation.as_ref().map(Vec::len), scale.as_ref().map(Vec::len)]
                .into_iter()
                .flatten()
                .collect();
        let Some(&count) = counts.first() else {
            bail!("{here}: no TRANSLATION, ROTATION or SCALE attribute");
        };
        if counts.iter().any(|&c| c != count) {
            bail!("{here}: the attributes have different counts {counts:?}");
        }
        let mut out = Vec::with_capacity(count);
        for i in 0..count {
            let t = translation.as_ref().map_or(DVec3::ZERO, |v| DVec3::from_array(v[i].map(f64::from)));
            let q = rotation.as_ref().map_or(DQuat::IDENTITY, |v| DQuat::from_array(v[i].map(f64::from)));
            let s = scale.as_ref().map_or(DVec3::ONE, |v| DVec3::from_array(v[i].map(f64::from)));
            if !(t.is_finite() && s.is_finite() && q.is_finite() && q.length() > 0.0) {
                bail!("{here}: instance {i} has a non-finite translation or scale, or a zero rotation");
            }
            out.push(DMat4::from_scale_rotation_translation(s, q.normalize(), t));
        }
        Ok(Some(out))
    }
}

/// A node as error messages name it: `nodes[3] ('arm')`, or `nodes[3]` when it has no name.
pub(super) fn node_name(root: &Root, n: usize) -> String {
    match root.nodes.get(n).and_then(|node| node.name.as_deref()) {
        Some(name) => format!("nodes[{n}] ('{name}')"),
        None => format!("nodes[{n}]"),
    }
}

/// Checks that nodes form a forest: child indices in range, one parent each, no cycles.
/// Returns each node's parent.
pub(super) fn check_hierarchy(root: &Root) -> Result<Vec<Option<usize>>> {
    let count = root.nodes.len();
    let mut parent: Vec<Option<usize>> = vec![None; count];
    for (i, node) in root.nodes.iter().enumerate() {
        for (k, child) in node.children.iter().flatten().enumerate() {
            let c = child.value();
            if c >= count {
                bail!("nodes[{i}].children[{k}]: node {c} out of range for {count} nodes");
            }
            if c == i {
                bail!("nodes[{i}].children[{k}]: the node is its own child");
            }
            if let Some(p) = parent[c] {
                bail!("nodes[{c}] is a child of both nodes[{p}] and nodes[{i}] (glTF nodes must form a tree)");
            }
            parent[c] = Some(i);
        }
    }
    // With one parent each, a cycle shows as a walk up the parents that meets itself.
    let mut state = vec![0u8; count]; // 0 unseen, 1 on the current walk, 2 known to reach a root
    for start in 0..count {
        let mut walk = Vec::new();
        let mut x = start;
        loop {
            match state[x] {
                2 => break,
                1 => bail!("nodes[{x}]: the node hierarchy has a cycle through this node"),
                _ => {}
            }
            state[x] = 1;
            walk.push(x);
            match parent[x] {
                Some(p) => x = p,
                None => break,
            }
        }
        for w in walk {
            state[w] = 2;
        }
    }
    Ok(parent)
}

/// A node's local transform: its matrix, or translation × rotation × scale.
fn local_transform(n: usize, node: &gltf::json::Node) -> Result<DMat4> {
    let f = |v: &[f32]| v.iter().all(|x| x.is_finite());
    if let Some(m) = &node.matrix {
        if !f(m) {
            bail!("nodes[{n}].matrix is not finite");
        }
        return Ok(DMat4::from_cols_array(&m.map(f64::from)));
    }
    let t = node.translation.unwrap_or([0.0; 3]);
    let r = node.rotation.as_ref().map_or([0.0, 0.0, 0.0, 1.0], |q| q.0);
    let s = node.scale.unwrap_or([1.0; 3]);
    if !f(&t) {
        bail!("nodes[{n}].translation is not finite");
    }
    if !f(&s) {
        bail!("nodes[{n}].scale is not finite");
    }
    let q = DQuat::from_array(r.map(f64::from));
    if !f(&r) || q.length() == 0.0 {
        bail!("nodes[{n}].rotation {r:?} is not a rotation quaternion");
    }
    let t = DVec3::from_array(t.map(f64::from));
    let s = DVec3::from_array(s.map(f64::from));
    Ok(DMat4::from_scale_rotation_translation(s, q.normalize(), t))
}

/// World-space bounds of every placement, checking the coordinate limit after each node's
/// transform.
pub(super) fn world_bounds(root: &Root, meshes: &[Mesh], placed: &[Placed]) -> Result<(DVec3, DVec3)> {
    let (mut lo, mut hi) = (DVec3::splat(f64::INFINITY), DVec3::splat(f64::NEG_INFINITY));
    for p in placed {
        let mesh = &meshes[p.mesh as usize];
        for (i, v) in mesh.positions.iter().enumerate() {
            let w = p.world.transform_point3(v.as_dvec3());
            let within = w.is_finite() && w.abs().max_element() <= MAX_COORDINATE;
            if !within {
                bail!(
                    "{}: mesh '{}' position {i} lands at {w} in world space: coordinates must be finite and within ±{MAX_COORDINATE:e}",
                    node_name(root, p.node),
                    mesh.name
                );
            }
            lo = lo.min(w);
            hi = hi.max(w);
        }
    }
    Ok((lo, hi))
}
