//! Scene choice on the command line: the built-in Cornell box, or a glTF file with a camera by
//! index or given by eye, target and field of view; which lights and background it gets.

use crate::image_io::Rgba8Image;
use crate::scene::{
    apply_lighting_exposed, auto_exposure, cornell_box, describe_file, load_scene_with, BackgroundChoice, Lighting,
    LightsChoice, LoadOptions, Loaded, Scene, ShadingFeatures,
};
use anyhow::{bail, Result};
use clap::Args;
use glam::Vec3;
use std::path::PathBuf;

#[derive(Args, Debug, Clone, Default)]
pub struct SceneArgs {
    /// A glTF 2.0 scene (.gltf or .glb); default: the built-in Cornell box.
    #[arg(long)]
    pub scene: Option<PathBuf>,
    /// Use the file's camera with this index (glTF `cameras[N]`).
    #[arg(long)]
    pub camera: Option<usize>,
    /// Load the file's scene with this index (glTF `scenes[N]`); default: its `scene`, else 0.
    #[arg(long)]
    pub scene_index: Option<usize>,
    /// Camera position "x,y,z" (overrides the scene's camera).
    #[arg(long, value_parser = parse_vec3, allow_hyphen_values = true)]
    pub look_from: Option<Vec3>,
    /// Point the camera looks at "x,y,z".
    #[arg(long, value_parser = parse_vec3, allow_hyphen_values = true)]
    pub look_at: Option<Vec3>,
    /// Vertical field of view in degrees.
    #[arg(long)]
    pub fov: Option<f32>,
    /// Lights: the file's (scene), the default rig of key light and sky (default), both, or auto
    /// (the file's when it has any, else the rig).
    #[arg(long, value_enum, default_value = "auto")]
    pub lights: LightsChoice,
    /// What rays that leave the scene see: auto (the sky when the rig lights the scene, else the
    /// file's background), scene, sky, black, white or a radiance r,g,b.
    #[arg(long, default_value = "auto", value_parser = parse_background)]
    pub background: BackgroundChoice,
}

fn parse_background(s: &str) -> std::result::Result<BackgroundChoice, String> {
    s.parse()
}

fn parse_vec3(s: &str) -> std::result::Result<Vec3, String> {
    let parts: Vec<&str> = s.split(',').map(str::trim).collect();
    let [x, y, z] = parts[..] else { return Err(format!("'{s}': expected three comma-separated numbers x,y,z")) };
    let num = |t: &str| t.parse::<f32>().map_err(|e| format!("'{t}' in '{s}': {e}"));
    let v = Vec3::new(num(x)?, num(y)?, num(z)?);
    if !v.is_finite() {
        return Err(format!("'{s}': coordinates must be finite"));
    }
    Ok(v)
}

impl SceneArgs {
    /// Loads the scene, applies the camera overrides, then the lights and background choice, for
    /// frames at auto exposure.
    pub fn load(&self) -> Result<Loaded> {
        self.load_exposed(None)
    }

    /// [`SceneArgs::load`] for frames at `exposure` (`--exposure`; None: auto), which
    /// `--lights auto` asks whether the file's lights reach the view at.
    pub fn load_exposed(&self, exposure: Option<f32>) -> Result<Loaded> {
        let mut loaded = match &self.scene {
            Some(path) => load_scene_with(path, &LoadOptions { camera: self.camera, scene: self.scene_index })?,
            None => {
                if self.camera.is_some() {
                    bail!("--camera needs --scene: the built-in Cornell box has one camera");
                }
                if self.scene_index.is_some() {
                    bail!("--scene-index needs --scene: the built-in Cornell box is one scene");
                }
                let scene = cornell_box();
                Loaded {
                    scene,
                    ignored: Vec::new(),
                    cameras: vec!["built-in".into()],
                    camera_source: "built-in Cornell box camera".into(),
                    lighting: Default::default(),
                }
            }
        };
        let cam = &mut loaded.scene.camera;
        if let Some(eye) = self.look_from {
            cam.eye = eye;
        }
        if let Some(target) = self.look_at {
            cam.target = target;
        }
        if let Some(fov) = self.fov {
            cam.fov_y_deg = fov;
        }
        if self.look_from.is_some() || self.look_at.is_some() {
            // Keep the scene's up unless it is now parallel to the view direction.
            let dir = (cam.target - cam.eye).normalize_or_zero();
            if dir.cross(cam.up).length_squared() < 1e-12 {
                cam.up = if dir.cross(Vec3::Y).length_squared() > 1e-12 { Vec3::Y } else { Vec3::Z };
            }
            loaded.camera_source = "--look-from/--look-at".into();
        }
        loaded.scene.validate()?;
        // Last: the key light follows the final camera.
        loaded.lighting = apply_lighting_exposed(&mut loaded.scene, self.lights, self.background, exposure);
        loaded.scene.validate()?;
        Ok(loaded)
    }

    /// [`SceneArgs::load_exposed`]'s scene; what the user should know (no lights of its own, features
    /// ignored) goes to stderr.
    pub fn load_scene(&self, exposure: Option<f32>) -> Result<Scene> {
        let loaded = self.load_exposed(exposure)?;
        report(&loaded);
        Ok(loaded.scene)
    }
}

/// The exposure of a command's frames: `given` (--exposure), else the scene's metered one (auto
/// exposure, README "Exposure"), said on stderr when it is not 1.
pub fn choose_exposure(given: Option<f32>, scene: &Scene) -> f32 {
    if let Some(e) = given {
        return e;
    }
    let exposure = auto_exposure(scene);
    if exposure.illuminance <= 0.0 {
        eprintln!("warning: nothing lights the scene: exposure 1");
    } else if (exposure.exposure - 1.0).abs() > 1e-3 {
        eprintln!(
            "exposure: auto {:.4} (the scene's lights meter {:.4} lux, the default rig {:.3}; --exposure sets it)",
            exposure.exposure, exposure.illuminance, exposure.reference
        );
    }
    exposure.exposure
}

/// A display value at or under which a pixel counts as black: 2 % of white, about where sRGB's
/// tone curve leaves what a monitor shows as black.
const BLACK_LEVEL: u8 = 5;

/// A warning when nearly the whole frame (99 % of its pixels) is black under the file's own
/// lights alone: they light little of what the camera sees, as when the only emitter sits inside
/// a closed, opaque shell (the meter, which ignores occlusion, then still finds light).
pub fn dark_frame_warning(image: &Rgba8Image, lighting: &Lighting, name: &str) -> Option<String> {
    let black = image.pixels.iter().filter(|p| p[..3].iter().all(|&c| c <= BLACK_LEVEL)).count();
    let share = black as f64 / image.pixels.len().max(1) as f64;
    (lighting.lights == "scene" && share >= 0.99).then(|| {
        format!(
            "'{name}': {:.1} % of the frame is black under the file's own lights (an emitter enclosed by \
             opaque geometry, or lights far from what the camera sees); --lights both adds the default rig",
            100.0 * share
        )
    })
}

/// Prints the lighting warnings and what the file used that was ignored or approximated, on
/// stderr.
pub fn report(loaded: &Loaded) {
    for w in &loaded.lighting.warnings {
        eprintln!("warning: {w}");
    }
    for line in &loaded.ignored {
        eprintln!("ignored: {line}");
    }
}

/// `trisample scene-info`: what a scene holds, which features it uses, what was ignored, which
/// lights and exposure it gets and which shading features the pipelines are specialised to. A
/// file that cannot be loaded is still described (from its JSON), with the reason.
pub fn scene_info(args: &SceneArgs, json: bool) -> Result<()> {
    let loaded = match args.load() {
        Ok(l) => l,
        Err(e) => {
            let Some(path) = &args.scene else { return Err(e) };
            let summary = describe_file(path);
            if json {
                let v = serde_json::json!({ "file": summary, "renderable": false, "error": super::describe_error(&e) });
                println!("{}", serde_json::to_string_pretty(&v)?);
            } else {
                println!("{summary}");
                println!("cannot be rendered: {}", super::describe_error(&e));
            }
            return Err(e.context("scene-info: the file cannot be rendered"));
        }
    };
    let info = loaded.info();
    let features = ShadingFeatures::of(&loaded.scene);
    let exposure = auto_exposure(&loaded.scene);
    if json {
        let v = serde_json::json!({
            "info": info,
            "renderable": true,
            "camera": loaded.camera_source,
            "cameras": loaded.cameras,
            "lighting": loaded.lighting,
            "auto_exposure": exposure,
            "specialised_to": features,
        });
        println!("{}", serde_json::to_string_pretty(&v)?);
        return Ok(());
    }
    println!("{info}");
    println!("camera: {}", loaded.camera_source);
    let l = &loaded.lighting;
    println!(
        "lighting: {} (background: {}{})",
        l.lights,
        l.background,
        if l.rig_scale != 1.0 { format!(", rig × {:.4}", l.rig_scale) } else { String::new() }
    );
    for w in &l.warnings {
        println!("  note: {w}");
    }
    println!(
        "auto exposure: {:.4} (metered {:.4} lux; the default rig meters {:.3})",
        exposure.exposure, exposure.illuminance, exposure.reference
    );
    let names = features.names();
    println!(
        "pipelines specialised to: {}{}",
        if names.is_empty() { "diffuse only".to_string() } else { names.join(", ") },
        if features.needs_bounces() { "" } else { " (no specular chain: bounces = 0)" }
    );
    Ok(())
}
