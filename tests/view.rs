//! The traced-samples view (`View::Traced`, `render --view traced`), a debug pass after the
//! frame: against its host twin over a captured frame on both lattices (the finest level's
//! states give each pixel's share of traced samples), changing nothing but the display image,
//! and refused where a frame does not refine.

mod common;

use common::{renderer, save_for_inspection, small_settings};
use trisample::image_io::Rgba8Image;
use trisample::layout::STATE_TRACED;
use trisample::render::{BackendChoice, RenderSettings, View};
use trisample::sampling::{Finest, Level, Method, SamplingParams};
use trisample::scene::cornell_box;

fn settings(method: Method, finest: Finest, ss: u32) -> RenderSettings {
    let s = small_settings(48, 40);
    let finest = Some(finest);
    let params =
        SamplingParams { method, ss, levels: 3.into(), threshold: 0.05, finest, ..SamplingParams::from(&s.sampling) };
    RenderSettings { sampling: params.settings().unwrap(), ..s }
}

/// The host twin of traced_view.comp: each pixel's grey (0.3 + 0.4 × Rec. 709 luma) mixed towards
/// the tint by 0.8 × the share of its S×S finest samples traced (of the samples its pattern
/// holds: an N-rooks 8 pixel's 8), in f32 as the shader computes it.
fn twin(image: &Rgba8Image, state: &[u32], level: &Level, ss: u32) -> Vec<[u8; 4]> {
    let fine = [level.width, level.height];
    const TINT: [f32; 3] = [1.0, 0.1, 0.05];
    let mut out = Vec::with_capacity(image.pixels.len());
    for y in 0..image.height {
        for x in 0..image.width {
            let (mut traced, mut n) = (0u32, 0u32);
            for j in (y * ss..(y + 1) * ss).filter(|&j| j < fine[1]) {
                for i in (x * ss..(x + 1) * ss).filter(|&i| i < fine[0] && level.holds(i as i32, j as i32)) {
                    n += 1;
                    traced += (state[(j * fine[0] + i) as usize] == STATE_TRACED) as u32;
                }
            }
            let k = 0.8 * traced as f32 / n.max(1) as f32;
            let c = image.pixels[(y * image.width + x) as usize].map(|v| f32::from(v) / 255.0);
            let grey = 0.3 + 0.4 * (0.2126 * c[0] + 0.7152 * c[1] + 0.0722 * c[2]);
            let rgb = TINT.map(|t| ((grey * (1.0 - k) + t * k).clamp(0.0, 1.0) * 255.0).round() as u8);
            out.push([rgb[0], rgb[1], rgb[2], 255]);
        }
    }
    out
}

/// The view of a captured frame against the twin over the same frame's image and states. A
/// channel may differ by one step: the GPU may evaluate the mix in another order or fused, which
/// moves a value by an ulp or so, and packUnorm rounds it; one sample's share more or less moves
/// a channel by 0.8 × 255 / S² × |tint − grey|, 10 to 50 steps at S = 2 (grey 0.3–0.7), and a
/// wrong grey moves all three.
#[test]
fn the_view_tints_each_pixel_by_its_share_of_traced_samples_as_the_twin_does() {
    let mut r = renderer(BackendChoice::Bvh, cornell_box());
    // The lattice finest level (S = 2) on both grids, and N-rooks 8, half of whose cells hold no
    // sample (a pixel traced in full is as red as on the lattice).
    for (method, pattern, ss) in
        [(Method::Quad, Finest::Lattice, 2), (Method::Tri, Finest::Lattice, 2), (Method::Quad, Finest::NRooks8, 4)]
    {
        let s = settings(method, pattern, ss);
        let (plain, capture) = r.render_captured(&s).unwrap();
        let (view, view_capture) = r.render_captured(&RenderSettings { view: View::Traced, ..s.clone() }).unwrap();
        save_for_inspection(&view.image, &format!("view_traced_{}_{}", method.name(), pattern.name()));
        assert!(plain.hdr == view.hdr, "{method:?} {pattern:?}: the view changed the radiance");
        let finest = capture.levels.last().unwrap();
        assert_eq!(
            finest.state,
            view_capture.levels.last().unwrap().state,
            "{method:?} {pattern:?}: the view changed the frame"
        );
        let ss = finest.level.width / s.width;
        let expected = twin(&plain.image, &finest.state, &finest.level, ss);
        let mut worst = 0u8;
        for (k, (got, want)) in view.image.pixels.iter().zip(&expected).enumerate() {
            let d = (0..3).map(|c| got[c].abs_diff(want[c])).max().unwrap();
            assert!(d <= 1, "{method:?} {pattern:?}: pixel {k}: {got:?}, twin {want:?}");
            worst = worst.max(d);
        }
        // Not a uniform picture: some pixels traced nothing at the finest level, some traced all.
        let reds = view.image.pixels.iter().filter(|p| p[0] > 180 && p[1] < 80).count();
        let greys = view.image.pixels.iter().filter(|p| p[0].abs_diff(p[1]) <= 1).count();
        assert!(
            reds > 20 && greys > view.image.pixels.len() / 2,
            "{method:?} {pattern:?}: {reds} red, {greys} grey pixels"
        );
    }
}

/// The view reads the finest level's traced bits: a frame without refinement has none.
#[test]
fn a_frame_that_does_not_refine_is_refused_by_name() {
    let mut r = renderer(BackendChoice::Bvh, cornell_box());
    let s = small_settings(16, 16);
    let ssaa = SamplingParams { method: Method::Ssaa, ..SamplingParams::from(&s.sampling) }.settings().unwrap();
    let Err(err) = r.render(&RenderSettings { sampling: ssaa, view: View::Traced, ..s }) else {
        panic!("an ssaa frame rendered the traced-samples view")
    };
    assert!(
        format!("{err:#}").starts_with("view traced: the traced-samples view needs a frame that refines"),
        "{err:#}"
    );
}
