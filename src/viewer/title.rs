//! The window title: method, τ, levels, back-end, and frame rate, GPU time and rays per pixel
//! averaged over the last quarter second or so.

use crate::render::RenderSettings;
use std::time::{Duration, Instant};

/// How often the title's figures are refreshed.
pub const TITLE_PERIOD: Duration = Duration::from_millis(250);

/// Averages over one title period.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct TitleStats {
    pub fps: f64,
    /// GPU time of a frame's passes (timestamps), mean.
    pub gpu_ms: f64,
    /// Rays traced per screen pixel, mean.
    pub rays_per_pixel: f64,
}

/// Collects frames and yields `TitleStats` once per period.
#[derive(Debug)]
pub struct FrameCounter {
    start: Instant,
    frames: u32,
    gpu_ms: f64,
    rays_per_pixel: f64,
}

impl FrameCounter {
    pub fn new(now: Instant) -> FrameCounter {
        FrameCounter { start: now, frames: 0, gpu_ms: 0.0, rays_per_pixel: 0.0 }
    }

    /// Counts a presented frame; returns the period's averages when a period has passed.
    pub fn frame(&mut self, now: Instant, gpu_ms: f64, rays_per_pixel: f64) -> Option<TitleStats> {
        self.frames += 1;
        self.gpu_ms += gpu_ms;
        self.rays_per_pixel += rays_per_pixel;
        let elapsed = now.saturating_duration_since(self.start);
        if elapsed < TITLE_PERIOD {
            return None;
        }
        let n = f64::from(self.frames);
        let stats = TitleStats {
            fps: n / elapsed.as_secs_f64(),
            gpu_ms: self.gpu_ms / n,
            rays_per_pixel: self.rays_per_pixel / n,
        };
        *self = FrameCounter::new(now);
        Some(stats)
    }
}

/// τ with three significant digits, "0" and "∞" spelled out.
pub fn format_threshold(t: f32) -> String {
    if t == 0.0 {
        "0".into()
    } else if t.is_infinite() {
        "∞".into()
    } else {
        let decimals = (2 - t.abs().log10().floor() as i32).clamp(0, 6) as usize;
        format!("{t:.decimals$}")
    }
}

/// The title text for the frame settings `s` (as rendered: levels already clamped).
pub fn title_text(s: &RenderSettings, backend: &str, overlay: bool, stats: Option<&TitleStats>) -> String {
    let sampling = &s.sampling;
    let shape = sampling.shape();
    let (method, ss, levels) = (shape.method, shape.ss, shape.levels);
    let tau = crate::sampling::SamplingParams::from(sampling).threshold;
    let mut t = format!("trisample — {} S={ss} τ={} L={levels}", method.name(), format_threshold(tau));
    t.push_str(&format!(" · {backend} · {}x{}", s.width, s.height));
    if let Some(st) = stats {
        t.push_str(&format!(" · {:.1} fps · GPU {:.2} ms · {:.2} rays/px", st.fps, st.gpu_ms, st.rays_per_pixel));
    }
    if sampling.temporal {
        t.push_str(" · temporal");
    }
    if overlay {
        t.push_str(" · sample map");
    }
    if s.view == crate::render::View::Traced {
        t.push_str(" · traced view");
    }
    t
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sampling::Method;

    #[test]
    fn threshold_text() {
        assert_eq!(format_threshold(0.0), "0");
        assert_eq!(format_threshold(f32::INFINITY), "∞");
        assert_eq!(format_threshold(0.05), "0.0500");
        assert_eq!(format_threshold(0.0625), "0.0625");
        assert_eq!(format_threshold(1.25), "1.25");
        assert_eq!(format_threshold(16.0), "16.0");
    }

    #[test]
    fn title_names_the_settings_and_figures() {
        let mut s = RenderSettings { width: 96, height: 64, ..RenderSettings::default() };
        let tri = crate::sampling::SamplingParams { method: Method::Tri, threshold: 0.05, ..Default::default() };
        s.sampling = tri.settings().unwrap();
        let stats = TitleStats { fps: 12.34, gpu_ms: 5.678, rays_per_pixel: 2.5 };
        let t = title_text(&s, "rayquery", true, Some(&stats));
        for part in ["tri", "τ=0.0500", "L=3", "S=2", "rayquery", "96x64", "12.3 fps", "GPU 5.68 ms", "2.50 rays/px"] {
            assert!(t.contains(part), "{part} missing from '{t}'");
        }
        assert!(t.contains("sample map") && !t.contains("temporal"));
        s.sampling.temporal = true;
        assert!(title_text(&s, "bvh", false, None).contains(" · temporal"));
        s.sampling.scheme = crate::sampling::Scheme::Classic;
        let t = title_text(&s, "bvh", false, None);
        assert!(t.contains("classic S=1") && t.contains("L=1"), "{t}");
    }

    #[test]
    fn counter_reports_once_a_period() {
        let t0 = Instant::now();
        let mut c = FrameCounter::new(t0);
        assert!(c.frame(t0 + Duration::from_millis(100), 4.0, 1.0).is_none());
        let s = c.frame(t0 + Duration::from_millis(500), 6.0, 3.0).unwrap();
        assert!((s.fps - 4.0).abs() < 1e-9);
        assert!((s.gpu_ms - 5.0).abs() < 1e-9);
        assert!((s.rays_per_pixel - 2.0).abs() < 1e-9);
        assert!(c.frame(t0 + Duration::from_millis(600), 1.0, 1.0).is_none());
    }
}
