//! Nothing depends on the subgroup size lavapipe happens to have. The refinement and the
//! selective mask compact their lists with subgroup ballots; GPUs run 32- or 64-wide subgroups
//! where lavapipe runs 8. LP_NATIVE_VECTOR_WIDTH=128 makes lavapipe's subgroups 4 wide, so the
//! same frames rendered at both widths must be the same image with the same ray count.

use std::path::Path;
use std::process::Command;

fn trisample(args: &[&str], vector_width: Option<&str>) -> std::process::Output {
    let mut cmd = Command::new(env!("CARGO_BIN_EXE_trisample"));
    if let Some(w) = vector_width {
        cmd.env("LP_NATIVE_VECTOR_WIDTH", w);
    }
    let o = cmd.args(args).output().expect("run trisample");
    assert!(o.status.success(), "{args:?}: {}", String::from_utf8_lossy(&o.stderr));
    o
}

fn json(o: &std::process::Output) -> serde_json::Value {
    serde_json::from_slice(&o.stdout).expect("one JSON object")
}

/// The chosen device's subgroup size under `vector_width`, and whether it is lavapipe.
fn subgroup_size(vector_width: Option<&str>) -> (u64, bool) {
    let v = json(&trisample(&["info", "--json"], vector_width));
    let dev = &v["devices"][v["chosen"].as_u64().unwrap() as usize];
    (dev["subgroup_size"].as_u64().unwrap(), dev["name"].as_str().unwrap().contains("llvmpipe"))
}

/// The PNG bytes and the ray count of one frame.
fn frame(dir: &Path, name: &str, sampling: &[&str], vector_width: Option<&str>) -> (Vec<u8>, u64) {
    let out = dir.join(format!("{name}-{}.png", vector_width.unwrap_or("default")));
    let mut args =
        vec!["render", "--width", "48", "--height", "40", "--validate", "--json", "--out", out.to_str().unwrap()];
    args.extend_from_slice(sampling);
    let v = json(&trisample(&args, vector_width));
    (std::fs::read(&out).unwrap(), v["rays"].as_u64().unwrap())
}

#[test]
fn frames_do_not_depend_on_the_subgroup_size() {
    let (default, lavapipe) = subgroup_size(None);
    let (narrow, _) = subgroup_size(Some("128"));
    if !lavapipe {
        eprintln!("not lavapipe: LP_NATIVE_VECTOR_WIDTH changes nothing here (subgroup size {default})");
        return;
    }
    assert_ne!(default, narrow, "LP_NATIVE_VECTOR_WIDTH=128 should change lavapipe's subgroup size");
    let dir = std::env::temp_dir().join(format!("trisample-subgroups-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let cases: [(&str, &[&str]); 4] = [
        ("tri", &["--method", "tri", "--levels", "3", "--threshold", "0.05"]),
        ("quad-flags", &["--method", "quad", "--levels", "3", "--threshold", "0.05", "--trace-mode", "flags"]),
        ("quad-thin", &["--method", "quad", "--levels", "3", "--threshold", "0.05", "--coverage", "thin"]),
        ("selective", &["--method", "selective", "--selective-samples", "8"]),
    ];
    for (name, sampling) in cases {
        let (png_a, rays_a) = frame(&dir, name, sampling, None);
        let (png_b, rays_b) = frame(&dir, name, sampling, Some("128"));
        assert_eq!(rays_a, rays_b, "{name}: rays at subgroup size {default} and {narrow}");
        assert!(png_a == png_b, "{name}: images differ at subgroup size {default} and {narrow}");
    }
    std::fs::remove_dir_all(&dir).ok();
}
