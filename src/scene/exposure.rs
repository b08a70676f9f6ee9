//! Automatic exposure (`render` without `--exposure`): an incident-light meter.
//!
//! glTF's light units are photometric and trisample reads them as they are: a directional light's
//! intensity is an illuminance (lux), a point or spot light's a luminous intensity (candela), an
//! emissive surface's `emissiveFactor × emissiveStrength` a luminance (nits). So radiance comes out
//! in nits, and a scene lit by a 6830-lux Blender sun is ~2300× brighter than one lit by the
//! default rig. A camera meters that: the meter here measures the illuminance E that a small
//! white card facing each light would receive (unshadowed), at 27 points of a 3×3×3 grid inside
//! the scene's bounds (at ¼, ½ and ¾ of each side), and takes their geometric mean:
//!
//! - a directional light gives its illuminance;
//! - a point light `I·window(d)/d²` (d at least 1 % of the bounds' diagonal);
//! - an emissive triangle of luminance L (its factor × the mean of its emissive texture) and area
//!   A gives `L·A·cos θ/d²` on its emitting side (both for a doubleSided material; d² at least A);
//! - a sky gives its irradiance on a surface facing up.
//!
//! With `r = E_rig / E`, where `E_rig` is what the same meter reads for the default light rig (the
//! rig is calibrated for exposure 1), the exposure is
//!
//! - `r` when the scene is brighter than the rig (r < 1): a 6830-lux sun is exposed down to the
//!   rig's level, whatever units its lights are in;
//! - 1 when it is up to [`DIM_TOLERANCE`]× dimmer: a dim interior stays as its author lit it (the
//!   Cornell box meters 2.7× dimmer than the rig and keeps exposure 1);
//! - `r / DIM_TOLERANCE` when it is dimmer still: brought up to that tolerance.
//!
//! The rule is continuous, and a rig-lit scene gets exactly 1.

use super::rig::{Sky, KEY_COLOR, KEY_IRRADIANCE};
use super::{PunctualKind, Scene};
use glam::{DVec3, Vec3};
use std::collections::HashMap;

/// The meter's reading and the exposure chosen from it.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize)]
pub struct Exposure {
    /// Linear scale before the tone curve.
    pub exposure: f32,
    /// The metered illuminance (geometric mean over the grid; luminance-weighted, glTF lux).
    pub illuminance: f64,
    /// What the meter reads for the default rig (the illuminance that exposure 1 is meant for).
    pub reference: f64,
}

fn luminance(c: Vec3) -> f64 {
    f64::from(c.dot(Vec3::new(0.2126, 0.7152, 0.0722)))
}

/// The meter's reading of the default rig (the same everywhere: its lights are at infinity).
pub fn rig_illuminance() -> f64 {
    luminance(KEY_COLOR * KEY_IRRADIANCE) + luminance(Sky::default_sky().irradiance_up())
}

fn srgb_to_linear(c: u8) -> f32 {
    let c = f32::from(c) / 255.0;
    if c <= 0.04045 {
        c / 12.92
    } else {
        ((c + 0.055) / 1.055).powf(2.4)
    }
}

/// World-space bounds of the placed triangles.
fn bounds(scene: &Scene) -> Option<(DVec3, DVec3)> {
    let (mut lo, mut hi) = (DVec3::splat(f64::INFINITY), DVec3::splat(f64::NEG_INFINITY));
    for inst in &scene.instances {
        let Some(mesh) = scene.meshes.get(inst.mesh as usize) else { continue };
        let m = inst.transform.as_dmat4();
        for p in &mesh.positions {
            let w = m.transform_point3(p.as_dvec3());
            lo = lo.min(w);
            hi = hi.max(w);
        }
    }
    (lo.cmple(hi).all()).then_some((lo, hi))
}

struct Emitter {
    centre: DVec3,
    normal: DVec3,
    area: f64,
    luminance: f64,
    both_sides: bool,
}

/// Most emissive triangles the meter visits (a larger set is subsampled evenly).
const MAX_EMITTERS: usize = 20_000;

fn emitters(scene: &Scene) -> Vec<Emitter> {
    let mut texture_mean: HashMap<u32, f64> = HashMap::new();
    let mut mean_of = |t: u32| -> f64 {
        *texture_mean.entry(t).or_insert_with(|| {
            let Some(tex) = scene.textures.get(t as usize) else { return 1.0 };
            let n = (tex.rgba8.len() / 4).max(1);
            let sum: f64 = tex
                .rgba8
                .chunks_exact(4)
                .map(|p| luminance(Vec3::new(srgb_to_linear(p[0]), srgb_to_linear(p[1]), srgb_to_linear(p[2]))))
                .sum();
            sum / n as f64
        })
    };
    let mut out = Vec::new();
    for inst in &scene.instances {
        let Some(mesh) = scene.meshes.get(inst.mesh as usize) else { continue };
        let Some(mat) = scene.materials.get(mesh.material as usize) else { continue };
        if !mat.is_emissive() {
            continue;
        }
        let lum = luminance(mat.emittance) * mat.emissive_texture.map_or(1.0, |t| mean_of(t.texture));
        let m = inst.transform.as_dmat4();
        let normal_m = m.inverse().transpose();
        for tri in &mesh.indices {
            let p = tri.map(|i| m.transform_point3(mesh.positions[i as usize].as_dvec3()));
            let c = (p[1] - p[0]).cross(p[2] - p[0]);
            let area = 0.5 * c.length();
            if area.is_nan() || area <= 0.0 {
                continue;
            }
            let mut n = c / (2.0 * area);
            // One-sided unless doubleSided: the side the vertex normals point to.
            if let Some(vn) = mesh.normals.get(tri[0] as usize) {
                if normal_m.transform_vector3(vn.as_dvec3()).dot(n) < 0.0 {
                    n = -n;
                }
            }
            let centre = (p[0] + p[1] + p[2]) / 3.0;
            out.push(Emitter { centre, normal: n, area, luminance: lum, both_sides: mat.double_sided });
        }
    }
    if out.len() > MAX_EMITTERS {
        let stride = out.len().div_ceil(MAX_EMITTERS);
        let kept: Vec<Emitter> = out.into_iter().step_by(stride).collect();
        return kept.into_iter().map(|e| Emitter { area: e.area * stride as f64, ..e }).collect();
    }
    out
}

/// The metered illuminance of `scene` (0 when nothing lights it).
pub fn meter(scene: &Scene) -> f64 {
    let Some((lo, hi)) = bounds(scene) else { return 0.0 };
    let diag = (hi - lo).length();
    let d_min = (0.01 * diag).max(1e-6);
    let emitters = emitters(scene);
    let sky = scene.sky.map_or(0.0, |s| luminance(s.irradiance_up()));
    let mut log_sum = 0.0;
    let mut lit = 0usize;
    for i in 0..27 {
        let f = DVec3::new([0.25, 0.5, 0.75][i % 3], [0.25, 0.5, 0.75][(i / 3) % 3], [0.25, 0.5, 0.75][i / 9]);
        let p = lo + (hi - lo) * f;
        let mut e = sky;
        for l in &scene.punctual_lights {
            let power = luminance(l.power());
            match l.kind {
                PunctualKind::Directional { .. } => e += power,
                PunctualKind::Point { position } => {
                    let d = (position.as_dvec3() - p).length().max(d_min);
                    e += power * l.range_window(d) / (d * d);
                }
            }
        }
        for em in &emitters {
            let w = p - em.centre;
            let d2 = w.length_squared().max(em.area);
            let cos = em.normal.dot(w) / d2.sqrt();
            let cos = if em.both_sides { cos.abs() } else { cos };
            if cos > 0.0 {
                e += em.luminance * em.area * cos / d2;
            }
        }
        if e > 0.0 && e.is_finite() {
            log_sum += e.ln();
            lit += 1;
        }
    }
    if lit == 0 {
        return 0.0;
    }
    (log_sum / lit as f64).exp()
}

/// How much dimmer than the default rig a scene may meter and keep exposure 1.
pub const DIM_TOLERANCE: f64 = 3.0;

/// The exposure for `scene` from r = [`rig_illuminance`] / [`meter`] (module docs); 1 when
/// nothing lights it.
pub fn auto_exposure(scene: &Scene) -> Exposure {
    let reference = rig_illuminance();
    let illuminance = meter(scene);
    let exposure = if illuminance > 0.0 {
        let r = reference / illuminance;
        (if r < 1.0 {
            r
        } else if r <= DIM_TOLERANCE {
            1.0
        } else {
            r / DIM_TOLERANCE
        }) as f32
    } else {
        1.0
    };
    let exposure = if exposure.is_finite() && exposure > 0.0 { exposure.clamp(1e-9, 1e9) } else { 1.0 };
    Exposure { exposure, illuminance, reference }
}
