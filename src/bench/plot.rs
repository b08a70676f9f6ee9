//! The trade-off plots: error (FLIP mean, or PSNR) against frame time, one curve per adaptive
//! method and rule over the τ sweep, points for the baselines, the Pareto front ringed.
//! Written as PNG and SVG. Text needs a TrueType font: DejaVu Sans from Debian's
//! fonts-dejavu-core, or the file $TRISAMPLE_FONT.

use super::quality::{curves, pareto_front, Metric};
use super::RunResult;
use anyhow::{anyhow, bail, Context, Result};
use plotters::coord::Shift;
use plotters::prelude::*;
use std::path::Path;
use std::sync::OnceLock;

const FONT_PATHS: [&str; 2] =
    ["/usr/share/fonts/truetype/dejavu/DejaVuSans.ttf", "/usr/share/fonts/TTF/DejaVuSans.ttf"];
const PALETTE: [RGBColor; 8] = [
    RGBColor(31, 119, 180),
    RGBColor(255, 127, 14),
    RGBColor(44, 160, 44),
    RGBColor(214, 39, 40),
    RGBColor(148, 103, 189),
    RGBColor(140, 86, 75),
    RGBColor(227, 119, 194),
    RGBColor(127, 127, 127),
];

/// Registers the font once per process.
fn ensure_font() -> Result<()> {
    static REGISTERED: OnceLock<std::result::Result<(), String>> = OnceLock::new();
    REGISTERED
        .get_or_init(|| {
            let candidates: Vec<String> = std::env::var("TRISAMPLE_FONT").into_iter().chain(FONT_PATHS.iter().map(|s| s.to_string())).collect();
            let path = candidates.iter().find(|p| Path::new(p).exists()).ok_or_else(|| {
                format!("no TrueType font for the plots: install fonts-dejavu-core or set TRISAMPLE_FONT (looked at {candidates:?})")
            })?;
            let bytes: &'static [u8] = Box::leak(std::fs::read(path).map_err(|e| format!("{path}: {e}"))?.into_boxed_slice());
            plotters::style::register_font("sans-serif", FontStyle::Normal, bytes).map_err(|_| format!("{path}: not a usable font"))
        })
        .clone()
        .map_err(|e| anyhow!(e))
}

fn value(r: &RunResult, metric: Metric) -> f64 {
    match metric {
        Metric::Flip => r.flip_mean,
        Metric::Psnr => r.psnr.min(99.0),
    }
}

/// Writes `stem.png` and `stem.svg` into `dir`.
pub fn write_plots(dir: &Path, stem: &str, runs: &[RunResult], metric: Metric, title: &str) -> Result<()> {
    ensure_font()?;
    if runs.is_empty() {
        bail!("no runs to plot");
    }
    let png = dir.join(format!("{stem}.png"));
    let svg = dir.join(format!("{stem}.svg"));
    draw(BitMapBackend::new(&png, (1000, 650)).into_drawing_area(), runs, metric, title)
        .with_context(|| format!("plotting {}", png.display()))?;
    draw(SVGBackend::new(&svg, (1000, 650)).into_drawing_area(), runs, metric, title)
        .with_context(|| format!("plotting {}", svg.display()))?;
    Ok(())
}

fn draw<DB: DrawingBackend>(root: DrawingArea<DB, Shift>, runs: &[RunResult], metric: Metric, title: &str) -> Result<()>
where
    DB::ErrorType: 'static,
{
    let err = |e: DrawingAreaErrorKind<DB::ErrorType>| anyhow!("{e:?}");
    root.fill(&WHITE).map_err(err)?;
    let xs: Vec<f64> = runs.iter().map(|r| r.frame_ms).collect();
    let ys: Vec<f64> = runs.iter().map(|r| value(r, metric)).collect();
    let (x0, x1) = bounds(&xs);
    let (y0, y1) = bounds(&ys);
    let y_label = match metric {
        Metric::Flip => "FLIP mean (lower is better)",
        Metric::Psnr => "PSNR dB (higher is better)",
    };
    let mut chart = ChartBuilder::on(&root)
        .caption(title, ("sans-serif", 22))
        .margin(15)
        .x_label_area_size(45)
        .y_label_area_size(70)
        .build_cartesian_2d(x0..x1, y0..y1)
        .map_err(err)?;
    chart
        .configure_mesh()
        .x_desc("frame time, ms (median)")
        .y_desc(y_label)
        .label_style(("sans-serif", 14))
        .draw()
        .map_err(err)?;
    for (k, (label, curve)) in curves(runs).iter().enumerate() {
        let color = PALETTE[k % PALETTE.len()];
        let pts: Vec<(f64, f64)> = curve.iter().map(|r| (r.frame_ms, value(r, metric))).collect();
        chart
            .draw_series(LineSeries::new(pts.clone(), color.stroke_width(2)))
            .map_err(err)?
            .label(label.clone())
            .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], color.stroke_width(2)));
        chart.draw_series(pts.iter().map(|&p| Circle::new(p, 3, color.filled()))).map_err(err)?;
    }
    for r in runs.iter().filter(|r| !r.spec.method().sweeps_threshold()) {
        let p = (r.frame_ms, value(r, metric));
        let label = r.spec.label();
        chart
            .draw_series(std::iter::once(TriangleMarker::new(p, 8, BLACK.filled())))
            .map_err(err)?
            .label(label.clone())
            .legend(|(x, y)| TriangleMarker::new((x + 10, y), 6, BLACK.filled()));
        chart.draw_series(std::iter::once(Text::new(label, p, ("sans-serif", 13)))).map_err(err)?;
    }
    let front = pareto_front(runs);
    chart
        .draw_series(
            front.iter().map(|&i| Circle::new((runs[i].frame_ms, value(&runs[i], metric)), 8, RED.stroke_width(2))),
        )
        .map_err(err)?
        .label("Pareto front (FLIP vs time)")
        .legend(|(x, y)| Circle::new((x + 10, y), 6, RED.stroke_width(2)));
    chart
        .configure_series_labels()
        .background_style(WHITE.mix(0.85))
        .border_style(BLACK)
        .label_font(("sans-serif", 13))
        .draw()
        .map_err(err)?;
    root.present().map_err(err)?;
    Ok(())
}

fn bounds(v: &[f64]) -> (f64, f64) {
    let lo = v.iter().copied().fold(f64::INFINITY, f64::min);
    let hi = v.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    let pad = ((hi - lo) * 0.08).max(1e-6);
    (lo - pad, hi + pad)
}

/// The x axis of a panel.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum XAxis {
    FrameMs,
    RaysPerPixel,
}

impl XAxis {
    fn of(self, r: &RunResult) -> f64 {
        match self {
            XAxis::FrameMs => r.frame_ms,
            XAxis::RaysPerPixel => r.rays_per_pixel,
        }
    }

    fn label(self) -> &'static str {
        match self {
            XAxis::FrameMs => "frame time, ms (median, log)",
            XAxis::RaysPerPixel => "rays per pixel (log)",
        }
    }

    fn front(self, runs: &[RunResult]) -> Vec<usize> {
        match self {
            XAxis::FrameMs => pareto_front(runs),
            XAxis::RaysPerPixel => super::quality::pareto_front_rays(runs),
        }
    }
}

/// Panel size in pixels: one of the two panels of a scene.
const PANEL: (u32, u32) = (480, 300);

/// Writes `stem.png` and `stem.svg`: FLIP against frame time and against rays per pixel, side
/// by side (one scene's panel pair).
pub fn write_panel(dir: &Path, stem: &str, runs: &[RunResult], title: &str) -> Result<()> {
    write_summary_plot(dir, stem, &[(title.to_string(), runs)], "")
}

/// Writes `stem.png` and `stem.svg`: one row per scene, FLIP against frame time (left) and against
/// rays per pixel (right), log x; the Pareto front of each axis ringed; `title` on top.
pub fn write_summary_plot(dir: &Path, stem: &str, scenes: &[(String, &[RunResult])], title: &str) -> Result<()> {
    ensure_font()?;
    if scenes.is_empty() || scenes.iter().any(|(_, r)| r.is_empty()) {
        bail!("no runs to plot");
    }
    let head = if title.is_empty() { 0 } else { 30 };
    let size = (2 * PANEL.0, PANEL.1 * scenes.len() as u32 + head);
    let png = dir.join(format!("{stem}.png"));
    let svg = dir.join(format!("{stem}.svg"));
    draw_grid(BitMapBackend::new(&png, size).into_drawing_area(), scenes, title, head)
        .with_context(|| format!("plotting {}", png.display()))?;
    draw_grid(SVGBackend::new(&svg, size).into_drawing_area(), scenes, title, head)
        .with_context(|| format!("plotting {}", svg.display()))?;
    Ok(())
}

fn draw_grid<DB: DrawingBackend>(
    root: DrawingArea<DB, Shift>,
    scenes: &[(String, &[RunResult])],
    title: &str,
    head: u32,
) -> Result<()>
where
    DB::ErrorType: 'static,
{
    let err = |e: DrawingAreaErrorKind<DB::ErrorType>| anyhow!("{e:?}");
    root.fill(&WHITE).map_err(err)?;
    let body = if head > 0 {
        let (top, body) = root.split_vertically(head);
        top.titled(title, ("sans-serif", 18)).map_err(err)?;
        body
    } else {
        root.clone()
    };
    let cells = body.split_evenly((scenes.len(), 2));
    for (k, (name, runs)) in scenes.iter().enumerate() {
        draw_panel(&cells[2 * k], runs, XAxis::FrameMs, &format!("{name}: FLIP vs time"), false)?;
        draw_panel(&cells[2 * k + 1], runs, XAxis::RaysPerPixel, &format!("{name}: FLIP vs rays"), true)?;
    }
    root.present().map_err(err)?;
    Ok(())
}

/// A panel's x range over the log10 values `xs`: padded 6% of their span each side, the span at
/// least 0.01 (one run, or runs at one value).
fn log_x_range(xs: &[f64]) -> std::ops::Range<f64> {
    let lo = xs.iter().copied().fold(f64::INFINITY, f64::min);
    let hi = xs.iter().copied().fold(f64::NEG_INFINITY, f64::max).max(lo + 0.01);
    let pad = 0.06 * (hi - lo);
    lo - pad..hi + pad
}

/// A log-axis tick labelled with the value itself (`v` is its log10), to two significant digits:
/// the ticks sit at round logarithms, not round values.
fn log_value_label(v: &f64) -> String {
    let t = 10f64.powf(*v);
    if t >= 10.0 {
        format!("{t:.0}")
    } else if t >= 1.0 {
        format!("{t:.1}")
    } else {
        format!("{t:.2}")
    }
}

fn draw_panel<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    runs: &[RunResult],
    x: XAxis,
    caption: &str,
    legend: bool,
) -> Result<()>
where
    DB::ErrorType: 'static,
{
    let err = |e: DrawingAreaErrorKind<DB::ErrorType>| anyhow!("{e:?}");
    // Log x as log10 of the value on a linear axis, labelled with the values themselves.
    let lx = |r: &RunResult| x.of(r).max(1e-6).log10();
    let xs: Vec<f64> = runs.iter().map(lx).collect();
    let ys: Vec<f64> = runs.iter().map(|r| r.flip_mean).collect();
    let (y0, y1) = bounds(&ys);
    let mut chart = ChartBuilder::on(area)
        .caption(caption, ("sans-serif", 15))
        .margin(8)
        .x_label_area_size(32)
        .y_label_area_size(52)
        .build_cartesian_2d(log_x_range(&xs), y0.max(0.0)..y1)
        .map_err(err)?;
    chart
        .configure_mesh()
        .x_desc(x.label())
        .y_desc("FLIP mean")
        .x_labels(7)
        .y_labels(5)
        .x_label_formatter(&log_value_label)
        .label_style(("sans-serif", 11))
        .axis_desc_style(("sans-serif", 12))
        .draw()
        .map_err(err)?;
    let point = |r: &RunResult| (lx(r), r.flip_mean);
    for (k, (label, curve)) in curves(runs).iter().enumerate() {
        let color = PALETTE[k % PALETTE.len()];
        let pts: Vec<(f64, f64)> = curve.iter().map(|r| point(r)).collect();
        chart
            .draw_series(LineSeries::new(pts.clone(), color.stroke_width(2)))
            .map_err(err)?
            .label(label.clone())
            .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 16, y)], color.stroke_width(2)));
        chart.draw_series(pts.iter().map(|&p| Circle::new(p, 2, color.filled()))).map_err(err)?;
    }
    for r in runs.iter().filter(|r| !r.spec.method().sweeps_threshold()) {
        let p = point(r);
        chart.draw_series(std::iter::once(TriangleMarker::new(p, 6, BLACK.filled()))).map_err(err)?;
        chart.draw_series(std::iter::once(Text::new(r.spec.label(), p, ("sans-serif", 11)))).map_err(err)?;
    }
    let front = x.front(runs);
    chart
        .draw_series(front.iter().map(|&i| Circle::new(point(&runs[i]), 6, RED.stroke_width(1))))
        .map_err(err)?
        .label("Pareto front")
        .legend(|(x, y)| Circle::new((x + 8, y), 5, RED.stroke_width(1)));
    if legend {
        chart
            .configure_series_labels()
            .position(SeriesLabelPosition::UpperRight)
            .background_style(WHITE.mix(0.85))
            .border_style(BLACK)
            .label_font(("sans-serif", 10))
            .draw()
            .map_err(err)?;
    }
    Ok(())
}
