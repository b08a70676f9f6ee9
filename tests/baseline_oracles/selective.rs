//! Selective supersampling at an intermediate mask: classic where unflagged, the full-mask render where flagged.

use super::*;

/// How far the GPU's mask contrast may be from the host's f64 one: a mean over at most four
/// pairs of sums of three |c − ½(a + b)| on n/255 values, each term a few f32 ulps (~1e-7) off;
/// 1e-5 is far above that sum. Pixels within it of the threshold may go either way.
const MASK_MARGIN: f64 = 1e-5;

/// The host twin of mask.comp's contrast: over the four opposite neighbour pairs of the square
/// grid (W,E), (N,S), (NW,SE), (NE,SW) with both ends inside the screen (pairs reaching outside
/// are skipped, not clamped), the mean of Σ_rgb |c − ½(a + b)| on the one-ray-per-pixel frame's
/// display colours; 0 where no pair is inside (the corners).
fn mask_contrast(img: &Rgba8Image, x: u32, y: u32) -> f64 {
    let inside = |x: i64, y: i64| (0..i64::from(img.width)).contains(&x) && (0..i64::from(img.height)).contains(&y);
    let col = |x: i64, y: i64| img.pixel(x as u32, y as u32).map(|v| f64::from(v) / 255.0);
    let (x, y) = (i64::from(x), i64::from(y));
    let c = col(x, y);
    let (mut sum, mut pairs) = (0.0, 0u32);
    for ((ax, ay), (bx, by)) in [((-1, 0), (1, 0)), ((0, -1), (0, 1)), ((-1, -1), (1, 1)), ((1, -1), (-1, 1))] {
        let (a, b) = ((x + ax, y + ay), (x + bx, y + by));
        if !inside(a.0, a.1) || !inside(b.0, b.1) {
            continue;
        }
        let (pa, pb) = (col(a.0, a.1), col(b.0, b.1));
        sum += (0..3).map(|k| (c[k] - 0.5 * (pa[k] + pb[k])).abs()).sum::<f64>();
        pairs += 1;
    }
    if pairs == 0 {
        0.0
    } else {
        sum / f64::from(pairs)
    }
}

#[test]
fn selective_at_an_intermediate_mask_is_classic_where_unflagged_and_full_supersampling_where_flagged() {
    // The README's mask threshold: on the Cornell box some pixels (edges, the shadow's rim) are
    // flagged and most are not.
    const THRESHOLD: f32 = 0.05;
    for backend in BACKENDS {
        let mut r = renderer(backend, cornell_box());
        let (w, h) = (40u32, 32u32);
        let classic = render(&mut r, &settings(w, h, method(Method::Classic)), "classic");
        let contrast: Vec<f64> = (0..w * h).map(|k| mask_contrast(&classic.image, k % w, k / w)).collect();
        let t = f64::from(THRESHOLD);
        let flagged: Vec<bool> = contrast.iter().map(|&c| c >= t + MASK_MARGIN).collect();
        let unflagged: Vec<bool> = contrast.iter().map(|&c| c < t - MASK_MARGIN).collect();
        let n_flagged = flagged.iter().filter(|f| **f).count();
        let n_unflagged = unflagged.iter().filter(|f| **f).count();
        let n_ambiguous = (w * h) as usize - n_flagged - n_unflagged;
        assert!(
            n_flagged >= 20 && n_unflagged >= 20,
            "{backend:?}: {n_flagged} flagged, {n_unflagged} not: not an intermediate mask"
        );
        for n in [4u32, 8, 16] {
            let what = format!("{backend:?} N={n}");
            let sel = |t: f32| SamplingParams { selective_samples: n, mask_threshold: t, ..method(Method::Selective) };
            let full = render(&mut r, &settings(w, h, sel(0.0)), &format!("{what}: full mask"));
            let part = render(&mut r, &settings(w, h, sel(THRESHOLD)), &format!("{what}: mask {THRESHOLD}"));
            let is = |f: &Frame, k: usize| {
                f.hdr[k].map(f32::to_bits) == part.hdr[k].map(f32::to_bits) && f.image.pixels[k] == part.image.pixels[k]
            };
            for k in 0..(w * h) as usize {
                let (x, y) = (k as u32 % w, k as u32 / w);
                // Bit-exact both ways: an unflagged pixel keeps the one-ray trace's radiance and
                // display (the trace pass classic uses, same ray); a flagged pixel is combine.comp's
                // mean of the same N supersamples, at positions that depend only on the pixel and
                // the sample's index, summed in the same order as in the full-mask frame.
                let expect = |kind: &str, want: &Frame, name: &str| {
                    assert!(
                        is(want, k),
                        "{what}: {kind} ({x}, {y}) (contrast {}) is {:?} / {:?}, {name} {:?} / {:?}",
                        contrast[k],
                        part.hdr[k],
                        part.image.pixels[k],
                        want.hdr[k],
                        want.image.pixels[k]
                    )
                };
                if unflagged[k] {
                    expect("unflagged", &classic, "classic");
                } else if flagged[k] {
                    expect("flagged", &full, "full mask");
                } else {
                    assert!(is(&classic, k) || is(&full, k), "{what}: ({x}, {y}) at the threshold is neither");
                }
            }
            // The supersample counter: N for each pixel the GPU flagged, which is every flagged
            // pixel and possibly the ones within the margin.
            let traced = part.stats.levels[1].traced;
            let n64 = u64::from(n);
            assert!(
                traced >= n64 * n_flagged as u64 && traced <= n64 * (n_flagged + n_ambiguous) as u64,
                "{what}: {traced} supersamples for {n_flagged} flagged pixels (+{n_ambiguous} at the threshold)"
            );
            // Where it supersampled, it changed something (not a copy of classic).
            let differs = (0..(w * h) as usize).filter(|&k| flagged[k] && !is(&classic, k)).count();
            assert!(
                differs * 2 >= n_flagged,
                "{what}: only {differs} of {n_flagged} flagged pixels differ from classic"
            );
            save_for_inspection(&part.image, &format!("oracle-selective-{n}-{backend:?}"));
        }
        let mask = from_rgb8(w, h, |x, y| {
            let k = (y * w + x) as usize;
            if flagged[k] {
                [255, 255, 255]
            } else if unflagged[k] {
                [0, 0, 0]
            } else {
                [255, 0, 0]
            }
        });
        save_for_inspection(&mask, &format!("oracle-selective-mask-{backend:?}"));
        eprintln!(
            "{backend:?}: mask {THRESHOLD}: {n_flagged} flagged, {n_unflagged} not, {n_ambiguous} at the threshold"
        );
        assert_no_validation_messages(&r);
    }
}
