//! The two trace back-ends behind one interface: `rayquery` (BLAS per mesh + TLAS, traced with
//! `rayQueryEXT`) and `bvh` (CPU-built binned-SAH BVH, collapsed to 4 wide and traversed in the
//! compute shader).

pub mod bvh;
pub mod watertight;

use crate::gpu::{
    AccelStruct, Binding, BlasDesc, Buffer, BufferDesc, BufferUsage, Gpu, MemoryLocation, TlasDesc, TlasInstance,
};
use crate::layout::GpuTriangle;
use crate::scene::{Scene, WorldGeometry};
use crate::setting::{Setting, SettingError};
use crate::shaders::Backend;
use anyhow::Result;
use std::time::Instant;

/// A scene's acceleration structure on the GPU, for one back-end.
pub enum SceneAccel {
    RayQuery { _blases: Vec<AccelStruct>, tlas: AccelStruct },
    Bvh { nodes: Buffer, triangles: Buffer, tree: TreeStats },
}

/// How long the build took and how big it is.
#[derive(Clone, Debug, serde::Serialize)]
pub struct AccelStats {
    pub build_ms: f64,
    pub triangles: usize,
    pub nodes: usize,
    /// The binary BVH's SAH cost (`Bvh::sah_cost`); null on the ray-query back-end, whose tree
    /// the driver builds out of sight.
    pub sah_cost: Option<f64>,
    /// Nodes of the 4-wide tree the shader traverses (0 on the ray-query back-end).
    pub wide_nodes: usize,
    /// The 4-wide tree's cost in the same terms (`WideBvh::sah_cost`: a visit per wide node);
    /// null on the ray-query back-end.
    pub wide_sah_cost: Option<f64>,
    /// Where `build_ms` went on the compute back-end (null on ray query, whose build the driver
    /// does out of sight): the binary SAH build, its collapse to 4 wide, and the two uploads
    /// (the triangles written into their staging memory included). The triangles' upload runs
    /// beside the collapse and the two trees' SAH costs, so the last two parts overlap.
    pub tree_ms: Option<f64>,
    pub collapse_ms: Option<f64>,
    pub upload_ms: Option<f64>,
}

/// The sizes and costs of the compute back-end's trees.
#[derive(Clone, Copy, Debug)]
pub struct TreeStats {
    pub nodes: usize,
    pub sah_cost: f64,
    pub wide_nodes: usize,
    pub wide_sah_cost: f64,
    pub tree_ms: f64,
    pub collapse_ms: f64,
    pub upload_ms: f64,
}

impl SceneAccel {
    pub fn build(gpu: &Gpu, backend: Backend, scene: &Scene, geo: &WorldGeometry) -> Result<(SceneAccel, AccelStats)> {
        let start = Instant::now();
        let accel = match backend {
            Backend::RayQuery => build_rayquery(gpu, scene, geo)?,
            Backend::Bvh => build_bvh(gpu, geo)?,
        };
        let build_ms = start.elapsed().as_secs_f64() * 1e3;
        let triangles = geo.triangles.len();
        let stats = match &accel {
            SceneAccel::Bvh { tree: t, .. } => AccelStats {
                build_ms,
                triangles,
                nodes: t.nodes,
                sah_cost: Some(t.sah_cost),
                wide_nodes: t.wide_nodes,
                wide_sah_cost: Some(t.wide_sah_cost),
                tree_ms: Some(t.tree_ms),
                collapse_ms: Some(t.collapse_ms),
                upload_ms: Some(t.upload_ms),
            },
            SceneAccel::RayQuery { .. } => AccelStats {
                build_ms,
                triangles,
                nodes: 0,
                sah_cost: None,
                wide_nodes: 0,
                wide_sah_cost: None,
                tree_ms: None,
                collapse_ms: None,
                upload_ms: None,
            },
        };
        Ok((accel, stats))
    }

    /// The descriptor bindings a trace pass needs for this back-end, by their GLSL names
    /// (trace_rayquery.glsl, trace_bvh.glsl).
    pub fn bindings(&self) -> Vec<(&'static str, Binding<'_>)> {
        match self {
            SceneAccel::RayQuery { tlas, .. } => vec![("tlas", Binding::Accel(tlas))],
            SceneAccel::Bvh { nodes, triangles, .. } => {
                vec![("BvhNodes", Binding::Storage(nodes)), ("BvhTris", Binding::Storage(triangles))]
            }
        }
    }
}

fn build_bvh(gpu: &Gpu, geo: &WorldGeometry) -> Result<SceneAccel> {
    let ms = |t: Instant| t.elapsed().as_secs_f64() * 1e3;
    let start = Instant::now();
    let tree = bvh::build(&geo.triangles);
    let tree_ms = ms(start);
    // The triangles need only the tree's order: they are written and copied up while the tree is
    // collapsed and both trees' costs are taken, so the collapse runs on the core that waits
    // for lavapipe's copy (the parts of `build_ms` then overlap). Only one branch may touch the GPU: its
    // command pool and queue are not to be used from two threads at once.
    let usage = BufferUsage::STORAGE;
    let desc = BufferDesc::new("bvh.triangles", 0, usage, MemoryLocation::GpuOnly);
    let fill = |dst: &mut [GpuTriangle]| tree.write_gpu_triangles(&geo.triangles, &geo.flags, dst);
    let ((wide, collapse_ms, costs), (triangles, triangles_ms)) = rayon::join(
        || {
            let start = Instant::now();
            let wide = tree.wide();
            let collapse_ms = ms(start);
            let costs = (tree.sah_cost(), wide.sah_cost());
            (wide, collapse_ms, costs)
        },
        || {
            let start = Instant::now();
            (gpu.create_buffer_filled(&desc, tree.order.len(), fill), ms(start))
        },
    );
    let triangles = triangles?;
    let start = Instant::now();
    let nodes =
        gpu.create_buffer_with_data(&BufferDesc::new("bvh.nodes", 0, usage, MemoryLocation::GpuOnly), &wide.nodes)?;
    let upload_ms = triangles_ms + ms(start);
    let stats = TreeStats {
        nodes: tree.nodes.len(),
        sah_cost: costs.0,
        wide_nodes: wide.nodes.len(),
        wide_sah_cost: costs.1,
        tree_ms,
        collapse_ms,
        upload_ms,
    };
    Ok(SceneAccel::Bvh { nodes, triangles, tree: stats })
}

fn build_rayquery(gpu: &Gpu, scene: &Scene, geo: &WorldGeometry) -> Result<SceneAccel> {
    if !gpu.ray_query {
        let problem = format!(
            "device '{}' has no VK_KHR_ray_query + VK_KHR_acceleration_structure (the bvh back-end needs neither)",
            gpu.info.name
        );
        return Err(SettingError::new(Setting::Backend, "rayquery", problem).into());
    }
    let positions: Vec<Vec<[f32; 3]>> =
        scene.meshes.iter().map(|m| m.positions.iter().map(|p| p.to_array()).collect()).collect();
    let indices: Vec<Vec<u32>> = scene.meshes.iter().map(|m| m.indices.iter().flatten().copied().collect()).collect();
    let names: Vec<String> = scene.meshes.iter().enumerate().map(|(i, m)| format!("blas[{i}].{}", m.name)).collect();
    // Alpha-masked meshes are non-opaque: their hits become candidates for the shader's test.
    let blas_descs: Vec<BlasDesc> = (0..scene.meshes.len())
        .map(|i| BlasDesc {
            name: &names[i],
            positions: &positions[i],
            indices: &indices[i],
            opaque: !scene.materials.get(scene.meshes[i].material as usize).is_some_and(|m| m.is_masked()),
        })
        .collect();
    let instances: Vec<TlasInstance> = scene
        .instances
        .iter()
        .enumerate()
        .map(|(i, inst)| {
            let m = geo.instance_transform[i];
            let c = m.to_cols_array();
            // Row-major 3x4 from the column-major 4x4.
            let t = [c[0], c[4], c[8], c[12], c[1], c[5], c[9], c[13], c[2], c[6], c[10], c[14]].map(|v| v as f32);
            TlasInstance { blas: inst.mesh as usize, transform: t, custom_index: geo.instance_first[i] }
        })
        .collect();
    let (blases, tlas) = gpu.create_scene_accel(&blas_descs, &TlasDesc { name: "tlas", instances: &instances })?;
    Ok(SceneAccel::RayQuery { _blases: blases, tlas })
}
