//! `trisample view` in a real window: the frames it presents are the renderer's frames, the
//! validation layer (with synchronization validation) stays silent, and resizing the window
//! recreates the swapchain and keeps rendering at the new size.
//!
//! A display is needed: the one in DISPLAY, else an Xvfb started here (CI's .ci/run starts no
//! X server; .ci/setup installs Xvfb).

use std::path::{Path, PathBuf};
use std::process::{Child, Command, Output, Stdio};
use std::sync::atomic::{AtomicU32, Ordering};
use std::time::{Duration, Instant};

/// The X display the tests use; an Xvfb started for it is killed on drop.
struct Display {
    name: String,
    server: Option<Child>,
}

/// Display numbers tried for our own Xvfb, from :97 up (each test takes its own).
static NEXT_DISPLAY: AtomicU32 = AtomicU32::new(97);

impl Display {
    fn open() -> Display {
        if let Some(d) = std::env::var_os("DISPLAY").filter(|d| !d.is_empty()) {
            return Display { name: d.to_string_lossy().into_owned(), server: None };
        }
        for _ in 0..20 {
            let n = NEXT_DISPLAY.fetch_add(1, Ordering::SeqCst);
            let socket = PathBuf::from(format!("/tmp/.X11-unix/X{n}"));
            if socket.exists() || Path::new(&format!("/tmp/.X{n}-lock")).exists() {
                continue; // another server has it
            }
            let spawned = Command::new("Xvfb")
                .args([&format!(":{n}"), "-screen", "0", "1024x768x24", "-nolisten", "tcp"])
                .stdout(Stdio::null())
                .stderr(Stdio::null())
                .spawn();
            let mut child = match spawned {
                Ok(c) => c,
                Err(e) if e.kind() == std::io::ErrorKind::NotFound => panic!(
                    "DISPLAY is unset and Xvfb is not installed: the viewer tests need an X server \
                     (Debian: apt-get install xvfb; .ci/setup installs it)"
                ),
                Err(e) => panic!("starting Xvfb :{n}: {e}"),
            };
            let deadline = Instant::now() + Duration::from_secs(20);
            while !socket.exists() && Instant::now() < deadline {
                if child.try_wait().ok().flatten().is_some() {
                    break; // lost a race for this number: try the next
                }
                std::thread::sleep(Duration::from_millis(20));
            }
            if socket.exists() && child.try_wait().ok().flatten().is_none() {
                return Display { name: format!(":{n}"), server: Some(child) };
            }
            let _ = child.kill();
            let _ = child.wait();
        }
        panic!("could not start Xvfb on any display from :97 up");
    }
}

impl Drop for Display {
    /// SIGTERM first, so that Xvfb removes its socket and lock file; SIGKILL if it lingers.
    fn drop(&mut self) {
        let Some(mut c) = self.server.take() else { return };
        let _ = Command::new("kill").args(["-TERM", &c.id().to_string()]).status();
        let deadline = Instant::now() + Duration::from_secs(5);
        while c.try_wait().ok().flatten().is_none() && Instant::now() < deadline {
            std::thread::sleep(Duration::from_millis(20));
        }
        let _ = c.kill();
        let _ = c.wait();
    }
}

fn trisample(display: &Display, args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_trisample"))
        .args(args)
        .env("DISPLAY", &display.name)
        .stdin(Stdio::null())
        .output()
        .expect("run trisample")
}

fn check(o: &Output, what: &str) -> String {
    let stdout = String::from_utf8_lossy(&o.stdout).into_owned();
    assert!(o.status.success(), "{what} failed ({:?}):\n{stdout}\n{}", o.status, String::from_utf8_lossy(&o.stderr));
    stdout
}

fn dir(test: &str) -> PathBuf {
    let d = Path::new(env!("CARGO_TARGET_TMPDIR")).join(format!("viewer-{test}-{}", std::process::id()));
    std::fs::create_dir_all(&d).unwrap();
    d
}

fn load(path: &Path) -> image::RgbaImage {
    image::open(path).unwrap_or_else(|e| panic!("{}: {e}", path.display())).to_rgba8()
}

/// The sizes the viewer reported, in order: (first frame at that size, [w, h]).
fn sizes(stdout: &str) -> Vec<(u64, [u32; 2])> {
    stdout
        .lines()
        .filter_map(|l| {
            let rest = l.strip_prefix("view: frame ")?;
            let (frame, size) = rest.split_once(" is ")?;
            let (w, h) = size.split_once('x')?;
            Some((frame.parse().ok()?, [w.parse().ok()?, h.parse().ok()?]))
        })
        .collect()
}

/// `trisample render` of the same frame, the reference a viewer frame must equal.
fn render_reference(display: &Display, out: &Path, size: u32, backend: &str, sampling: &[&str]) -> image::RgbaImage {
    let s = size.to_string();
    let mut args = vec!["render", "--validate", "--backend", backend, "--width", &s, "--height", &s];
    args.extend_from_slice(sampling);
    args.extend_from_slice(&["--out", out.to_str().unwrap()]);
    check(&trisample(display, &args), "render");
    load(out)
}

/// Pixels of `a` and `b` that differ.
fn differing(a: &image::RgbaImage, b: &image::RgbaImage) -> usize {
    assert_eq!(a.dimensions(), b.dimensions());
    a.pixels().zip(b.pixels()).filter(|(p, q)| p != q).count()
}

/// 30 frames in a 96x96 window, the last one written: it is the frame `render` makes with the
/// same settings at the same size. The tolerance is zero differing pixels: the window's inner
/// size (no window manager under Xvfb) is the swapchain extent, the frame is rendered at that
/// size with the scene's unmoved camera, and the written screenshot is the host image that was
/// uploaded — the same deterministic frame `render` writes. `--validate` makes the viewer exit
/// non-zero on any validation message, so success also means the layer stayed silent.
#[test]
fn view_frames_match_render_with_no_validation_messages() {
    let display = Display::open();
    let d = dir("match");
    let sampling = ["--method", "tri", "--threshold", "0.05", "--levels", "3", "--ss", "2"];
    for backend in ["rayquery", "bvh"] {
        let shot = d.join(format!("view-{backend}.png"));
        let mut args = vec!["view", "--validate", "--backend", backend, "--width", "96", "--height", "96"];
        args.extend_from_slice(&sampling);
        args.extend_from_slice(&["--frames", "30", "--screenshot", shot.to_str().unwrap()]);
        let started = Instant::now();
        let stdout = check(&trisample(&display, &args), "view");
        eprintln!("view --backend {backend}: 30 frames in {:.2} s", started.elapsed().as_secs_f64());
        assert_eq!(sizes(&stdout), vec![(1, [96, 96])], "every frame at the window's size:\n{stdout}");
        assert!(stdout.contains("view: 30 frames shown"), "{stdout}");
        let viewed = load(&shot);
        let reference = render_reference(&display, &d.join(format!("render-{backend}.png")), 96, backend, &sampling);
        assert_eq!(differing(&viewed, &reference), 0, "{backend}: the viewer's frame differs from render's");
    }
    // The traced-samples view in the window (its BGRA swapchain) is render's view too.
    let shot = d.join("view-traced.png");
    let mut args =
        vec!["view", "--validate", "--backend", "bvh", "--width", "96", "--height", "96", "--view", "traced"];
    args.extend_from_slice(&sampling);
    args.extend_from_slice(&["--frames", "5", "--screenshot", shot.to_str().unwrap()]);
    check(&trisample(&display, &args), "view --view traced");
    let traced = [&sampling[..], &["--view", "traced"]].concat();
    let reference = render_reference(&display, &d.join("render-traced.png"), 96, "bvh", &traced);
    assert_eq!(differing(&load(&shot), &reference), 0, "the viewer's traced view differs from render's");
    assert!(differing(&load(&shot), &load(&d.join("render-bvh.png"))) > 100, "the view is not the image");
}

/// The hidden `--resize-test` asks the window for 120x72, 64x100 and 80x80 in turn, each once the
/// previous size has been seen in a presented frame and held for 3 frames. The swapchain is
/// recreated each time (validation stays silent), every later frame has the new size, and the
/// last frame equals `render` at 80x80.
#[test]
fn view_survives_resizes_and_renders_at_the_new_size() {
    let display = Display::open();
    let d = dir("resize");
    let shot = d.join("view.png");
    let sampling = ["--method", "quad", "--threshold", "0.05"];
    let mut args = vec!["view", "--validate", "--width", "96", "--height", "96", "--resize-test"];
    args.extend_from_slice(&sampling);
    args.extend_from_slice(&["--frames", "40", "--screenshot", shot.to_str().unwrap()]);
    let started = Instant::now();
    let stdout = check(&trisample(&display, &args), "view --resize-test");
    eprintln!("view --resize-test: 40 frames in {:.2} s", started.elapsed().as_secs_f64());
    let seen = sizes(&stdout);
    let order: Vec<[u32; 2]> = seen.iter().map(|s| s.1).collect();
    assert_eq!(order, vec![[96, 96], [120, 72], [64, 100], [80, 80]], "sizes in order:\n{stdout}");
    let last_change = seen.last().unwrap().0;
    assert!(last_change < 40, "frames {last_change}..40 are 80x80");
    assert!(stdout.contains("view: 40 frames shown, last 80x80"), "{stdout}");
    let viewed = load(&shot);
    assert_eq!(viewed.dimensions(), (80, 80));
    let reference = render_reference(&display, &d.join("render.png"), 80, "auto", &sampling);
    assert_eq!(differing(&viewed, &reference), 0, "the frame after the resizes differs from render's");
}

/// `view --path orbit --path-frames 4` for 6 frames shows poses 0, 1, 2, 3, 0, 1 (it loops): the
/// last frame equals `render --path orbit --path-frames 4`'s frame 1 at the same size (zero
/// differing pixels, as above), with validation silent.
#[test]
fn view_plays_a_camera_path_looping() {
    let display = Display::open();
    let d = dir("path");
    let shot = d.join("view.png");
    let sampling = ["--method", "tri", "--threshold", "0.05"];
    let mut args =
        vec!["view", "--validate", "--width", "64", "--height", "64", "--path", "orbit", "--path-frames", "4"];
    args.extend_from_slice(&sampling);
    args.extend_from_slice(&["--frames", "6", "--screenshot", shot.to_str().unwrap()]);
    let stdout = check(&trisample(&display, &args), "view --path");
    assert!(stdout.contains("view: 6 frames shown"), "{stdout}");
    let seq = d.join("seq.png");
    let mut args =
        vec!["render", "--validate", "--width", "64", "--height", "64", "--path", "orbit", "--path-frames", "4"];
    args.extend_from_slice(&sampling);
    args.extend_from_slice(&["--out", seq.to_str().unwrap()]);
    check(&trisample(&display, &args), "render --path");
    let viewed = load(&shot);
    assert_eq!(differing(&viewed, &load(&d.join("seq-0001.png"))), 0, "the 6th frame is pose 1");
    assert_ne!(differing(&viewed, &load(&d.join("seq-0000.png"))), 0, "the path moved the camera");
}
