//! Upscale: the bilinear upscaler against a host resample of classic frames at its sample positions; the edge upscaler against the same radiance and a host twin of EASU + RCAS.

use super::*;

/// The upscaler's low-resolution size along an axis: src/sampling/plan.rs `baseline_plan`.
fn low_res(n: u32, scale: f32) -> u32 {
    ((n as f32 / scale).ceil() as u32).max(1)
}

/// Where the upscaler's low-resolution sample i sits along an axis of a `screen`-pixel screen,
/// and the classic pixel and offset that trace a ray through exactly that position.
///
/// The upscale level has origin 0 and spacing `scale` (`baseline_plan`), so level_trace's
/// `sample_position` puts sample i at (i + ½)·scale. A classic frame of the same screen size
/// (same `camera_dir` normalisation by the screen, same camera basis) with
/// `SamplingSettings::offset` o puts pixel x at o + (x + ½). For the scales tested every one of
/// these numbers is a small dyadic rational, so both sums are exact in f32 and the two frames
/// shoot bit-identical rays; the assertion checks that exactness instead of assuming it.
fn classic_pixel_for(i: u32, scale: f32, screen: u32) -> (u32, f32) {
    let p = (i as f32 + 0.5) * scale;
    // The last sample may lie past the screen's last pixel centre (ceil): take the last pixel and
    // a larger offset rather than a pixel outside the frame.
    let x = ((p - 0.5).round() as u32).min(screen - 1);
    let o = p - 0.5 - x as f32;
    assert_eq!(o + (x as f32 + 0.5), p, "scale {scale}: sample {i} at {p} is not exact as pixel {x} + {o}");
    (x, o)
}

/// The low-resolution frame the upscaler resamples (its `pre_radiance` and `pre_display`), built
/// from classic frames of the full screen traced at the upscaler's sample positions: one classic
/// frame per distinct (x offset, y offset) pair, each sample read from the pixel that traced it.
struct LowRes {
    width: u32,
    height: u32,
    radiance: Vec<[f32; 3]>,
    display: Vec<[u8; 3]>,
    classic_frames: usize,
}

impl LowRes {
    fn trace(r: &mut Renderer, width: u32, height: u32, scale: f32, what: &str) -> LowRes {
        let (lw, lh) = (low_res(width, scale), low_res(height, scale));
        let xs: Vec<(u32, f32)> = (0..lw).map(|i| classic_pixel_for(i, scale, width)).collect();
        let ys: Vec<(u32, f32)> = (0..lh).map(|j| classic_pixel_for(j, scale, height)).collect();
        let mut frames: HashMap<(u32, u32), Frame> = HashMap::new();
        let mut radiance = Vec::with_capacity((lw * lh) as usize);
        let mut display = Vec::with_capacity((lw * lh) as usize);
        for &(y, oy) in &ys {
            for &(x, ox) in &xs {
                let f = frames.entry((ox.to_bits(), oy.to_bits())).or_insert_with(|| {
                    let s = SamplingParams { offset: [ox, oy], ..method(Method::Classic) };
                    render(r, &settings(width, height, s), &format!("{what}: classic at offset ({ox}, {oy})"))
                });
                let k = (y * width + x) as usize;
                radiance.push(rgb(f.hdr[k]));
                let d = f.image.pixels[k];
                display.push([d[0], d[1], d[2]]);
            }
        }
        LowRes { width: lw, height: lh, radiance, display, classic_frames: frames.len() }
    }

    fn clamped(&self, i: i64, j: i64) -> usize {
        let i = i.clamp(0, i64::from(self.width) - 1);
        let j = j.clamp(0, i64::from(self.height) - 1);
        (j * i64::from(self.width) + i) as usize
    }
}

/// upscale.comp's source coordinates of screen pixel x: (x + ½)/scale − ½ (source texel centres
/// at integers).
fn source_coord(x: u32, scale: f32) -> f64 {
    (f64::from(x) + 0.5) / f64::from(scale) - 0.5
}

/// The host twin of upscale.comp's radiance: bilinear between the 2×2 source texels around the
/// screen pixel's source coordinates, texel indices clamped to the source (edge clamping), in
/// f64. Each value comes with the largest value per channel of the 4×4 texels around it, the scale
/// of the tolerance (4×4 so that a floor flipping at an integer coordinate is covered too).
fn host_bilinear(low: &LowRes, width: u32, height: u32, scale: f32) -> Vec<([f32; 3], [f32; 3])> {
    let mut out = Vec::with_capacity((width * height) as usize);
    for y in 0..height {
        for x in 0..width {
            let (u, v) = (source_coord(x, scale), source_coord(y, scale));
            let (bu, bv) = (u.floor(), v.floor());
            let (fu, fv) = (u - bu, v - bv);
            let (bi, bj) = (bu as i64, bv as i64);
            let at = |i: i64, j: i64, c: usize| f64::from(low.radiance[low.clamped(bi + i, bj + j)][c]);
            let mut value = [0.0f32; 3];
            let mut scale_of = [0.0f32; 3];
            for c in 0..3 {
                let top = at(0, 0, c) * (1.0 - fu) + at(1, 0, c) * fu;
                let bottom = at(0, 1, c) * (1.0 - fu) + at(1, 1, c) * fu;
                value[c] = (top * (1.0 - fv) + bottom * fv) as f32;
                for j in -1..=2 {
                    for i in -1..=2 {
                        scale_of[c] = scale_of[c].max(at(i, j, c) as f32);
                    }
                }
            }
            out.push((value, scale_of));
        }
    }
    out
}

/// How far the GPU's upscaled radiance may be from the f64 host resample, relative to the
/// largest texel value around the pixel. The GPU computes u = (x + ½)/scale − ½ in f32 (Vulkan's
/// division: 2.5 ulp) and f = u − ⌊u⌋, so f is off by at most a few ulp of u: u < 32 on these
/// screens, ulp 2^-19 ≈ 1.9e-6, so |Δf| ≤ 1e-5 on each axis; the radiance error is |Δf| times the
/// texel difference on each axis plus the two mixes' rounding (a few f32 ulp, ~5e-7 of the
/// largest texel). 4e-5 is twice that sum. A half-texel or one-pixel shift moves f by ≥ 1/6 and
/// is off by a sixth of the texel difference at every edge: 4000 times the tolerance.
const UPSCALE_REL_TOL: f32 = 4e-5;

/// Pixels (index, channel, GPU, host, tolerance) where `gpu` is outside the oracle's tolerance.
fn upscale_mismatches(
    gpu: &[[f32; 4]],
    oracle: &[([f32; 3], [f32; 3])],
    width: u32,
    shift_x: i64,
) -> Vec<(usize, usize, f32, f32, f32)> {
    let mut bad = Vec::new();
    for (k, g) in gpu.iter().enumerate() {
        let (x, y) = ((k as u32 % width) as i64, (k as u32 / width) as i64);
        let xs = (x + shift_x).clamp(0, i64::from(width) - 1);
        let (value, around) = oracle[(y * i64::from(width) + xs) as usize];
        for c in 0..3 {
            let tol = UPSCALE_REL_TOL * around[c] + 1e-7;
            if (g[c] - value[c]).abs() > tol {
                bad.push((k, c, g[c], value[c], tol));
            }
        }
    }
    bad
}

/// Screen sizes and scales: 1.5 (non-integer: the low-resolution samples fall between screen
/// pixels, at two offsets ±¼ along each axis, and 40/1.5 is not whole), 2 (the default; every
/// sample half-way between four pixels) and 3 (odd: every third screen pixel sits exactly on a
/// sample, and 40/3 is not whole: the last row of samples, at y = 40.5, lies past the screen and
/// is traced by classic pixel 39 at offset 1). At every scale the first screen row and column
/// read texel −1 and the last read texel n, so upscale.comp's clamp is exercised on all four
/// sides. Each scale costs one upscale frame and one classic frame per distinct offset pair
/// (4, 1 and 2).
const UPSCALE_CASES: [(u32, u32, f32); 3] = [(48, 40, 1.5), (48, 40, 2.0), (48, 40, 3.0)];

#[test]
fn bilinear_upscale_is_a_host_bilinear_resample_of_classic_frames_at_its_sample_positions() {
    for backend in BACKENDS {
        let mut r = renderer(backend, cornell_box());
        for (w, h, scale) in UPSCALE_CASES {
            let what = format!("{backend:?} bilinear ×{scale} {w}x{h}");
            let low = LowRes::trace(&mut r, w, h, scale, &what);
            assert_has_contrast(&low.radiance, &format!("{what}: the low-resolution oracle"));
            let oracle = host_bilinear(&low, w, h, scale);
            let s = SamplingParams { scale, upscaler: Upscaler::Bilinear, ..method(Method::Upscale) };
            let up = render(&mut r, &settings(w, h, s), &what);
            assert_eq!(up.stats.samples_traced, u64::from(low.width * low.height), "{what}: traced samples");

            let bad = upscale_mismatches(&up.hdr, &oracle, w, 0);
            assert!(
                bad.is_empty(),
                "{what}: {} channel values off the host resample (pixel, channel, gpu, host, tol), first: {:?}",
                bad.len(),
                &bad[..bad.len().min(8)]
            );
            // The comparison can fail: the same frame against the oracle shifted by one pixel
            // fails at many pixels (every vertical edge of the box).
            let shifted = upscale_mismatches(&up.hdr, &oracle, w, 1);
            assert!(shifted.len() >= 20, "{what}: a one-pixel shift is only {} values off", shifted.len());

            // The display colour is the tone-mapped bilinear radiance (mode 0): the host twin of
            // the tone map, within one 8-bit step (pow/rounding differences).
            for (k, (p, q)) in up.image.pixels.iter().zip(&up.hdr).enumerate() {
                for c in 0..3 {
                    let expect = trisample::tonemap::display(q[c], 1.0) * 255.0;
                    assert!(
                        (f32::from(p[c]) - expect).abs() <= 1.0,
                        "{what}: pixel {k} channel {c} display {} for radiance {} (expected {expect})",
                        p[c],
                        q[c]
                    );
                }
            }
            let tag = format!("{scale}").replace('.', "_");
            save_for_inspection(&up.image, &format!("oracle-upscale-bilinear-x{tag}-{backend:?}"));
            let host = from_rgb8(w, h, |x, y| {
                oracle[(y * w + x) as usize].0.map(|v| (trisample::tonemap::display(v, 1.0) * 255.0).round() as u8)
            });
            save_for_inspection(&host, &format!("oracle-upscale-host-x{tag}-{backend:?}"));
            eprintln!("{what}: {} classic frames for the oracle, matches", low.classic_frames);
        }
        assert_no_validation_messages(&r);
    }
}

/// The screen pixels whose edge-upscaled display only reads one colour: all twelve EASU taps
/// (the 4×4 source texels around the position without its corners, which also hold every texel
/// its gradients read) of the pixel and of its four neighbours (RCAS reads them) have the same
/// 8-bit display colour. Returns that colour per pixel, None where it is not flat.
fn flat_display(low: &LowRes, width: u32, height: u32, scale: f32) -> Vec<Option<[u8; 3]>> {
    let taps = |x: u32, y: u32| -> Option<[u8; 3]> {
        let (u, v) = (source_coord(x, scale), source_coord(y, scale));
        let (bi, bj) = (u.floor() as i64, v.floor() as i64);
        let first = low.display[low.clamped(bi, bj)];
        for j in -1..=2i64 {
            for i in -1..=2i64 {
                if (i == -1 || i == 2) && (j == -1 || j == 2) {
                    continue;
                }
                if low.display[low.clamped(bi + i, bj + j)] != first {
                    return None;
                }
            }
        }
        Some(first)
    };
    let mut out = Vec::with_capacity((width * height) as usize);
    for y in 0..height {
        for x in 0..width {
            let c = taps(x, y);
            let neighbours = [(-1i64, 0i64), (1, 0), (0, -1), (0, 1)].map(|(dx, dy)| {
                let nx = (i64::from(x) + dx).clamp(0, i64::from(width) - 1) as u32;
                let ny = (i64::from(y) + dy).clamp(0, i64::from(height) - 1) as u32;
                taps(nx, ny)
            });
            out.push(if c.is_some() && neighbours.iter().all(|n| *n == c) { c } else { None });
        }
    }
    out
}

/// Rec. 601 luma of a display colour (post.glsl).
fn luma3(c: [f32; 3]) -> f32 {
    0.299 * c[0] + 0.587 * c[1] + 0.114 * c[2]
}

/// packUnorm4x8 of one channel.
fn unorm8(v: f32) -> u8 {
    (v.clamp(0.0, 1.0) * 255.0).round() as u8
}

/// How close to a rounding tie (n + ½ steps) an EASU value must be for the host and the GPU to
/// possibly round it differently. The GPU's weighted mean differs from the twin's by f32 rounding
/// of sin, sqrt and the divisions, ~1e-6 relative, ~1e-4 of a step; 1e-3 is ten times that.
/// Exact ties are structural, not rare: at ×1.5 every third screen column has u = n + ½, where
/// the taps are symmetric and a two-valued neighbourhood gives exactly ½ step (packUnorm's
/// rounding of ½ is implementation-defined: lavapipe rounds it down where Rust rounds up).
const EASU_TIE: f32 = 1e-3;

/// The host twin of upscale.comp's edge path (`easu`), in f32 like the shader, on the
/// low-resolution display image: the screen's EASU image as the sharpening pass reads it, each
/// pixel with whether a channel is within `EASU_TIE` of a rounding tie.
fn host_easu(low: &LowRes, width: u32, height: u32, scale: f32) -> Vec<([u8; 3], bool)> {
    let disp = |i: i32, j: i32| low.display[low.clamped(i64::from(i), i64::from(j))].map(|v| f32::from(v) / 255.0);
    let gradient =
        |i: i32, j: i32| [luma3(disp(i + 1, j)) - luma3(disp(i - 1, j)), luma3(disp(i, j + 1)) - luma3(disp(i, j - 1))];
    let mix = |a: f32, b: f32, t: f32| a * (1.0 - t) + b * t;
    let lanczos2 = |x2: f32| {
        if x2 >= 4.0 {
            return 0.0;
        }
        let x = x2.sqrt();
        if x < 1e-5 {
            return 1.0;
        }
        let a = std::f32::consts::PI * x;
        (a.sin() / a) * ((0.5 * a).sin() / (0.5 * a))
    };
    let mut out = Vec::with_capacity((width * height) as usize);
    for y in 0..height {
        for x in 0..width {
            let u = [(x as f32 + 0.5) / scale - 0.5, (y as f32 + 0.5) / scale - 0.5];
            let base = [u[0].floor() as i32, u[1].floor() as i32];
            let f = [u[0] - base[0] as f32, u[1] - base[1] as f32];
            let (g00, g10) = (gradient(base[0], base[1]), gradient(base[0] + 1, base[1]));
            let (g01, g11) = (gradient(base[0], base[1] + 1), gradient(base[0] + 1, base[1] + 1));
            let g = [0, 1].map(|c| mix(mix(g00[c], g10[c], f[0]), mix(g01[c], g11[c], f[0]), f[1]));
            let len2 = g[0] * g[0] + g[1] * g[1];
            let strength = (len2.sqrt() * 2.0).clamp(0.0, 1.0);
            let across = if len2 > 1e-12 { [g[0] / len2.sqrt(), g[1] / len2.sqrt()] } else { [1.0, 0.0] };
            let along = [-across[1], across[0]];
            let stretch_along = 1.0 / (1.0 + (2.0f32.sqrt() - 1.0) * strength);
            let stretch_across = 1.0 + 0.25 * strength;
            let (mut sum, mut wsum) = ([0.0f32; 3], 0.0f32);
            for j in -1..=2 {
                for i in -1..=2 {
                    if (i == -1 || i == 2) && (j == -1 || j == 2) {
                        continue;
                    }
                    let d = [(base[0] + i) as f32 - u[0], (base[1] + j) as f32 - u[1]];
                    let a = (d[0] * across[0] + d[1] * across[1]) * stretch_across;
                    let b = (d[0] * along[0] + d[1] * along[1]) * stretch_along;
                    let w = lanczos2(a * a + b * b);
                    let c = disp(base[0] + i, base[1] + j);
                    for k in 0..3 {
                        sum[k] += w * c[k];
                    }
                    wsum += w;
                }
            }
            let corners = [(0, 0), (1, 0), (0, 1), (1, 1)].map(|(i, j)| disp(base[0] + i, base[1] + j));
            let mut tie = false;
            let value = [0, 1, 2].map(|k| {
                let lo = corners.iter().map(|c| c[k]).fold(f32::MAX, f32::min);
                let hi = corners.iter().map(|c| c[k]).fold(f32::MIN, f32::max);
                let v = (sum[k] / wsum.max(1e-6)).clamp(lo, hi) * 255.0;
                tie |= ((v - v.floor()) - 0.5).abs() < EASU_TIE;
                v.round() as u8
            });
            out.push((value, tie));
        }
    }
    out
}

/// The host twin of sharpen.comp (RCAS at `sharpness` stops) of an 8-bit image.
fn host_rcas(img: &[[u8; 3]], width: u32, height: u32, sharpness: f32) -> Vec<[u8; 3]> {
    let at = |x: i64, y: i64| {
        let x = x.clamp(0, i64::from(width) - 1);
        let y = y.clamp(0, i64::from(height) - 1);
        img[(y * i64::from(width) + x) as usize].map(|v| f32::from(v) / 255.0)
    };
    let mut out = Vec::with_capacity(img.len());
    for y in 0..i64::from(height) {
        for x in 0..i64::from(width) {
            let c = at(x, y);
            let ns = [at(x, y - 1), at(x, y + 1), at(x - 1, y), at(x + 1, y)];
            let mut lobe3 = f32::MIN;
            for k in 0..3 {
                let lo = ns.iter().map(|p| p[k]).fold(c[k], f32::min);
                let hi = ns.iter().map(|p| p[k]).fold(c[k], f32::max);
                let to_black = -lo / (4.0 * hi).max(1e-6);
                let to_white = (1.0 - hi) / (4.0 * lo - 4.0).min(-1e-6);
                lobe3 = lobe3.max(to_black.max(to_white));
            }
            let lobe = (-0.1875f32).max(lobe3.min(0.0)) * (-sharpness).exp2();
            out.push([0, 1, 2].map(|k| {
                let sum = ns[0][k] + ns[1][k] + ns[2][k] + ns[3][k];
                unorm8((c[k] + lobe * sum) / (1.0 + 4.0 * lobe))
            }));
        }
    }
    out
}

#[test]
fn edge_upscale_radiance_is_the_bilinear_oracle_and_its_display_matches_it_where_flat() {
    // Two scales (1.5 and 2) on both back-ends: the edge path differs from bilinear only in its
    // display passes, so ×3 adds nothing the bilinear test does not cover.
    for backend in BACKENDS {
        let mut r = renderer(backend, cornell_box());
        for (w, h, scale) in &UPSCALE_CASES[..2] {
            let (w, h, scale) = (*w, *h, *scale);
            let what = format!("{backend:?} edge ×{scale} {w}x{h}");
            let low = LowRes::trace(&mut r, w, h, scale, &what);
            let oracle = host_bilinear(&low, w, h, scale);
            let edge = render(&mut r, &settings(w, h, SamplingParams { scale, ..method(Method::Upscale) }), &what);
            let s = SamplingParams { scale, upscaler: Upscaler::Bilinear, ..method(Method::Upscale) };
            let bilinear = render(&mut r, &settings(w, h, s), &format!("{what}: bilinear"));
            // upscale.comp: "The radiance is always bilinear" — the edge upscaler only changes
            // the display image.
            let bad = upscale_mismatches(&edge.hdr, &oracle, w, 0);
            assert!(
                bad.is_empty(),
                "{what}: radiance off the bilinear oracle at {} values: {:?}",
                bad.len(),
                &bad[..bad.len().min(8)]
            );

            // Where every texel EASU and RCAS read has one display colour C, EASU's weighted mean
            // is clamped to the 2×2 range [C, C] (exactly C) and RCAS of five equal pixels is C up
            // to f32 rounding far below half a step; the bilinear display is the tone map of a
            // blend of radiances that all map to C, so C too up to the rounding of the curve. One
            // step of tolerance covers both.
            let flat = flat_display(&low, w, h, scale);
            let n_flat = flat.iter().flatten().count();
            // Few neighbourhoods are flat to the 8-bit step (the box's walls shade smoothly, not
            // flatly: 241 pixels at ×1.5, 66 at ×2 on lavapipe), so the floor is absolute; the twin
            // below covers the rest of the image.
            assert!(n_flat >= 40, "{what}: only {n_flat} of {} pixels are flat; the check is empty", w * h);
            for (k, c) in flat.iter().enumerate() {
                let Some(c) = c else { continue };
                let (e, b) = (edge.image.pixels[k], bilinear.image.pixels[k]);
                for ch in 0..3 {
                    assert!(
                        e[ch].abs_diff(c[ch]) <= 1 && e[ch].abs_diff(b[ch]) <= 1,
                        "{what}: flat pixel ({}, {}) channel {ch}: edge {e:?}, bilinear {b:?}, source colour {c:?}",
                        k as u32 % w,
                        k as u32 / w
                    );
                }
            }
            // The whole display against a host twin of EASU then RCAS (f32 like the shaders).
            // Where none of the five EASU pixels RCAS reads is near a rounding tie, the twin's
            // 8-bit EASU image is the GPU's, so RCAS reads the same inputs and the outputs differ
            // only by f32 rounding inside RCAS (~1e-6, far below a step): at most one step where
            // the output lands on a rounding boundary. Near a tie, one EASU step can change RCAS's
            // lobe discontinuously (a channel's minimum at 0 cancels the sharpening), so those
            // pixels are only counted, and must be few.
            let easu = host_easu(&low, w, h, scale);
            let easu8: Vec<[u8; 3]> = easu.iter().map(|e| e.0).collect();
            let twin = host_rcas(&easu8, w, h, SamplingParams::default().sharpness);
            let tie_near = |x: u32, y: u32| {
                [(0i64, 0i64), (0, -1), (0, 1), (-1, 0), (1, 0)].iter().any(|(dx, dy)| {
                    let nx = (i64::from(x) + dx).clamp(0, i64::from(w) - 1) as u32;
                    let ny = (i64::from(y) + dy).clamp(0, i64::from(h) - 1) as u32;
                    easu[(ny * w + nx) as usize].1
                })
            };
            let (mut off, mut ties) = (0usize, 0usize);
            for (k, (g, t)) in edge.image.pixels.iter().zip(&twin).enumerate() {
                let (x, y) = (k as u32 % w, k as u32 / w);
                if tie_near(x, y) {
                    ties += 1;
                    continue;
                }
                let d = (0..3).map(|c| g[c].abs_diff(t[c])).max().unwrap_or(0);
                off += (d > 0) as usize;
                assert!(d <= 1, "{what}: pixel ({x}, {y}) {g:?}, host EASU+RCAS {t:?}");
            }
            assert!(ties * 10 <= (w * h) as usize, "{what}: {ties} pixels near an EASU rounding tie");
            assert!(off * 100 <= (w * h) as usize, "{what}: {off} pixels a step off the host EASU+RCAS");
            let tag = format!("{scale}").replace('.', "_");
            save_for_inspection(
                &from_rgb8(w, h, |x, y| twin[(y * w + x) as usize]),
                &format!("oracle-upscale-edge-host-x{tag}-{backend:?}"),
            );
            eprintln!("{what}: host EASU+RCAS: {off} pixels a step off, {ties} near a tie not compared");
            // Not black or flat.
            let disp: Vec<[f32; 3]> =
                edge.image.pixels.iter().map(|p| [p[0], p[1], p[2]].map(|v| f32::from(v) / 255.0)).collect();
            assert_has_contrast(&disp, &format!("{what}: display"));
            save_for_inspection(&edge.image, &format!("oracle-upscale-edge-x{tag}-{backend:?}"));
            eprintln!("{what}: {n_flat} flat pixels match bilinear");
        }
        assert_no_validation_messages(&r);
    }
}
