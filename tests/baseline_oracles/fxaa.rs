//! FXAA: only the pixels its own edge test marks change, each blended towards one neighbour.

use super::*;

/// fxaa.comp's luma of a display colour (post.glsl: Rec. 601 weights on the sRGB-encoded
/// colour, unpacked from 8 bits).
fn fxaa_luma(p: [u8; 4]) -> f32 {
    let c = |k: usize| f32::from(p[k]) / 255.0;
    0.299 * c(0) + 0.587 * c(1) + 0.114 * c(2)
}

/// How far FXAA's early exit may be from the host's: lumas are sums of three products of
/// n/255 values, a few f32 ulps (~1e-7) apart between host and GPU (fma contraction, unpackUnorm
/// as a multiply by 1/255); the range and threshold derived from them are at most a few times
/// that apart. 1e-5 is 50 times that, and far below the smallest nonzero luma step (0.114/255).
const FXAA_MARGIN: f32 = 1e-5;

/// The host twin of fxaa.comp's edge test: the pixel's luma contrast over itself and its four
/// neighbours (indices clamped to the screen), range = hi − lo, against max(EDGE_MIN,
/// EDGE_RELATIVE · hi). Returns (range, threshold).
fn fxaa_contrast(img: &Rgba8Image, x: u32, y: u32) -> (f32, f32) {
    const EDGE_RELATIVE: f32 = 0.125;
    const EDGE_MIN: f32 = 0.0312;
    let at = |dx: i64, dy: i64| {
        let nx = (i64::from(x) + dx).clamp(0, i64::from(img.width) - 1) as u32;
        let ny = (i64::from(y) + dy).clamp(0, i64::from(img.height) - 1) as u32;
        fxaa_luma(img.pixel(nx, ny))
    };
    let l = [at(0, 0), at(0, -1), at(0, 1), at(-1, 0), at(1, 0)];
    let hi = l.iter().copied().fold(f32::MIN, f32::max);
    let lo = l.iter().copied().fold(f32::MAX, f32::min);
    (hi - lo, EDGE_MIN.max(hi * EDGE_RELATIVE))
}

/// Whether FXAA's output at pixel p is its blend towards 4-neighbour q (fxaa.comp's last line:
/// mix(c, colour(q), f) on the display and the same f on the radiance), with f in [0, ¾] (the
/// larger of the edge blend, below ½, and the sub-pixel blend, at most SUBPIXEL = ¾). f is read
/// off the radiance channel that differs most between p and q; the other channels must agree
/// with it to f32 rounding, and the display to its 8-bit rounding (half a step, plus slack).
fn blend_towards(classic: &Frame, fxaa: &Frame, p: usize, q: usize) -> Option<f32> {
    let (a, b, out) = (classic.hdr[p], classic.hdr[q], fxaa.hdr[p]);
    let c = (0..3).max_by(|&i, &j| (b[i] - a[i]).abs().total_cmp(&(b[j] - a[j]).abs()))?;
    let d = b[c] - a[c];
    if d.abs() <= 1e-6 * a[c].abs().max(b[c].abs()) {
        return None;
    }
    let f = (out[c] - a[c]) / d;
    if !(-1e-4..=0.75 + 1e-4).contains(&f) {
        return None;
    }
    for k in 0..3 {
        let expect = a[k] + f * (b[k] - a[k]);
        if (expect - out[k]).abs() > 1e-5 * a[k].abs().max(b[k].abs()) + 1e-7 {
            return None;
        }
        let (dc, dq, dout) = (classic.image.pixels[p][k], classic.image.pixels[q][k], fxaa.image.pixels[p][k]);
        let expect = f32::from(dc) + f * (f32::from(dq) - f32::from(dc));
        if (expect - f32::from(dout)).abs() > 0.6 {
            return None;
        }
    }
    Some(f)
}

#[test]
fn fxaa_changes_only_pixels_its_own_edge_test_marks_and_blends_them_towards_a_neighbour() {
    for backend in BACKENDS {
        let mut r = renderer(backend, cornell_box());
        let (w, h) = (64u32, 64u32);
        let classic = render(&mut r, &settings(w, h, method(Method::Classic)), "classic");
        let fxaa = render(&mut r, &settings(w, h, method(Method::Fxaa)), "fxaa");
        let disp: Vec<[f32; 3]> =
            fxaa.image.pixels.iter().map(|p| [p[0], p[1], p[2]].map(|v| f32::from(v) / 255.0)).collect();
        assert_has_contrast(&disp, &format!("{backend:?} fxaa display"));
        let (mut changed, mut shown, mut marked, mut ambiguous) = (0usize, 0usize, 0usize, 0usize);
        for y in 0..h {
            for x in 0..w {
                let k = (y * w + x) as usize;
                let (range, threshold) = fxaa_contrast(&classic.image, x, y);
                // Marked: the pixel passes FXAA's early exit. Only its own test matters: a pixel
                // that exits early stores its own colour and radiance (`store(p, c, rad)`), even
                // though a marked pixel's blend reads its neighbours; so no one-pixel dilation.
                let is_marked = range >= threshold - FXAA_MARGIN;
                marked += is_marked as usize;
                ambiguous += ((range - threshold).abs() < FXAA_MARGIN) as usize;
                let differs = fxaa.image.pixels[k] != classic.image.pixels[k]
                    || fxaa.hdr[k].map(f32::to_bits) != classic.hdr[k].map(f32::to_bits);
                if !differs {
                    continue;
                }
                changed += 1;
                shown += (fxaa.image.pixels[k] != classic.image.pixels[k]) as usize;
                assert!(
                    is_marked,
                    "{backend:?}: FXAA changed ({x}, {y}) ({:?} → {:?}) where its edge test gives range {range} < {threshold}",
                    classic.image.pixels[k],
                    fxaa.image.pixels[k]
                );
                let neighbours = [(0i64, -1i64), (0, 1), (-1, 0), (1, 0)]
                    .map(|(dx, dy)| (i64::from(x) + dx, i64::from(y) + dy))
                    .into_iter()
                    .filter(|(nx, ny)| (0..i64::from(w)).contains(nx) && (0..i64::from(h)).contains(ny))
                    .map(|(nx, ny)| (ny * i64::from(w) + nx) as usize);
                let f = neighbours.filter_map(|q| blend_towards(&classic, &fxaa, k, q)).next();
                assert!(
                    f.is_some(),
                    "{backend:?}: FXAA's ({x}, {y}) {:?} / {:?} is no blend of {:?} / {:?} towards a neighbour",
                    fxaa.image.pixels[k],
                    fxaa.hdr[k],
                    classic.image.pixels[k],
                    classic.hdr[k]
                );
            }
        }
        assert!(shown > 0, "{backend:?}: FXAA changed nothing ({marked} pixels pass its edge test)");
        save_for_inspection(&fxaa.image, &format!("oracle-fxaa-{backend:?}"));
        save_for_inspection(&classic.image, &format!("oracle-fxaa-classic-{backend:?}"));
        let marks = from_rgb8(w, h, |x, y| {
            let (range, threshold) = fxaa_contrast(&classic.image, x, y);
            let k = (y * w + x) as usize;
            let ch = fxaa.image.pixels[k] != classic.image.pixels[k];
            [if range >= threshold { 255 } else { 0 }, if ch { 255 } else { 0 }, 0]
        });
        save_for_inspection(&marks, &format!("oracle-fxaa-marks-{backend:?}"));
        eprintln!("{backend:?}: FXAA changed {changed} pixels ({shown} on the display), all among the {marked} its edge test marks ({ambiguous} within the margin)");
        assert_no_validation_messages(&r);
    }
}
