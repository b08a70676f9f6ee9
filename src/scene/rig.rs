//! The default light rig, for files that bring no light of their own (most glTF sample models):
//! a sky and a key light.
//!
//! - **Sky**: radiance `horizon + (zenith − horizon)·√(ω·up)` above the horizon and `ground`
//!   below it. It is the background, and it lights diffuse surfaces: the upper hemisphere through
//!   `--light-samples` fixed directions (the same for every pixel, shadow rays included: no noise),
//!   the ground's hemisphere unshadowed (`π·ground·(1 − n·up)/2`, a stand-in for light bounced off
//!   the ground). Both are the "ambient" light that a glTF occlusion texture darkens.
//! - **Key light**: a directional light of irradiance [`KEY_IRRADIANCE`] arriving from behind the
//!   camera, [`KEY_AZIMUTH_DEG`] to its left and [`KEY_ELEVATION_DEG`] above the horizon, so the
//!   faces the camera sees are lit and the shading shows their form.
//!
//! The rig is calibrated for exposure 1 (a white surface facing the key is displayed at ~85 %);
//! the automatic exposure (`exposure.rs`) gives exactly 1 for it.

use super::{PunctualKind, PunctualLight, Scene};
use anyhow::{bail, Result};
use glam::Vec3;

/// Irradiance of the key light on a surface facing it (W/m², glTF lux).
pub const KEY_IRRADIANCE: f32 = 2.4;
pub const KEY_COLOR: Vec3 = Vec3::new(1.0, 0.95, 0.88);
/// The key light's direction: from behind the camera, this far to its left and above the horizon.
pub const KEY_AZIMUTH_DEG: f32 = 60.0;
pub const KEY_ELEVATION_DEG: f32 = 45.0;
pub const SKY_ZENITH: Vec3 = Vec3::new(0.13, 0.22, 0.48);
pub const SKY_HORIZON: Vec3 = Vec3::new(0.50, 0.56, 0.66);
pub const SKY_GROUND: Vec3 = Vec3::new(0.16, 0.145, 0.13);

/// Below the horizon the sky fades from the horizon's radiance to the ground's over this much of
/// (the sine of) the depression angle (~17°). The ground's light on surfaces uses `ground` alone.
pub const GROUND_FADE: f32 = 0.3;

/// A sky: the radiance of every direction, lighting the scene from all around.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Sky {
    pub zenith: Vec3,
    pub horizon: Vec3,
    pub ground: Vec3,
    /// World up (unit length); glTF is Y-up.
    pub up: Vec3,
    /// Rays that leave the scene see the sky; false: they see `Scene::background` (the sky still
    /// lights the scene).
    pub visible: bool,
}

impl Sky {
    /// The rig's sky, Y-up, seen as the background.
    pub fn default_sky() -> Sky {
        Sky { zenith: SKY_ZENITH, horizon: SKY_HORIZON, ground: SKY_GROUND, up: Vec3::Y, visible: true }
    }

    /// Radiance along `dir`: horizon to zenith by √(height) above the horizon; below it, the
    /// horizon fading to the ground within [`GROUND_FADE`] of height (a haze that keeps the
    /// horizon soft when the camera looks down).
    pub fn radiance(&self, dir: Vec3) -> Vec3 {
        let y = dir.normalize_or_zero().dot(self.up);
        if y >= 0.0 {
            self.horizon + (self.zenith - self.horizon) * y.sqrt()
        } else {
            let t = (-y / GROUND_FADE).min(1.0);
            self.horizon + (self.ground - self.horizon) * (t * t * (3.0 - 2.0 * t))
        }
    }

    /// Irradiance on an unoccluded surface facing up from the hemisphere above the horizon:
    /// 2π ∫₀¹ L(y)·y dy = π·(0.2·horizon + 0.8·zenith).
    pub fn irradiance_up(&self) -> Vec3 {
        std::f32::consts::PI * (0.2 * self.horizon + 0.8 * self.zenith)
    }

    pub fn scaled(mut self, k: f32) -> Sky {
        self.zenith *= k;
        self.horizon *= k;
        self.ground *= k;
        self
    }

    pub fn validate(&self) -> Result<()> {
        let ok = |v: Vec3| v.is_finite() && v.min_element() >= 0.0;
        if !(ok(self.zenith) && ok(self.horizon) && ok(self.ground)) {
            bail!("sky: radiances must be finite and non-negative: {self:?}");
        }
        if !(self.up.is_finite() && (self.up.length() - 1.0).abs() < 1e-3) {
            bail!("sky: up {} must be a unit vector", self.up);
        }
        Ok(())
    }
}

/// Which lights a frame uses (`--lights`).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, clap::ValueEnum, serde::Serialize)]
#[serde(rename_all = "lowercase")]
pub enum LightsChoice {
    /// The file's lights when it has some, else the default rig.
    #[default]
    Auto,
    /// Only the file's lights (a file without lights renders black but for its emissive surfaces).
    Scene,
    /// The default rig instead of the file's punctual lights (emissive surfaces still glow).
    Default,
    /// The file's lights and the rig, scaled to add as much light as the file's lights give.
    Both,
}

/// What rays that leave the scene see (`--background`).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub enum BackgroundChoice {
    /// The sky when the rig is used, else the file's background.
    #[default]
    Auto,
    /// The file's background (`scenes[i].extras.trisample.background`, else black).
    Scene,
    /// The rig's sky (which then also lights the scene).
    Sky,
    /// A constant radiance.
    Color(Vec3),
}

impl std::str::FromStr for BackgroundChoice {
    type Err = String;
    fn from_str(s: &str) -> std::result::Result<Self, String> {
        match s {
            "auto" => Ok(BackgroundChoice::Auto),
            "scene" => Ok(BackgroundChoice::Scene),
            "sky" => Ok(BackgroundChoice::Sky),
            "black" => Ok(BackgroundChoice::Color(Vec3::ZERO)),
            "white" => Ok(BackgroundChoice::Color(Vec3::ONE)),
            _ => {
                let parts: Vec<f32> = s
                    .split(',')
                    .map(|p| p.trim().parse::<f32>())
                    .collect::<Result<_, _>>()
                    .map_err(|_| format!("'{s}': expected auto, scene, sky, black, white or a radiance r,g,b"))?;
                match parts[..] {
                    [r, g, b] if [r, g, b].iter().all(|c| c.is_finite() && *c >= 0.0) => {
                        Ok(BackgroundChoice::Color(Vec3::new(r, g, b)))
                    }
                    _ => Err(format!("'{s}': a background radiance is three finite non-negative numbers r,g,b")),
                }
            }
        }
    }
}

/// What [`apply_lighting`] chose, for the command line and JSON.
#[derive(Clone, Debug, Default, PartialEq, serde::Serialize)]
pub struct Lighting {
    /// "scene", "default rig" or "scene + default rig".
    pub lights: String,
    /// "sky", "scene" or "r, g, b".
    pub background: String,
    /// The rig's scale (1 unless `--lights both`).
    pub rig_scale: f32,
    /// What a user should know (printed on stderr): e.g. that the file has no lights.
    pub warnings: Vec<String>,
    /// With `--lights auto` on a file with lights of its own: the share of the camera's view
    /// they light above black (the host probe of `reach.rs`); under 1 % the rig is added. None
    /// where no probe ran.
    pub own_light_reach: Option<f64>,
}

/// The file brings light: a punctual light, or an emissive material without an emissive texture
/// (a light panel; a textured emitter — a label, a screen — rarely lights a scene).
pub fn has_own_lights(scene: &Scene) -> bool {
    let used: std::collections::BTreeSet<u32> = scene.meshes.iter().map(|m| m.material).collect();
    !scene.punctual_lights.is_empty()
        || used
            .iter()
            .filter_map(|&i| scene.materials.get(i as usize))
            .any(|m| m.is_emissive() && m.emissive_texture.is_none())
}

/// The rig for `scene`'s camera: the key light and the sky.
pub fn default_rig(scene: &Scene) -> (PunctualLight, Sky) {
    let sky = Sky::default_sky();
    let up = sky.up;
    let c = &scene.camera;
    let forward = (c.target - c.eye).normalize_or_zero();
    // The view direction along the ground; looking straight down, the camera's up is "forward".
    let mut fh = forward - up * forward.dot(up);
    if fh.length_squared() < 1e-8 {
        fh = c.up - up * c.up.dot(up);
    }
    let fh = fh.normalize_or(Vec3::NEG_Z);
    let right = fh.cross(up).normalize_or(Vec3::X);
    let (az, el) = (KEY_AZIMUTH_DEG.to_radians(), KEY_ELEVATION_DEG.to_radians());
    let to_light = (-fh * az.cos() - right * az.sin()) * el.cos() + up * el.sin();
    let key = PunctualLight {
        kind: PunctualKind::Directional { direction: -to_light.normalize() },
        color: KEY_COLOR,
        intensity: KEY_IRRADIANCE,
        range: None,
    };
    (key, sky)
}

/// `--lights auto` on a file with lights of its own: those lights (`Scene`) where they reach what
/// the camera sees, else `Both` (the rig beside them, scaled to meter as they do, so exposure
/// keeps their emitters' glow in proportion), with a warning.
fn auto_with_own_lights(scene: &Scene, exposure: Option<f32>, out: &mut Lighting) -> LightsChoice {
    let exposure = exposure.unwrap_or_else(|| super::exposure::auto_exposure(scene).exposure);
    let reach = super::reach::own_light_reach(scene, exposure);
    out.own_light_reach = Some(reach);
    if reach >= super::reach::MIN_REACH {
        return LightsChoice::Scene;
    }
    out.warnings.push(format!(
        "'{}': the file's own lights reach {:.1} % of what the camera sees (an emitter enclosed by opaque \
         geometry, or lights far from the view): lit by the default rig as well; --lights scene keeps only the file's",
        scene.name,
        100.0 * reach
    ));
    LightsChoice::Both
}

/// Applies `--lights` and `--background` to a loaded scene (after the camera is final: the key
/// light follows it), for frames at auto exposure.
pub fn apply_lighting(scene: &mut Scene, lights: LightsChoice, background: BackgroundChoice) -> Lighting {
    apply_lighting_exposed(scene, lights, background, None)
}

/// [`apply_lighting`] for frames at `exposure` (`--exposure`; None: auto exposure), which
/// `--lights auto` asks its probe about.
pub fn apply_lighting_exposed(
    scene: &mut Scene,
    lights: LightsChoice,
    background: BackgroundChoice,
    exposure: Option<f32>,
) -> Lighting {
    let own = has_own_lights(scene);
    let mut out = Lighting { rig_scale: 1.0, ..Default::default() };
    let lights = match lights {
        LightsChoice::Auto if own => auto_with_own_lights(scene, exposure, &mut out),
        other => other,
    };
    // Auto is left only for a file without lights of its own (the rig alone).
    let use_rig = lights != LightsChoice::Scene;
    if lights == LightsChoice::Auto {
        out.warnings.push(format!(
            "'{}' has no lights of its own: lit by the default rig (a key light from behind the camera and a sky); --lights scene turns it off",
            scene.name
        ));
    }
    if lights == LightsChoice::Scene && !own {
        out.warnings.push(format!(
            "'{}' has no lights and --lights scene was given: the image is black except for emissive surfaces",
            scene.name
        ));
    }
    let (key, mut sky) = default_rig(scene);
    if lights == LightsChoice::Both {
        let theirs = super::exposure::meter(scene);
        let ours = super::exposure::rig_illuminance();
        if theirs > 0.0 {
            out.rig_scale = (theirs / ours) as f32;
        }
    }
    if lights == LightsChoice::Default {
        scene.punctual_lights.clear();
    }
    out.lights = match (use_rig, lights) {
        (false, _) => "scene".into(),
        (true, LightsChoice::Both) => "scene + default rig".into(),
        (true, _) => "default rig".into(),
    };
    let k = out.rig_scale;
    if use_rig {
        scene.punctual_lights.push(PunctualLight { intensity: key.intensity * k, ..key });
        sky = sky.scaled(k);
    }
    let want_sky = use_rig || background == BackgroundChoice::Sky;
    if want_sky {
        sky.visible = matches!(background, BackgroundChoice::Auto | BackgroundChoice::Sky);
        scene.sky = Some(sky);
    }
    if let BackgroundChoice::Color(c) = background {
        scene.background = c;
    }
    out.background = match (&scene.sky, background) {
        (Some(s), _) if s.visible => "sky".into(),
        (_, BackgroundChoice::Color(c)) => format!("{}, {}, {}", c.x, c.y, c.z),
        _ => "scene".into(),
    };
    out
}
