//! How an adaptive run's decision changes between frames, from captured frames, and how much of
//! its temporal error sits where it changed (`--decision-churn`).

use super::schema::DecisionChurn;
use super::sequence::Sequence;
use crate::image_io::Rgba8Image;
use crate::render::{RenderSettings, Renderer};
use crate::scene::Camera;
use anyhow::{bail, Result};

/// Renders the path again frame by frame with captures and measures the decision's churn (and,
/// given ssaa's sequence, ssaa's temporal error over the same pixels). The captured frames must
/// be the sequence's frames (else the analysis would be of other images).
pub fn decision_churn(
    r: &mut Renderer,
    settings: &RenderSettings,
    poses: &[Camera],
    seq: &Sequence,
    refs: &[Rgba8Image],
    ssaa: Option<&[Rgba8Image]>,
) -> Result<DecisionChurn> {
    use crate::sampling::sample_map::finest_levels;
    let mut finest = Vec::with_capacity(poses.len());
    for (k, pose) in poses.iter().enumerate() {
        r.set_camera(pose.clone());
        let (frame, capture) = r.render_captured(settings)?;
        if frame.image != seq.images[k] {
            bail!("--decision-churn: the captured frame {k} differs from the frame rendered in flight");
        }
        finest.push(finest_levels(&capture.level_states(), frame.image.width, frame.image.height));
    }
    let n = seq.images.len();
    let pixels = finest.first().map_or(0, Vec::len);
    let (mut changed_px, mut changed_err, mut steady_err) = (0usize, 0.0, 0.0);
    let (mut ssaa_changed, mut ssaa_steady) = (0.0, 0.0);
    for k in 1..n {
        let map = crate::metrics::temporal_error_map(&seq.images[k - 1], &seq.images[k], &refs[k - 1], &refs[k])?;
        let base = match ssaa {
            Some(b) => Some(crate::metrics::temporal_error_map(&b[k - 1], &b[k], &refs[k - 1], &refs[k])?),
            None => None,
        };
        for (i, e) in map.iter().enumerate() {
            let b = base.as_ref().map_or(0.0, |m| m[i]);
            if finest[k][i] != finest[k - 1][i] {
                changed_px += 1;
                changed_err += e;
                ssaa_changed += b;
            } else {
                steady_err += e;
                ssaa_steady += b;
            }
        }
    }
    let all = ((n.max(2) - 1) * pixels) as f64;
    let per = |sum: f64, count: usize| if count > 0 { sum / count as f64 } else { 0.0 };
    Ok(DecisionChurn {
        changed_share: changed_px as f64 / all,
        tmse_changed: changed_err / all,
        tmse_steady: steady_err / all,
        tmse_per_changed_pixel: per(changed_err, changed_px),
        tmse_per_steady_pixel: per(steady_err, (all as usize).saturating_sub(changed_px)),
        ssaa_tmse_changed: ssaa.map(|_| ssaa_changed / all),
        ssaa_tmse_steady: ssaa.map(|_| ssaa_steady / all),
    })
}
