//! Cameras: the perspective camera a node places (eye at its origin, looking down its −Z with
//! +Y up), which one the scene gets ([`super::LoadOptions::camera`], else the first perspective
//! one met), and the framing camera for a file without one.

use super::nodes::node_name;
use super::{LoadOptions, Loader};
use crate::scene::Camera;
use anyhow::{bail, Result};
use glam::{DMat4, DVec3, Vec3};
use gltf::json::camera::Type as CameraType;
use gltf::json::validation::Checked;
use gltf::json::Root;

impl Loader<'_> {
    /// The scene's camera and where it came from: `options.camera` (which a node of the scene
    /// must place), else the first perspective camera of `camera_nodes` (camera, node, world
    /// transform, in walk order), else a framing camera for the world bounds `lo`..`hi`.
    pub(super) fn choose_camera(
        &mut self,
        options: &LoadOptions,
        camera_nodes: &[(usize, usize, DMat4)],
        lo: DVec3,
        hi: DVec3,
    ) -> Result<(Camera, String)> {
        let root = self.root;
        let is_perspective = |c: usize| root.cameras[c].type_ == Checked::Valid(CameraType::Perspective);
        let chosen = match options.camera {
            Some(c) => {
                if c >= root.cameras.len() {
                    let list: Vec<String> =
                        root.cameras.iter().enumerate().map(|(i, cam)| describe_camera(i, cam)).collect();
                    bail!(
                        "camera {c} out of range: the file has {} cameras{}{}",
                        root.cameras.len(),
                        if list.is_empty() { "" } else { ": " },
                        list.join(", ")
                    );
                }
                let Some(&found) = camera_nodes.iter().find(|(cam, _, _)| *cam == c) else {
                    bail!("cameras[{c}]: no node of the scene uses it, so it has no position");
                };
                Some(found)
            }
            None => {
                for &(c, n, _) in camera_nodes.iter().filter(|(c, _, _)| !is_perspective(*c)) {
                    self.ignored.note("orthographic cameras ignored", Some(format!("cameras[{c}] at nodes[{n}]")));
                }
                camera_nodes.iter().copied().find(|(c, _, _)| is_perspective(*c))
            }
        };
        match chosen {
            Some((c, n, world)) => {
                let cam = camera_from_node(root, c, n, world)?;
                let label = root.cameras[c].name.as_deref().map_or(String::new(), |s| format!(" '{s}'"));
                Ok((cam, format!("cameras[{c}]{label} at nodes[{n}]")))
            }
            None => Ok((framing_camera(lo, hi), "default framing camera".to_string())),
        }
    }
}

/// cameras[`c`] as node `n` (world transform `world`) places it.
fn camera_from_node(root: &Root, c: usize, n: usize, world: DMat4) -> Result<Camera> {
    let cam = &root.cameras[c];
    match cam.type_ {
        Checked::Valid(CameraType::Perspective) => {}
        Checked::Valid(CameraType::Orthographic) => {
            bail!("cameras[{c}]: orthographic cameras are not supported (only perspective)")
        }
        Checked::Invalid => bail!("cameras[{c}].type is not 'perspective' or 'orthographic'"),
    }
    let Some(p) = &cam.perspective else {
        bail!("cameras[{c}]: type 'perspective' but no perspective object");
    };
    let yfov = p.yfov;
    if !(yfov.is_finite() && yfov > 0.0 && f64::from(yfov) < std::f64::consts::PI) {
        bail!("cameras[{c}].perspective.yfov {yfov} is not in (0, π) radians");
    }
    let eye = world.transform_point3(DVec3::ZERO);
    let forward = world.transform_vector3(DVec3::NEG_Z);
    let up = world.transform_vector3(DVec3::Y);
    if !(eye.is_finite() && forward.cross(up).length() > 0.0) {
        bail!("{} (cameras[{c}]): the node's world transform gives no view direction", node_name(root, n));
    }
    // glTF has no target point: put one along the view direction, far enough from the eye that
    // f32 rounding of eye and target does not bend the direction.
    let reach = eye.abs().max_element().max(1.0);
    Ok(Camera {
        eye: eye.as_vec3(),
        target: (eye + forward.normalize() * reach).as_vec3(),
        up: up.normalize().as_vec3(),
        fov_y_deg: f64::from(yfov).to_degrees() as f32,
    })
}

/// The framing camera's view: from the front-right (azimuth from +Z towards +X) and above.
pub const FRAMING_AZIMUTH_DEG: f64 = 30.0;
pub const FRAMING_ELEVATION_DEG: f64 = 20.0;
pub const FRAMING_FOV_DEG: f64 = 45.0;
/// A scene whose bounding box is at most this high for its width is a ground-plane scene.
pub const FLAT_SCENE: f64 = 0.3;
/// The share of a ground-plane scene's width (about its centre) that the framing fits.
pub const FLAT_FIT: f64 = 0.6;

/// Looks at the box's centre from the elevated front-right diagonal, just far enough that its
/// eight corners fit a square view of [`FRAMING_FOV_DEG`] with a 5 % margin (wider images see
/// more at the sides). For a ground-plane scene (box height at most [`FLAT_SCENE`] of its width)
/// only the central [`FLAT_FIT`] of its width is fitted, and the view is then raised until that
/// part's nearest corner touches the bottom margin, so the floor fills the lower part of the
/// image (running out of it at the bottom and sides) and the sky shows above it.
pub(crate) fn framing_camera(lo: DVec3, hi: DVec3) -> Camera {
    let center = (lo + hi) * 0.5;
    let (az, el) = (FRAMING_AZIMUTH_DEG.to_radians(), FRAMING_ELEVATION_DEG.to_radians());
    let to_eye = DVec3::new(az.sin() * el.cos(), el.sin(), az.cos() * el.cos());
    let forward = -to_eye;
    let right = forward.cross(DVec3::Y).normalize();
    let up = right.cross(forward);
    let tan = (FRAMING_FOV_DEG.to_radians() * 0.5).tan() * 0.95;
    let size = hi - lo;
    let flat = size.y <= FLAT_SCENE * size.x.max(size.z);
    // A ground plane extends past the view: only its central part is fitted.
    let extent = if flat { DVec3::new(FLAT_FIT, 1.0, FLAT_FIT) } else { DVec3::ONE };
    let corners: Vec<DVec3> = (0..8)
        .map(|i| {
            let c = DVec3::new(
                if i & 1 == 0 { lo.x } else { hi.x },
                if i & 2 == 0 { lo.y } else { hi.y },
                if i & 4 == 0 { lo.z } else { hi.z },
            );
            (c - center) * extent
        })
        .collect();
    // A corner r (relative to the centre) at depth D + r·forward from the eye fits when
    // |r·right| and |r·up| are within tan·depth: D >= |r·x| / tan − r·forward.
    let mut distance: f64 = 0.0;
    for r in &corners {
        distance = distance.max(r.dot(right).abs().max(r.dot(up).abs()) / tan - r.dot(forward));
    }
    let radius = (hi - lo).length() * 0.5;
    // A point-sized scene still gets a camera in front of it; never inside the box.
    let distance = if radius > 0.0 { distance.max(radius * 1.05) } else { 1.0 };
    let mut eye = center + to_eye * distance;
    let mut target = center;
    if radius > 0.0 && flat {
        // Raise the camera (along its up) by the most that keeps every corner above the bottom
        // margin: corner i stays when its height r·up − s is at least −tan × its depth.
        let s = corners.iter().map(|r| r.dot(up) + tan * (distance + r.dot(forward))).fold(f64::INFINITY, f64::min);
        if s.is_finite() && s > 0.0 {
            eye += up * s;
            target += up * s;
        }
    }
    Camera { eye: eye.as_vec3(), target: target.as_vec3(), up: Vec3::Y, fov_y_deg: FRAMING_FOV_DEG as f32 }
}

/// cameras[`i`] in one line, as [`super::Loaded::cameras`] lists it.
pub(super) fn describe_camera(i: usize, c: &gltf::json::Camera) -> String {
    let name = c.name.as_deref().map_or(String::new(), |n| format!(" '{n}'"));
    match (&c.type_, &c.perspective) {
        (Checked::Valid(CameraType::Perspective), Some(p)) => {
            format!("cameras[{i}]{name} (perspective, yfov {:.1}°)", f64::from(p.yfov).to_degrees())
        }
        (Checked::Valid(CameraType::Orthographic), _) => format!("cameras[{i}]{name} (orthographic, not supported)"),
        _ => format!("cameras[{i}]{name} (malformed)"),
    }
}
