//! Punctual lights (glTF `KHR_lights_punctual`): point and directional lights, in glTF's
//! photometric units read as radiometric ones in trisample's linear RGB.
//!
//! # Radiometric conventions
//!
//! - **Point**: `color × intensity` is a radiant intensity I (glTF: candela; here W·sr⁻¹ per
//!   channel). The irradiance it gives a surface at distance r, at angle θ between the surface
//!   normal and the direction to the light, is E = I·cos θ / r².
//! - **Directional**: `color × intensity` is the irradiance E⊥ on a plane facing the light (glTF:
//!   lux; here W·m⁻²). A surface at angle θ receives E = E⊥·cos θ.
//! - `range` (point lights only; glTF ignores it for directional ones) applies glTF's recommended
//!   window: I/r² is multiplied by clamp(1 − (r/range)⁴, 0, 1)², zero at and beyond the range.
//!
//! A Lambertian surface of albedo ρ adds ρ/π · E to its outgoing radiance; a glossy one adds its
//! GGX BRDF · E. Each light costs one shadow ray per shaded point (hard shadows: a punctual light
//! has no area to sample).

use glam::Vec3;

/// Where a punctual light is, or where it shines.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum PunctualKind {
    /// Emits in every direction from `position` (world space).
    Point { position: Vec3 },
    /// Infinitely far away; light travels along `direction` (world space, need not be unit
    /// length, must be non-zero).
    Directional { direction: Vec3 },
}

/// A point or directional light.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PunctualLight {
    pub kind: PunctualKind,
    /// Linear RGB colour, multiplied by `intensity`.
    pub color: Vec3,
    /// Point: radiant intensity (W/sr, glTF candela); directional: irradiance (W/m², glTF lux).
    pub intensity: f32,
    /// Point lights: the distance at which the light has faded to zero (glTF's window); `None`:
    /// no cutoff. Ignored for directional lights.
    pub range: Option<f32>,
}

impl PunctualLight {
    pub fn point(position: Vec3, color: Vec3, intensity: f32) -> Self {
        PunctualLight { kind: PunctualKind::Point { position }, color, intensity, range: None }
    }

    pub fn directional(direction: Vec3, color: Vec3, intensity: f32) -> Self {
        PunctualLight { kind: PunctualKind::Directional { direction }, color, intensity, range: None }
    }

    /// `color × intensity`: per-channel intensity (point) or irradiance (directional).
    pub fn power(&self) -> Vec3 {
        self.color * self.intensity
    }

    /// glTF's range window at `distance` from a point light (module docs): 1 without a range.
    /// The host's twin of shade.glsl's, for the exposure meter and the reach probe.
    pub fn range_window(&self, distance: f64) -> f64 {
        self.range.map_or(1.0, |r| {
            let x = distance / f64::from(r);
            (1.0 - x.powi(4)).clamp(0.0, 1.0).powi(2)
        })
    }

    /// Checks what the renderer relies on; the error names `punctual_lights[i]`.
    pub fn validate(&self, i: usize) -> anyhow::Result<()> {
        let at = format!("punctual_lights[{i}]");
        if !(self.color.is_finite() && self.color.min_element() >= 0.0) {
            anyhow::bail!("{at}: colour {} must be finite and non-negative", self.color);
        }
        if !(self.intensity.is_finite() && self.intensity >= 0.0) {
            anyhow::bail!("{at}: intensity {} must be finite and non-negative", self.intensity);
        }
        if !self.power().is_finite() {
            anyhow::bail!("{at}: colour × intensity overflows");
        }
        if let Some(r) = self.range {
            if !(r.is_finite() && r > 0.0) {
                anyhow::bail!("{at}: range {r} must be finite and positive");
            }
        }
        match self.kind {
            PunctualKind::Point { position } if !position.is_finite() => {
                anyhow::bail!("{at}: position {position} is not finite")
            }
            PunctualKind::Directional { direction }
                if !(direction.is_finite() && direction.normalize_or_zero() != Vec3::ZERO) =>
            {
                anyhow::bail!("{at}: direction {direction} must be finite and non-zero")
            }
            _ => Ok(()),
        }
    }
}
