//! Camera paths: the pose of every frame of a sequence (`render`, `bench`, `view` with `--path`).
//!
//! - `still`: the scene's camera every frame.
//! - `orbit`: the eye turns about the up axis through the target (target, distance, height, up
//!   and field of view stay), [`ORBIT_DEGREES_PER_FRAME`] a frame, back and forth between
//!   ±[`ORBIT_MAX_DEGREES`]: frame k's yaw is a triangle wave 0 → +15° → −15° → 0 with a
//!   constant step, a period of 4 · 15 / 0.5 = 120 frames. At 512² this moves edges a few
//!   pixels a frame: a point at depth z behind (or in front of) the target by δ moves about
//!   θ · |δ| / z · f pixels with f = (H/2) / tan(fov/2); the Cornell box's back wall
//!   (δ = 0.56 m, z = 1.36 m, fov 39.3°, f ≈ 717 px) about 2.6 px a frame, the sky of a scene
//!   seen to the horizon about f · θ ≈ 6 px; edges at the target's depth do not move. Measured
//!   on the Cornell box (tests/motion.rs): median 1.6 px, largest 2.9 px a frame.
//! - `dolly`: the eye moves along the view direction towards the target by
//!   [`DOLLY_FRACTION_PER_FRAME`] of its initial distance a frame, up to
//!   [`DOLLY_MAX_FRACTION`] of it, then back: a triangle wave 0 → 30 % → 0, a period of 60
//!   frames (target, up and field of view stay). A point at depth z seen r pixels from the centre
//!   moves about r · Δz / z pixels: with Δz = 1 % of the distance, 2.5 px at the Cornell box's
//!   front edges (z ≈ the distance, r ≈ 250 px at 512²). Measured on the Cornell box: median
//!   1.5 px, largest 3.5 px a frame.
//! - a file of keyed poses, one key a line ([`parse_keys`] gives the format), interpolated
//!   linearly (eye, target, up — normalised —, field of view) between consecutive keys; the N
//!   frames of a sequence sample the keys' time span evenly, first key at frame 0, last key at
//!   frame N − 1. Times only order and space the keys: they are not seconds of a frame rate.
//!
//! No Vulkan here.

use super::{validate_camera, Camera};
use crate::setting::{Setting, SettingError};
use anyhow::{bail, Context, Result};
use glam::{Quat, Vec3};
use std::path::{Path, PathBuf};

/// Yaw of `orbit` per frame, degrees.
pub const ORBIT_DEGREES_PER_FRAME: f32 = 0.5;
/// `orbit` turns back at ± this many degrees.
pub const ORBIT_MAX_DEGREES: f32 = 15.0;
/// `dolly` moves this share of the initial eye–target distance per frame.
pub const DOLLY_FRACTION_PER_FRAME: f32 = 0.01;
/// `dolly` turns back after this share of the initial distance.
pub const DOLLY_MAX_FRACTION: f32 = 0.30;

/// One keyed pose of a path file.
#[derive(Clone, Debug, PartialEq)]
pub struct Key {
    pub time: f32,
    pub camera: Camera,
    /// The line of the file it came from (1-based), for messages.
    pub line: usize,
}

/// What a path does.
#[derive(Clone, Debug, PartialEq)]
pub enum PathKind {
    Still,
    Orbit,
    Dolly,
    /// Keyed poses from a file, times strictly increasing.
    Keys {
        file: PathBuf,
        keys: Vec<Key>,
    },
}

/// A camera path: the pose of frame k of N.
#[derive(Clone, Debug, PartialEq)]
pub struct CameraPath {
    pub kind: PathKind,
    /// The scene's camera: `still`, `orbit` and `dolly` start from it; a path file takes the up
    /// vector and field of view from it where a key leaves them out.
    pub base: Camera,
}

impl CameraPath {
    /// `still`, `orbit`, `dolly`, or the name of a path file (read and checked here).
    pub fn parse(spec: &str, base: &Camera) -> Result<CameraPath> {
        validate_camera(base).context("the scene's camera, which the path starts from")?;
        let kind = match spec {
            "still" => PathKind::Still,
            "orbit" => PathKind::Orbit,
            "dolly" => PathKind::Dolly,
            file => {
                let path = Path::new(file);
                let text = std::fs::read_to_string(path).with_context(|| {
                    SettingError::new(
                        Setting::CameraPath,
                        file,
                        "not still, orbit or dolly, and not a readable path file",
                    )
                })?;
                let keys = parse_keys(&text, base).with_context(|| format!("path file {}", path.display()))?;
                PathKind::Keys { file: path.to_path_buf(), keys }
            }
        };
        Ok(CameraPath { kind, base: base.clone() })
    }

    /// A path of keys given directly (the same checks as a file's).
    pub fn from_keys(keys: Vec<Key>, base: &Camera) -> Result<CameraPath> {
        check_keys(&keys)?;
        Ok(CameraPath { kind: PathKind::Keys { file: PathBuf::new(), keys }, base: base.clone() })
    }

    /// The name the path was given by (`still`, `orbit`, `dolly`, or the file).
    pub fn name(&self) -> String {
        match &self.kind {
            PathKind::Still => "still".into(),
            PathKind::Orbit => "orbit".into(),
            PathKind::Dolly => "dolly".into(),
            PathKind::Keys { file, .. } => file.display().to_string(),
        }
    }

    /// Frames after which orbit and dolly repeat (still: 1; a path file: None).
    pub fn period(&self) -> Option<usize> {
        match self.kind {
            PathKind::Still => Some(1),
            PathKind::Orbit => Some(4 * (ORBIT_MAX_DEGREES / ORBIT_DEGREES_PER_FRAME).round() as usize),
            PathKind::Dolly => Some(2 * (DOLLY_MAX_FRACTION / DOLLY_FRACTION_PER_FRAME).round() as usize),
            PathKind::Keys { .. } => None,
        }
    }

    /// The camera of frame `frame` of a sequence of `frames` (`frames` only matters for a path
    /// file, whose key span the frames sample; orbit and dolly move a fixed step a frame). A
    /// frame past the end of a path file holds its last key.
    pub fn pose(&self, frame: usize, frames: usize) -> Camera {
        let b = &self.base;
        match &self.kind {
            PathKind::Still => b.clone(),
            PathKind::Orbit => {
                let steps = (ORBIT_MAX_DEGREES / ORBIT_DEGREES_PER_FRAME).round() as usize;
                let yaw = (ORBIT_DEGREES_PER_FRAME * triangle(frame, steps, true)).to_radians();
                let eye = b.target + Quat::from_axis_angle(b.up.normalize(), yaw) * (b.eye - b.target);
                Camera { eye, ..b.clone() }
            }
            PathKind::Dolly => {
                let steps = (DOLLY_MAX_FRACTION / DOLLY_FRACTION_PER_FRAME).round() as usize;
                let share = DOLLY_FRACTION_PER_FRAME * triangle(frame, steps, false);
                Camera { eye: b.eye + (b.target - b.eye) * share, ..b.clone() }
            }
            PathKind::Keys { keys, .. } => interpolate(keys, frame, frames),
        }
    }

    /// Every pose of a sequence of `frames`, each checked (finite, eye ≠ target, up not
    /// parallel to the view, field of view in (0, 180)°): interpolating two valid keys can still
    /// put the eye on the target. The error names the frame and the keys around it.
    pub fn poses(&self, frames: usize) -> Result<Vec<Camera>> {
        if frames == 0 {
            return Err(SettingError::new(Setting::PathFrames, 0, "a path needs at least one frame").into());
        }
        (0..frames)
            .map(|k| {
                let c = self.pose(k, frames);
                validate_camera(&c).map(|()| c).with_context(|| match &self.kind {
                    PathKind::Keys { keys, .. } => {
                        let (a, b) = bracket(keys, frame_time(keys, k, frames));
                        format!(
                            "path frame {k} of {frames} (between the keys of lines {} and {})",
                            keys[a].line, keys[b].line
                        )
                    }
                    _ => format!("path frame {k} of {frames}"),
                })
            })
            .collect()
    }
}

/// A triangle wave of integer frames with `steps` steps from 0 to its peak: 0, 1, …, steps,
/// steps − 1, …, 0 and on (one-sided), or 0 … steps … −steps … 0 (symmetric).
fn triangle(frame: usize, steps: usize, symmetric: bool) -> f32 {
    if steps == 0 {
        return 0.0;
    }
    if symmetric {
        let p = frame % (4 * steps);
        let v = if p <= steps {
            p as i64
        } else if p <= 3 * steps {
            2 * steps as i64 - p as i64
        } else {
            p as i64 - 4 * steps as i64
        };
        v as f32
    } else {
        let p = frame % (2 * steps);
        (if p <= steps { p } else { 2 * steps - p }) as f32
    }
}

/// The key time of frame k of n: the keys' span sampled evenly, frame 0 at the first key.
fn frame_time(keys: &[Key], frame: usize, frames: usize) -> f32 {
    let (t0, t1) = (keys[0].time, keys[keys.len() - 1].time);
    if frames <= 1 || keys.len() == 1 {
        return t0;
    }
    let s = (frame.min(frames - 1)) as f64 / (frames - 1) as f64;
    (f64::from(t0) + (f64::from(t1) - f64::from(t0)) * s) as f32
}

/// The keys (a, b) whose times hold t (a = b at or past either end).
fn bracket(keys: &[Key], t: f32) -> (usize, usize) {
    let last = keys.len() - 1;
    if t <= keys[0].time {
        return (0, 0);
    }
    if t >= keys[last].time {
        return (last, last);
    }
    let b = keys.iter().position(|k| k.time > t).unwrap_or(last);
    (b - 1, b)
}

fn interpolate(keys: &[Key], frame: usize, frames: usize) -> Camera {
    let t = frame_time(keys, frame, frames);
    let (a, b) = bracket(keys, t);
    let (ka, kb) = (&keys[a], &keys[b]);
    if a == b {
        return ka.camera.clone();
    }
    let s = (t - ka.time) / (kb.time - ka.time);
    let (ca, cb) = (&ka.camera, &kb.camera);
    Camera {
        eye: ca.eye.lerp(cb.eye, s),
        target: ca.target.lerp(cb.target, s),
        up: ca.up.normalize().lerp(cb.up.normalize(), s).normalize_or_zero(),
        fov_y_deg: ca.fov_y_deg + (cb.fov_y_deg - ca.fov_y_deg) * s,
    }
}

/// Parses a path file. The format, one key a line:
///
/// ```text
/// # trisample camera path: time, eye x y z, target x y z, [up x y z], [fov (degrees, vertical)]
/// 0    0.278 0.273 -0.8   0.278 0.273 0   0 1 0   39.3
/// 1.5  0.400 0.273 -0.7   0.278 0.273 0
/// ```
///
/// Numbers are separated by spaces, tabs or commas; `#` starts a comment; blank lines are
/// skipped. A key has 7 numbers (time, eye, target: up and field of view from the scene's
/// camera), 8 (… and the field of view) or 11 (… up, field of view). Errors name the line:
/// a number that does not parse or is not finite (NaN, inf), another count of numbers, eye equal
/// to target, up parallel to the view direction or zero, a field of view outside (0, 180)°,
/// times that do not strictly increase, and a file without keys.
pub fn parse_keys(text: &str, base: &Camera) -> Result<Vec<Key>> {
    let mut keys = Vec::new();
    for (i, raw) in text.lines().enumerate() {
        let line = i + 1;
        let content = raw.split('#').next().unwrap_or("");
        let fields: Vec<&str> =
            content.split(|c: char| c.is_whitespace() || c == ',').filter(|f| !f.is_empty()).collect();
        if fields.is_empty() {
            continue;
        }
        let mut nums = Vec::with_capacity(fields.len());
        for (k, f) in fields.iter().enumerate() {
            let v: f32 =
                f.parse().map_err(|_| anyhow::anyhow!("line {line}: '{f}' (number {}) is not a number", k + 1))?;
            if !v.is_finite() {
                bail!("line {line}: '{f}' ({}) is not finite", field_name(k, fields.len()));
            }
            nums.push(v);
        }
        let v3 = |k: usize| Vec3::new(nums[k], nums[k + 1], nums[k + 2]);
        let camera = match nums.len() {
            7 => Camera { eye: v3(1), target: v3(4), ..base.clone() },
            8 => Camera { eye: v3(1), target: v3(4), fov_y_deg: nums[7], ..base.clone() },
            11 => Camera { eye: v3(1), target: v3(4), up: v3(7), fov_y_deg: nums[10] },
            n => bail!(
                "line {line}: {n} numbers; a key is time, eye x y z, target x y z (7), then optionally the field of view (8) or up x y z and the field of view (11)"
            ),
        };
        keys.push(Key { time: nums[0], camera, line });
    }
    check_keys(&keys)?;
    Ok(keys)
}

/// What number k of a key with n numbers stands for.
fn field_name(k: usize, n: usize) -> &'static str {
    match (k, n) {
        (0, _) => "time",
        (1..=3, _) => "eye",
        (4..=6, _) => "target",
        (7, 8) => "fov",
        (7..=9, _) => "up",
        _ => "fov",
    }
}

fn check_keys(keys: &[Key]) -> Result<()> {
    if keys.is_empty() {
        bail!("no keys: a path file needs at least one line 'time eye_x eye_y eye_z target_x target_y target_z'");
    }
    for (i, k) in keys.iter().enumerate() {
        let c = &k.camera;
        if !(k.time.is_finite()
            && c.eye.is_finite()
            && c.target.is_finite()
            && c.up.is_finite()
            && c.fov_y_deg.is_finite())
        {
            bail!("line {}: not finite", k.line);
        }
        if c.eye == c.target {
            bail!("line {}: eye equals target ({})", k.line, c.eye);
        }
        if c.up.length_squared() == 0.0 || (c.target - c.eye).cross(c.up).length_squared() == 0.0 {
            bail!("line {}: up {} is zero or parallel to the view direction", k.line, c.up);
        }
        if !(c.fov_y_deg > 0.0 && c.fov_y_deg < 180.0) {
            bail!("line {}: field of view {} is not in (0, 180) degrees", k.line, c.fov_y_deg);
        }
        if i > 0 && k.time <= keys[i - 1].time {
            bail!(
                "line {}: time {} does not increase (line {} has {}): times must be strictly increasing",
                k.line,
                k.time,
                keys[i - 1].line,
                keys[i - 1].time
            );
        }
    }
    Ok(())
}

/// Writes a sequence's numbered file name: `seq.png`, frame 7 → `seq-0007.png`.
pub fn numbered(path: &Path, frame: usize) -> PathBuf {
    let stem = path.file_stem().map(|s| s.to_string_lossy().into_owned()).unwrap_or_else(|| "frame".into());
    let name = match path.extension() {
        Some(ext) => format!("{stem}-{frame:04}.{}", ext.to_string_lossy()),
        None => format!("{stem}-{frame:04}"),
    };
    path.with_file_name(name)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scene::cornell_box;

    fn base() -> Camera {
        cornell_box().camera
    }

    fn close(a: Vec3, b: Vec3) -> bool {
        (a - b).length() < 1e-5
    }

    #[test]
    fn still_is_the_scene_camera_every_frame() {
        let p = CameraPath::parse("still", &base()).unwrap();
        for k in 0..5 {
            assert_eq!(p.pose(k, 5), base());
        }
    }

    #[test]
    fn orbit_steps_half_a_degree_about_up_and_turns_back() {
        let b = base();
        let p = CameraPath::parse("orbit", &b).unwrap();
        assert_eq!(p.pose(0, 10), b);
        let off0 = b.eye - b.target;
        let yaw = |k: usize| {
            let c = p.pose(k, 200);
            assert_eq!((c.target, c.up, c.fov_y_deg), (b.target, b.up, b.fov_y_deg));
            let off = c.eye - c.target;
            assert!((off.length() - off0.length()).abs() < 1e-5, "distance kept");
            assert!((off.y - off0.y).abs() < 1e-6, "height along up kept");
            // Signed angle about +y from the initial offset.
            off0.cross(off).y.atan2(off0.dot(off)).to_degrees()
        };
        assert!((yaw(1) - 0.5).abs() < 1e-3, "{}", yaw(1));
        assert!((yaw(30) - 15.0).abs() < 1e-3);
        assert!((yaw(31) - 14.5).abs() < 1e-3);
        assert!((yaw(90) + 15.0).abs() < 1e-3);
        assert!(yaw(120).abs() < 1e-3);
        assert_eq!(p.period(), Some(120));
        assert_eq!(p.pose(7, 10), p.pose(127, 10));
        for k in 0..240 {
            assert!(yaw(k).abs() <= 15.0 + 1e-3);
            assert!((yaw(k + 1) - yaw(k)).abs() - 0.5 < 1e-3, "a constant step");
        }
    }

    #[test]
    fn dolly_moves_along_the_view_and_back() {
        let b = base();
        let p = CameraPath::parse("dolly", &b).unwrap();
        let d0 = (b.target - b.eye).length();
        let dir = (b.target - b.eye).normalize();
        for (k, share) in [(0, 0.0), (1, 0.01), (30, 0.30), (31, 0.29), (60, 0.0), (61, 0.01)] {
            let c = p.pose(k, 100);
            assert!(close(c.eye, b.eye + dir * d0 * share), "frame {k}: {}", c.eye);
            assert_eq!((c.target, c.up, c.fov_y_deg), (b.target, b.up, b.fov_y_deg));
        }
        assert_eq!(p.period(), Some(60));
    }

    #[test]
    fn keys_interpolate_linearly_over_the_frames() {
        let b = base();
        let text = "# a path\n0 0 0 5  0 0 0\n\n2, 2,0,5, 0,0,0, 0,1,0, 60 # the end\n";
        let keys = parse_keys(text, &b).unwrap();
        assert_eq!(keys.len(), 2);
        assert_eq!((keys[0].line, keys[1].line), (2, 4));
        assert_eq!(keys[0].camera.fov_y_deg, b.fov_y_deg);
        let p = CameraPath::from_keys(keys, &b).unwrap();
        let mid = p.pose(2, 5); // t = 1
        assert!(close(mid.eye, Vec3::new(1.0, 0.0, 5.0)));
        assert!((mid.fov_y_deg - 0.5 * (b.fov_y_deg + 60.0)).abs() < 1e-4);
        assert!(close(p.pose(4, 5).eye, Vec3::new(2.0, 0.0, 5.0)));
        assert!(close(p.pose(9, 5).eye, Vec3::new(2.0, 0.0, 5.0)), "past the end: the last key");
        assert_eq!(p.pose(0, 1), p.pose(0, 7), "one frame: the first key");
        assert_eq!(p.poses(5).unwrap().len(), 5);
        // Three keys at uneven times: frame times are even, keys bracket them.
        let keys = parse_keys("0 0 0 5 0 0 0\n1 1 0 5 0 0 0\n4 4 0 5 0 0 0", &b).unwrap();
        let p = CameraPath::from_keys(keys, &b).unwrap();
        assert!(close(p.pose(1, 3).eye, Vec3::new(2.0, 0.0, 5.0)));
        // One key: a still path.
        let p = CameraPath::from_keys(parse_keys("3 0 0 5 0 0 0 30", &b).unwrap(), &b).unwrap();
        assert!(p.poses(3).unwrap().iter().all(|c| c.eye == Vec3::new(0.0, 0.0, 5.0) && c.fov_y_deg == 30.0));
    }

    #[test]
    fn bad_path_files_name_the_line() {
        let b = base();
        let err = |text: &str| format!("{:#}", parse_keys(text, &b).unwrap_err());
        let e = err("0 0 0 5 0 0 0\nnan 1 0 5 0 0 0");
        assert!(e.contains("line 2") && e.contains("time") && e.contains("not finite"), "{e}");
        let e = err("0 0 NaN 5 0 0 0");
        assert!(e.contains("line 1") && e.contains("eye"), "{e}");
        let e = err("0 0 0 5 0 0 0 0 1 0 inf");
        assert!(e.contains("line 1") && e.contains("fov"), "{e}");
        let e = err("# nothing\n\n");
        assert!(e.contains("no keys"), "{e}");
        let e = err("");
        assert!(e.contains("no keys"), "{e}");
        let e = err("0 0 0 5 0 0 0\n1 1 1 1 1 1 1");
        assert!(e.contains("line 2") && e.contains("eye equals target"), "{e}");
        let e = err("0 0 0 5 0 0 0\n\n1 0 0 5 0 0 0\n1 0 0 4 0 0 0");
        assert!(e.contains("line 4") && e.contains("does not increase") && e.contains("line 3"), "{e}");
        let e = err("0 0 0 5 0 0 0\n-1 0 0 4 0 0 0");
        assert!(e.contains("line 2") && e.contains("does not increase"), "{e}");
        let e = err("0 0 0 5 0 0");
        assert!(e.contains("line 1") && e.contains("6 numbers"), "{e}");
        let e = err("0 0 0 5 0 0 zero");
        assert!(e.contains("line 1") && e.contains("'zero'"), "{e}");
        let e = err("0 0 0 5 0 0 0 0 0 1 40");
        assert!(e.contains("line 1") && e.contains("parallel"), "{e}");
        let e = err("0 0 0 5 0 0 0 180");
        assert!(e.contains("line 1") && e.contains("field of view"), "{e}");
    }

    #[test]
    fn interpolation_through_the_target_is_an_error_naming_the_frame() {
        let b = base();
        // Eye and target swap: half way the eye sits on the target.
        let keys = parse_keys("0 0 0 5 0 0 -5\n1 0 0 -5 0 0 5", &b).unwrap();
        let p = CameraPath::from_keys(keys, &b).unwrap();
        let e = format!("{:#}", p.poses(3).unwrap_err());
        assert!(e.contains("path frame 1 of 3") && e.contains("lines 1 and 2"), "{e}");
        assert!(p.poses(2).is_ok());
        assert!(p.poses(0).is_err());
    }

    #[test]
    fn unknown_names_are_files() {
        let e = format!("{:#}", CameraPath::parse("/no/such/path.txt", &base()).unwrap_err());
        assert!(e.contains("not still, orbit or dolly"), "{e}");
    }

    #[test]
    fn numbered_names() {
        assert_eq!(numbered(Path::new("out/seq.png"), 7), PathBuf::from("out/seq-0007.png"));
        assert_eq!(numbered(Path::new("seq.exr"), 12), PathBuf::from("seq-0012.exr"));
        assert_eq!(numbered(Path::new("seq"), 0), PathBuf::from("seq-0000"));
    }
}
