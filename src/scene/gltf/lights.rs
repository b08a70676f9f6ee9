//! `KHR_lights_punctual`: the file's light definitions, checked once, and the lights that nodes
//! place with them (a point light at the node's world origin, a directional light along its
//! world −Z).

use super::ignored::Ignored;
use super::nodes::node_name;
use super::{Loader, MAX_COORDINATE};
use crate::scene::{PunctualKind, PunctualLight};
use anyhow::{bail, Result};
use glam::{DMat4, DVec3, Vec3};
use gltf::json::validation::Checked;
use gltf::json::Root;

/// A glTF punctual light before a node places it.
pub(super) struct LightDef {
    /// Point (or spot, drawn as a point); else directional.
    point: bool,
    color: Vec3,
    intensity: f32,
    range: Option<f32>,
}

/// `extensions.KHR_lights_punctual.lights`, each checked; spot cones are noted as ignored.
pub(super) fn convert_light_defs(root: &Root, ignored: &mut Ignored) -> Result<Vec<LightDef>> {
    use gltf::json::extensions::scene::khr_lights_punctual::Type;
    let lights = root.extensions.as_ref().and_then(|e| e.khr_lights_punctual.as_ref());
    let mut defs = Vec::new();
    for (i, light) in lights.map_or(&[][..], |l| &l.lights[..]).iter().enumerate() {
        let label = match &light.name {
            Some(name) => format!("extensions.KHR_lights_punctual.lights[{i}] ('{name}')"),
            None => format!("extensions.KHR_lights_punctual.lights[{i}]"),
        };
        let point = match light.type_ {
            Checked::Valid(Type::Point) => true,
            Checked::Valid(Type::Directional) => false,
            Checked::Valid(Type::Spot) => {
                ignored.note(
                    "spot cone ignored (spot lights drawn as point lights)",
                    Some(format!("KHR_lights_punctual.lights[{i}]")),
                );
                true
            }
            Checked::Invalid => bail!("{label}.type is not 'point', 'directional' or 'spot'"),
        };
        let color = Vec3::from_array(light.color);
        if !(color.is_finite() && color.min_element() >= 0.0) {
            bail!("{label}.color {:?} must be finite and non-negative", light.color);
        }
        let intensity = light.intensity;
        if !(intensity.is_finite() && intensity >= 0.0) {
            bail!("{label}.intensity {intensity} must be finite and non-negative");
        }
        if !(color * intensity).is_finite() {
            bail!("{label}: color × intensity overflows");
        }
        let range = match light.range {
            Some(r) if !(r.is_finite() && r > 0.0) => bail!("{label}.range {r} must be positive"),
            Some(r) if point => Some(r),
            _ => None, // directional lights have no range (the extension ignores it)
        };
        defs.push(LightDef { point, color, intensity, range });
    }
    Ok(defs)
}

impl Loader<'_> {
    /// The light `l` placed by node `n` with world transform `world`.
    pub(super) fn place_light(&self, n: usize, l: usize, world: DMat4) -> Result<PunctualLight> {
        let root = self.root;
        let Some(def) = self.light_defs.get(l) else {
            bail!(
                "nodes[{n}]: light {l} out of range for {} lights (extensions.KHR_lights_punctual.light)",
                self.light_defs.len()
            );
        };
        let kind = if def.point {
            let p = world.transform_point3(DVec3::ZERO);
            if !(p.is_finite() && p.abs().max_element() <= MAX_COORDINATE) {
                bail!(
                    "{}: light {l} lands at {p}: coordinates must be finite and within ±{MAX_COORDINATE:e}",
                    node_name(root, n)
                );
            }
            PunctualKind::Point { position: p.as_vec3() }
        } else {
            let d = world.transform_vector3(DVec3::NEG_Z).normalize_or_zero();
            if !(d.is_finite() && d != DVec3::ZERO) {
                bail!("{}: the world transform gives directional light {l} no direction", node_name(root, n));
            }
            PunctualKind::Directional { direction: d.as_vec3() }
        };
        Ok(PunctualLight { kind, color: def.color, intensity: def.intensity, range: def.range })
    }
}
