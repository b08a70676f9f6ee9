//! Fuzz target: arbitrary bytes through everything a scene file reaches before the GPU.
//!
//! The bytes are loaded twice with `load_slice`, once as a `.gltf` (JSON, or GLB when the magic
//! says so) and once as a `.glb` (the magic required); whatever loads is validated, described
//! (`scene-info`'s statistics), flattened to world triangles and given a CPU BVH, which one ray
//! down the camera's view direction then traverses. Every stage must either succeed or return
//! an error: a panic, an overflow (debug assertions are on), an out-of-bounds access, a hang or
//! a huge allocation is a finding.
//!
//! External buffer URIs resolve against a directory that does not exist, so no input reads the
//! machine's files (an absolute URI still could; the loader bounds what it reads).
//!
//! See docs/FUZZING.md.

#![no_main]

use libfuzzer_sys::fuzz_target;
use std::path::Path;
use trisample::accel::bvh;
use trisample::scene::{load_slice, LoadOptions, Loaded, ShadingFeatures, WorldGeometry};

/// Inputs whose instances add up to more world triangles than this are skipped after loading
/// (the loader's own cost is bounded by the input's size; the BVH build's is not).
const MAX_WORLD_TRIANGLES: usize = 100_000;

fuzz_target!(|data: &[u8]| {
    let base_dir = Path::new("/nonexistent/trisample-fuzz");
    for expect_glb in [false, true] {
        let Ok(loaded) = load_slice(data, expect_glb, base_dir, "fuzz", &LoadOptions::default()) else {
            continue;
        };
        exercise(&loaded);
        // The file's last camera, by index, as `--camera N` would pick it.
        if let Some(last) = loaded.cameras.len().checked_sub(1) {
            let options = LoadOptions { camera: Some(last), ..Default::default() };
            if let Ok(loaded) = load_slice(data, expect_glb, base_dir, "fuzz", &options) {
                exercise(&loaded);
            }
        }
    }
});

fn exercise(loaded: &Loaded) {
    let scene = &loaded.scene;
    // load_slice validates; a loaded scene must pass again unchanged.
    scene.validate().expect("a loaded scene passes Scene::validate");
    let info = loaded.info();
    std::hint::black_box(info.to_string());
    std::hint::black_box(ShadingFeatures::of(scene));

    let world_triangles: usize =
        scene.instances.iter().map(|i| scene.meshes.get(i.mesh as usize).map_or(0, |m| m.indices.len())).sum();
    if world_triangles > MAX_WORLD_TRIANGLES {
        return;
    }
    let geo = WorldGeometry::from_scene(scene);
    assert_eq!(geo.triangles.len(), world_triangles);
    assert!(
        geo.triangles.iter().flatten().all(|p| p.is_finite()),
        "a validated scene flattens to finite camera-relative triangles"
    );
    assert!(geo.normals.iter().flatten().all(|n| n.is_finite()), "flattened normals are finite");
    let tree = bvh::build(&geo.triangles);
    assert!(tree.depth() <= bvh::MAX_DEPTH);
    assert_eq!(tree.order.len(), geo.triangles.len());
    let cam = &scene.camera;
    let dir = (cam.target - cam.eye).normalize_or_zero();
    let origin = geo.to_local(cam.eye);
    std::hint::black_box(tree.intersect(&geo.triangles, origin, dir, f32::MAX));
}
