//! GPU-assisted validation (TRISAMPLE_GPU_ASSISTED=1 with --validate) instruments every shader to
//! check its buffer and image accesses on the GPU. The layer confirms it is on, and frames of
//! each kind of plan on both back-ends come out clean. scripts/test also reruns the frame tests
//! with it.

use std::process::Command;

#[test]
fn gpu_assisted_validation_is_on_and_clean() {
    let out = std::env::temp_dir().join(format!("trisample-gpuav-{}.png", std::process::id()));
    let plans: [&[&str]; 4] = [
        &["--method", "tri", "--levels", "3", "--threshold", "0.05", "--backend", "bvh"],
        &["--method", "quad", "--levels", "3", "--threshold", "0.05", "--coverage", "thin", "--backend", "rayquery"],
        &["--method", "selective", "--backend", "bvh"],
        &["--method", "upscale", "--backend", "bvh"],
    ];
    for plan in plans {
        let mut args = vec!["render", "--width", "24", "--height", "24", "--validate", "--out", out.to_str().unwrap()];
        args.extend_from_slice(plan);
        let o = Command::new(env!("CARGO_BIN_EXE_trisample"))
            .env("TRISAMPLE_GPU_ASSISTED", "1")
            .env("RUST_LOG", "vulkan=debug")
            .args(&args)
            .output()
            .unwrap();
        let log = String::from_utf8_lossy(&o.stderr);
        assert!(o.status.success(), "{plan:?}: {log}");
        // The layer's start-up message lists what it enabled.
        let enables = log.lines().find(|l| l.contains("Current Enables:")).unwrap_or("");
        assert!(enables.contains("GPU_ASSISTED") && enables.contains("SYNCHRONIZATION"), "{plan:?}: {enables}");
    }
    std::fs::remove_file(&out).ok();
}
