//! glTF scenes: which one is loaded (`--scene-index`, else the file's `scene`, else the first),
//! its root nodes, its name and its background (trisample's own extras), and the error when it
//! places nothing to draw.

use super::ignored::Ignored;
use super::Loader;
use anyhow::{anyhow, bail, Result};
use glam::Vec3;
use gltf::json::Root;

/// The scene to load and its root nodes: `choice` (`--scene-index`), else `scene`, else
/// `scenes[0]`, else every parentless node.
pub(super) fn scene_roots(
    root: &Root,
    parents: &[Option<usize>],
    choice: Option<usize>,
) -> Result<(Option<usize>, Vec<usize>)> {
    let s = match (choice, root.scene) {
        (Some(s), _) if s < root.scenes.len() => Some(s),
        (Some(s), _) => bail!("scene index {s} out of range: the file has {} scenes", root.scenes.len()),
        (None, Some(s)) if s.value() < root.scenes.len() => Some(s.value()),
        (None, Some(s)) => bail!("scene: scenes[{}] out of range for {} scenes", s.value(), root.scenes.len()),
        (None, None) if !root.scenes.is_empty() => Some(0),
        (None, None) => None,
    };
    let Some(s) = s else {
        return Ok((None, (0..root.nodes.len()).filter(|&n| parents[n].is_none()).collect()));
    };
    let mut roots = Vec::new();
    for (k, n) in root.scenes[s].nodes.iter().enumerate() {
        let n = n.value();
        if n >= root.nodes.len() {
            bail!("scenes[{s}].nodes[{k}]: node {n} out of range for {} nodes", root.nodes.len());
        }
        if let Some(p) = parents[n] {
            bail!("scenes[{s}].nodes[{k}]: nodes[{n}] is listed as a root but is a child of nodes[{p}]");
        }
        roots.push(n);
    }
    Ok((Some(s), roots))
}

impl Loader<'_> {
    /// A file with several scenes draws one: the others are noted.
    pub(super) fn note_other_scenes(&mut self, scene_index: Option<usize>) {
        let root = self.root;
        if root.scenes.len() > 1 {
            let s = scene_index.unwrap_or(0);
            self.ignored.note(
                &format!(
                    "scenes other than scenes[{s}] ignored ({} scenes in the file; --scene-index picks one)",
                    root.scenes.len()
                ),
                None,
            );
        }
    }
}

/// The scene's name, else `fallback` (the file's name).
pub(super) fn scene_name(root: &Root, scene_index: Option<usize>, fallback: &str) -> String {
    scene_index
        .and_then(|s| root.scenes[s].name.clone())
        .filter(|n| !n.is_empty())
        .unwrap_or_else(|| fallback.to_string())
}

/// `scenes[s].extras.trisample.background`, if present.
pub(super) fn scene_background(s: usize, root: &Root) -> Result<Vec3> {
    let Some(raw) = &root.scenes[s].extras else {
        return Ok(Vec3::ZERO);
    };
    let value: serde_json::Value = serde_json::from_str(raw.get()).map_err(|e| anyhow!("scenes[{s}].extras: {e}"))?;
    let Some(bg) = value.get("trisample").and_then(|t| t.get("background")) else {
        return Ok(Vec3::ZERO);
    };
    let rgb: Option<Vec<f32>> = bg.as_array().map(|a| a.iter().filter_map(|v| v.as_f64()).map(|v| v as f32).collect());
    match rgb {
        Some(v) if v.len() == 3 && v.iter().all(|c| c.is_finite() && *c >= 0.0) => Ok(Vec3::new(v[0], v[1], v[2])),
        _ => bail!(
            "scenes[{s}].extras.trisample.background: expected [r, g, b] of finite non-negative numbers, got {bg}"
        ),
    }
}

/// The error for a scene in which nothing is placed, with what was skipped on the way.
pub(super) fn nothing_to_render(scene_index: Option<usize>, ignored: &Ignored) -> anyhow::Error {
    let scene_label = scene_index.map_or("the file".to_string(), |s| format!("scenes[{s}]"));
    let skipped = ignored.skipped();
    anyhow!(
        "{scene_label}: no node places a triangle mesh: nothing to render{}",
        if skipped.is_empty() { String::new() } else { format!(" ({})", skipped.join("; ")) }
    )
}
