//! `scripts/measure`, the script a borrowed GPU runs for its few minutes, works end to end before
//! it gets there: its dry run (the quick set's commands at 32x32, one frame) writes every step's
//! output and one archive to send back, and a failing step makes it exit 1 with the archive
//! still written.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

fn measure(bin: &str, dir: &Path) -> Output {
    Command::new("bash")
        .arg("scripts/measure")
        .arg("dry")
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .env("TRISAMPLE_BIN", bin)
        .env("TRISAMPLE_MEASURE_DIR", dir)
        .output()
        .expect("run scripts/measure")
}

/// The one archive under `dir` and what it lists.
fn archive(dir: &Path) -> (PathBuf, String) {
    let tars: Vec<PathBuf> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.to_string_lossy().ends_with(".tar.gz"))
        .collect();
    assert_eq!(tars.len(), 1, "{tars:?}");
    let list = Command::new("tar").arg("tzf").arg(&tars[0]).output().expect("tar");
    (tars[0].clone(), String::from_utf8_lossy(&list.stdout).into_owned())
}

#[test]
fn the_dry_run_writes_every_step_and_one_archive() {
    let dir = std::env::temp_dir().join(format!("trisample-measure-{}", std::process::id()));
    let o = measure(env!("CARGO_BIN_EXE_trisample"), &dir);
    let log = String::from_utf8_lossy(&o.stdout);
    assert!(o.status.success(), "{log}\n{}", String::from_utf8_lossy(&o.stderr));
    let (tar, list) = archive(&dir);
    assert!(log.contains(&format!("send back {}", tar.display())), "{log}");
    for file in [
        "info.txt",
        "info-json.txt",
        "backends.txt",
        "overhead.txt",
        "bench/results.json",
        "temporal-still-cornell/cornell/temporal.json",
        "provenance.txt",
    ] {
        assert!(list.lines().any(|l| l.ends_with(file)), "{file} missing from the archive:\n{list}");
    }
    assert!(!list.contains("failed.txt") && !list.contains("timed-out.txt"), "{list}");
    std::fs::remove_dir_all(&dir).ok();

    // A binary that fails every step: exit 1, the failures recorded, the archive still written.
    let dir = dir.with_extension("failing");
    let o = measure("/bin/false", &dir);
    assert_eq!(o.status.code(), Some(1), "{}", String::from_utf8_lossy(&o.stdout));
    let (_, list) = archive(&dir);
    assert!(list.contains("failed.txt"), "{list}");
    std::fs::remove_dir_all(&dir).ok();
}
