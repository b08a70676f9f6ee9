//! `trisample bench --suite`: the bench on every suite scene (the built-in ones of
//! [`crate::scene::suite`] and any glTF files the user adds), each into `<out_dir>/<scene>/` with
//! the same results.json / results.csv / plots as a single bench plus `panel.png`/`.svg`, then
//! `summary.json`, `summary.csv` and `summary.png`/`.svg` (one small panel pair per scene) in
//! `<out_dir>`.

use super::summary::{self, SceneEntry, Summary};
use super::{output, plot, run_bench, BenchReport, BenchSettings};
use crate::gpu::GpuDesc;
use crate::render::{BackendChoice, Renderer};
use crate::scene::suite::{suite_scene, SUITE_SCENES};
use crate::scene::{
    apply_lighting, auto_exposure, load_scene_with, scene_info, BackgroundChoice, LightsChoice, LoadOptions, Scene,
};
use anyhow::{bail, Context, Result};
use std::path::{Path, PathBuf};

/// One scene to benchmark.
#[derive(Clone, Debug)]
pub struct SuiteScene {
    /// Its folder name under the out dir (unique within the suite).
    pub name: String,
    /// `built-in`, or the path it was loaded from.
    pub source: String,
    pub scene: Scene,
    /// The exposure of its frames and reference: the bench's for the built-in scenes (made for
    /// 1), the file's metered one (auto exposure, as `render` does) for a glTF file unless the
    /// bench sets one.
    pub exposure: Option<f32>,
}

/// The suite's scenes: the built-in ones named in `only` (all of [`SUITE_SCENES`] when empty), in
/// that order, then each glTF file of `extra` (named by its file stem, made unique). Every file is
/// loaded here, so a bad one fails before any rendering.
pub fn suite_scenes(only: &[String], extra: &[PathBuf]) -> Result<Vec<SuiteScene>> {
    let mut out: Vec<SuiteScene> = Vec::new();
    let names: Vec<&str> =
        if only.is_empty() { SUITE_SCENES.to_vec() } else { only.iter().map(String::as_str).collect() };
    for name in names {
        let Some(scene) = suite_scene(name) else {
            bail!("--suite-only {name}: not a suite scene (the suite has {})", SUITE_SCENES.join(", "));
        };
        if out.iter().any(|s| s.name == name) {
            bail!("--suite-only: {name} named twice");
        }
        out.push(SuiteScene { name: name.to_string(), source: "built-in".into(), scene, exposure: None });
    }
    for path in extra {
        let mut loaded = load_scene_with(path, &LoadOptions::default())
            .with_context(|| format!("--suite-scenes {}", path.display()))?;
        // As every command loads a file: the default rig where it has no lights of its own.
        let lighting = apply_lighting(&mut loaded.scene, LightsChoice::Auto, BackgroundChoice::Auto);
        for w in &lighting.warnings {
            eprintln!("warning: {}: {w}", path.display());
        }
        let exposure = Some(auto_exposure(&loaded.scene).exposure);
        let stem = path.file_stem().map_or("scene".into(), |s| s.to_string_lossy().into_owned());
        let base: String =
            stem.chars().map(|c| if c.is_ascii_alphanumeric() || c == '-' || c == '_' { c } else { '_' }).collect();
        let mut name = base.clone();
        let mut k = 2;
        while out.iter().any(|s| s.name == name) {
            name = format!("{base}-{k}");
            k += 1;
        }
        out.push(SuiteScene { name, source: path.display().to_string(), scene: loaded.scene, exposure });
    }
    if out.is_empty() {
        bail!("the suite has no scenes");
    }
    Ok(out)
}

/// Runs the bench on each scene with `settings` (its `out_dir` is the suite's), writes the
/// per-scene outputs and the summary, and returns the summary. Validation messages are counted
/// per scene (and make the command fail in the CLI).
pub fn run_suite(
    gpu: &GpuDesc,
    backend: BackendChoice,
    scenes: Vec<SuiteScene>,
    settings: &BenchSettings,
    progress: bool,
) -> Result<Summary> {
    let mut entries = Vec::new();
    let mut reports: Vec<BenchReport> = Vec::new();
    for s in scenes {
        if progress {
            eprintln!("scene {} ({})", s.name, s.source);
        }
        let triangles = scene_info(&s.scene, &[]).triangles;
        let mut b = BenchSettings { out_dir: settings.out_dir.join(&s.name), ..settings.clone() };
        if let (Some(e), false) = (s.exposure, settings.exposure_given) {
            b.frame.exposure = e;
        }
        let mut r = Renderer::new(gpu, backend, s.scene).with_context(|| format!("scene {}", s.name))?;
        let report = run_bench(&mut r, &b, progress).with_context(|| format!("scene {}", s.name))?;
        let title = format!("{} {}x{}", s.name, b.frame.width, b.frame.height);
        plot::write_panel(&b.out_dir, "panel", &report.runs, &title)?;
        entries.push(SceneEntry {
            results: format!("{}/results.json", s.name),
            name: s.name,
            source: s.source,
            triangles,
            reference: report.reference.clone(),
            reference_floor: report.reference_floor,
            validation_messages: r.gpu().validation().count(),
        });
        reports.push(report);
    }
    let summary = summary::build(entries, &reports);
    write_summary(&settings.out_dir, &summary, &reports)?;
    Ok(summary)
}

/// summary.json, summary.csv and summary.png/.svg into `dir`.
pub fn write_summary(dir: &Path, summary: &Summary, reports: &[BenchReport]) -> Result<()> {
    std::fs::create_dir_all(dir).with_context(|| format!("creating {}", dir.display()))?;
    let mut json = serde_json::to_string_pretty(summary)?;
    json.push('\n');
    output::write(&dir.join("summary.json"), &json)?;
    output::write(&dir.join("summary.csv"), &summary::csv(summary))?;
    let panels: Vec<(String, &[super::RunResult])> =
        summary.scenes.iter().zip(reports).map(|(e, r)| (e.name.clone(), r.runs.as_slice())).collect();
    // S is ssaa's and the lattice's; the rgss and N-rooks 16 finest patterns run at their own.
    let title = format!(
        "{}x{}, ssaa and lattice S={}, on {} ({})",
        summary.settings.width,
        summary.settings.height,
        summary.settings.ss,
        summary.provenance.device,
        summary.provenance.backend
    );
    plot::write_summary_plot(dir, "summary", &panels, &title)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn built_in_suite_in_order_and_subsets() {
        let all = suite_scenes(&[], &[]).unwrap();
        assert_eq!(all.iter().map(|s| s.name.as_str()).collect::<Vec<_>>(), SUITE_SCENES);
        let two = suite_scenes(&["thin".into(), "cornell".into()], &[]).unwrap();
        assert_eq!(two.iter().map(|s| s.name.as_str()).collect::<Vec<_>>(), ["thin", "cornell"]);
        let e = suite_scenes(&["nope".into()], &[]).unwrap_err().to_string();
        assert!(e.contains("not a suite scene") && e.contains("highlights"), "{e}");
        assert!(suite_scenes(&["thin".into(), "thin".into()], &[]).is_err());
    }

    #[test]
    fn a_file_without_lights_gets_the_rig_and_a_metered_exposure() {
        let mut dark = crate::scene::cornell_box();
        for m in &mut dark.materials {
            m.emittance = glam::Vec3::ZERO;
        }
        let path = std::env::temp_dir().join(format!("trisample-suite-dark-{}.glb", std::process::id()));
        crate::scene::write_gltf(&dark, &path).unwrap();
        let s = suite_scenes(&["cornell".into()], std::slice::from_ref(&path)).unwrap();
        let _ = std::fs::remove_file(&path);
        let lit = &s[1].scene;
        assert!(lit.sky.is_some() || !lit.punctual_lights.is_empty(), "the default rig lights it");
        let e = s[1].exposure.expect("a file gets its metered exposure");
        assert!(e.is_finite() && e > 0.0, "{e}");
    }

    #[test]
    fn extra_scenes_are_loaded_and_named_uniquely() {
        let scenes = Path::new(env!("CARGO_MANIFEST_DIR")).join("scenes");
        let extra = [scenes.join("cornell.gltf"), scenes.join("cornell.gltf")];
        let s = suite_scenes(&["cornell".into()], &extra).unwrap();
        assert_eq!(s.iter().map(|s| s.name.as_str()).collect::<Vec<_>>(), ["cornell", "cornell-2", "cornell-3"]);
        assert!(s[1].source.ends_with("cornell.gltf"));
        assert_eq!(s[1].exposure, Some(1.0), "the Cornell box meters within the rig's range: exposure 1");
        assert_eq!(s[0].exposure, None, "built-in scenes keep the bench's exposure");
        let e = format!("{:#}", suite_scenes(&[], &[scenes.join("missing.glb")]).unwrap_err());
        assert!(e.contains("--suite-scenes") && e.contains("missing.glb"), "{e}");
    }
}
