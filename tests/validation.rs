//! The validation checks can see a message: every GPU test demands zero messages, and that means
//! something only if a message, when there is one, is counted and fails the run. A deliberately
//! invalid call (the validation self-test) shows each link: the layer reports it, the log counts
//! it, the tests' renderer guard fails on it, and `render --validate` and `bench --validate` exit
//! with an error.

mod common;

use std::process::{Command, Output};
use trisample::gpu::{Gpu, GpuDesc};
use trisample::render::{BackendChoice, Renderer};
use trisample::scene::cornell_box;

fn self_test_desc() -> GpuDesc {
    GpuDesc { validate: true, validation_self_test: true, ..Default::default() }
}

#[test]
fn a_deliberately_invalid_call_is_counted() {
    let gpu = Gpu::new(&self_test_desc()).expect("a device with the validation layer");
    let log = gpu.validation();
    assert!(log.count() >= 1, "the invalid call was not counted");
    let messages = log.messages();
    assert!(messages.iter().any(|m| m.contains("VUID-VkBufferCreateInfo")), "{messages:#?}");
    // The same device without the self-test says nothing, so the count above is the call's.
    let clean = Gpu::new(&GpuDesc { validate: true, ..Default::default() }).unwrap();
    assert_eq!(clean.validation().count(), 0, "{:#?}", clean.validation().messages());
}

#[test]
fn the_tests_renderer_guard_fails_on_a_message() {
    let r = Renderer::new(&self_test_desc(), BackendChoice::Bvh, cornell_box()).unwrap();
    let guarded = common::Checked(r);
    let dropped = std::panic::catch_unwind(std::panic::AssertUnwindSafe(move || drop(guarded)));
    assert!(dropped.is_err(), "dropping a renderer with a validation message did not fail");
}

#[test]
fn the_self_test_without_the_layer_is_refused() {
    let desc = GpuDesc { validation_self_test: true, ..Default::default() };
    let err = Gpu::new(&desc).err().expect("refused");
    // The library names the setting, the command line the flag.
    let (said, cli) = (err.to_string(), trisample::cli::describe_error(&err));
    assert!(said.starts_with("validation: off, but the validation self-test"), "{said}");
    assert!(cli.starts_with("--validate: off, but the validation self-test"), "{cli}");
}

fn trisample(args: &[&str], self_test: bool) -> Output {
    let mut cmd = Command::new(env!("CARGO_BIN_EXE_trisample"));
    if self_test {
        cmd.env("TRISAMPLE_VALIDATION_SELF_TEST", "1");
    }
    cmd.args(args).output().expect("run trisample")
}

fn assert_fails_on_validation(o: &Output, what: &str) {
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(1), "{what}: {err}");
    assert!(err.contains("the validation layer reported") && !err.contains("panicked"), "{what}: {err}");
}

#[test]
fn render_and_bench_with_validate_fail_on_a_message() {
    let dir = std::env::temp_dir().join(format!("trisample-validation-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let png = dir.join("x.png");
    let render = ["render", "--backend", "bvh", "--width", "16", "--height", "16", "--validate", "--out"];
    let mut args = render.to_vec();
    args.push(png.to_str().unwrap());
    // Clean, the command succeeds: the failure below is the provoked message's.
    let o = trisample(&args, false);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert_fails_on_validation(&trisample(&args, true), "render --validate");
    let (out, cache) = (dir.join("bench"), dir.join("cache"));
    let bench = [
        "bench",
        "--backend",
        "bvh",
        "--width",
        "16",
        "--height",
        "16",
        "--frames",
        "1",
        "--warmup",
        "0",
        "--reference-ss",
        "2",
        "--thresholds",
        "0.05",
        "--quiet",
        "--validate",
        "--out-dir",
        out.to_str().unwrap(),
        "--cache-dir",
        cache.to_str().unwrap(),
    ];
    assert_fails_on_validation(&trisample(&bench, true), "bench --validate");
    assert_fails_on_validation(&trisample(&["info", "--validate"], true), "info --validate");
    std::fs::remove_dir_all(&dir).ok();
}
