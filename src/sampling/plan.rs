//! The pass sequence of a frame for each method — the paper's algorithm in one place: trace
//! level 0 in full; for each finer level refine it (decide on the coarser level, contrast ≥ τ;
//! then reuse, mark for tracing, or interpolate each sample) and trace the marked samples; then
//! resolve the finest level to the screen.
//!
//! The finest level holds S² samples a pixel, so it is processed in strips of whole screen rows:
//! refine, trace and resolve one strip, then the next. Only one strip is ever in memory, so a
//! frame's memory follows the screen, not S² (`memory.rs`); the levels above it are at most a
//! quarter of its size and are kept whole, and are decided on once for all the strips.

use super::levels::{plan_levels, with_finest_pattern, Level, Pattern};
use super::{Coverage, Grid, Lattice, SamplingSettings, Scheme, Upscaler};
use crate::setting::{Setting, SettingError};
use anyhow::Result;

/// Rows [first, first + count) of a level, or of the screen.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Rows {
    pub first: u32,
    pub count: u32,
}

impl Rows {
    pub fn all(height: u32) -> Rows {
        Rows { first: 0, count: height }
    }
}

/// One step of a frame, executed by the renderer as a GPU pass.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Step {
    /// Trace every sample of `rows` of a level.
    TraceAll { level: usize, rows: Rows },
    /// Contrast of every sample of a level, flagged where d ≥ τ.
    Decide { level: usize },
    /// `--coverage thin`: flag the samples of a decided level within one spacing of a projected
    /// sliver of the scene (one invocation per world triangle, `shaders/cover.comp`).
    Cover { level: usize },
    /// Refine `rows` of `level`: each sample is reused, marked for tracing, or interpolated from
    /// `level − 1`, by the flags of `level − 1`.
    Refine { level: usize, rows: Rows },
    /// Trace the samples of `rows` of a level that the refinement before it marked.
    TraceMarked { level: usize, rows: Rows },
    /// Finest-level rows → `rows` of the screen (tri → square, then an S×S box), tone mapped.
    Resolve { rows: Rows },
    /// fxaa: the edge blend of the one-ray-per-pixel frame to the screen.
    Fxaa,
    /// upscale: the low-resolution frame to the screen (bilinear, or EASU).
    Upscale,
    /// upscale, edge: RCAS sharpening of what EASU made.
    Sharpen,
    /// checkerboard: trace the pixels with x + y even.
    TraceCheckerboard,
    /// checkerboard: the other pixels from their four neighbours.
    Reconstruct,
    /// selective: list the pixels whose contrast is at least the mask threshold.
    Mask,
    /// selective: trace the listed pixels' supersamples.
    TraceSamples,
    /// selective: each listed pixel becomes the mean of its supersamples.
    Combine,
    /// temporal: one primary ray at each pixel centre, its first hit (object, depth, normal) for
    /// reprojection and the history test.
    PixelHits,
    /// temporal, quad and tri: which pixels keep history (the blend's test at each pixel), read by
    /// the decisions, which refine wherever it was lost.
    HistoryCheck,
    /// hysteresis: the level's flags kept for the next frame's decision on it.
    Remember { level: usize },
    /// temporal: the previous frames' result reprojected, tested and blended with this frame's.
    Temporal,
    /// A debug view, last (`View::Traced`): each pixel of the finished frame tinted by the share of
    /// its finest-level samples traced this frame.
    ShowTraced,
}

/// What a baseline method does after its one level (`Post::None` for the paper's methods).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Post {
    None,
    Fxaa,
    /// `edge`: EASU then RCAS (else bilinear).
    Upscale {
        edge: bool,
    },
    Checkerboard,
    /// Supersamples a flagged pixel.
    Selective {
        samples: u32,
    },
}

/// The levels and steps of one frame.
#[derive(Clone, Debug, PartialEq)]
pub struct FramePlan {
    pub levels: Vec<Level>,
    pub steps: Vec<Step>,
    /// Finest samples per screen pixel along each axis (the resolve's box size).
    pub ss: u32,
    /// One plain level at S = 1 (classic): its trace writes the screen itself, no resolve.
    pub direct: bool,
    /// Rows of the finest level held at once (0 when direct).
    pub strip_rows: u32,
    pub post: Post,
    /// Geometry-aware decisions: the levels a finer one is decided from keep their first hits.
    pub geometry: bool,
    /// Texture detail on the nested lattice: the levels a finer one is interpolated from also keep
    /// each sample's colour with its texture at the level's own footprint, which the finer level
    /// interpolates (the finest footprint's colour is what it reuses). Set from the settings; the
    /// renderer clears it for a scene without base-colour textures, where every footprint gives
    /// the same colour, before it allocates (so `level_bytes` of such a frame counts none).
    pub prefiltered: bool,
    /// Reuse across frames: the frame ends with `PixelHits` and `Temporal`.
    pub temporal: bool,
    /// The screen, in pixels.
    pub screen: [u32; 2],
}

/// What one GPU counter slot of a frame counts: a level, or selective's supersamples.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CountedLevel {
    pub index: u32,
    pub width: u32,
    pub height: u32,
    /// Samples the slot's passes may trace (a checkerboard level: its half of the pixels;
    /// selective's supersamples: N a pixel).
    pub samples: u64,
}

impl FramePlan {
    /// The frame's counter slots in order: its levels (checkerboard: the traced half), then, for
    /// selective supersampling, its supersamples as "level 1".
    pub fn counted_levels(&self) -> Vec<CountedLevel> {
        let mut out: Vec<CountedLevel> = self
            .levels
            .iter()
            .map(|l| CountedLevel { index: l.index, width: l.width, height: l.height, samples: l.held_samples() })
            .collect();
        let l0 = self.levels[0];
        match self.post {
            Post::Checkerboard => out[0].samples = checkerboard_samples(l0.width, l0.height),
            Post::Selective { samples } => out.push(CountedLevel {
                index: 1,
                width: l0.width,
                height: l0.height,
                samples: l0.samples() * u64::from(samples),
            }),
            _ => {}
        }
        if self.temporal {
            // The pixel-hit rays, counted apart from the levels'.
            let index = out.len() as u32;
            out.push(CountedLevel {
                index,
                width: self.screen[0],
                height: self.screen[1],
                samples: self.screen_pixels(),
            });
        }
        out
    }

    fn screen_pixels(&self) -> u64 {
        u64::from(self.screen[0]) * u64::from(self.screen[1])
    }

    pub fn finest(&self) -> &Level {
        self.levels.last().expect("a plan has at least one level")
    }

    /// The levels whose flags each frame keeps for the next (`--hysteresis`).
    pub fn remembered_levels(&self) -> impl Iterator<Item = usize> + '_ {
        self.steps.iter().filter_map(|s| match s {
            Step::Remember { level } => Some(*level),
            _ => None,
        })
    }

    /// Whether the finest level may be lazy: it has a coarser level to be computed from and is
    /// resolved (not written to the screen by its trace). Frames make it lazy unless captured
    /// (a capture reads the whole level back).
    pub fn lazy_finest(&self) -> bool {
        !self.direct && self.levels.len() > 1
    }

    /// Ends the frame with the traced-samples view (`Step::ShowTraced`): frames that refine only,
    /// since the view reads the finest level's traced bits.
    pub fn show_traced(&mut self) -> Result<()> {
        if self.levels.len() < 2 {
            let problem = "the traced-samples view needs a frame that refines (quad or tri with two levels or more)";
            return Err(SettingError::new(Setting::View, "traced", problem).into());
        }
        self.steps.push(Step::ShowTraced);
        Ok(())
    }

    /// Timed passes of the frame (the size of its timestamp pool).
    pub fn passes(&self) -> u32 {
        self.steps.len() as u32
    }
}

/// Pixels (x, y) with x + y even in a w×h image: what a checkerboard frame traces.
pub fn checkerboard_samples(w: u32, h: u32) -> u64 {
    let (w, h) = (u64::from(w), u64::from(h));
    // Even rows hold ⌈w/2⌉ of them, odd rows ⌊w/2⌋.
    h.div_ceil(2) * w.div_ceil(2) + (h / 2) * (w / 2)
}

/// Strip height: whole screen rows (a multiple of S) that are also whole rows of 8×8 traced-bit
/// blocks, as many as fit `budget` samples (at least one block row), or the whole level.
fn strip_rows(fine: &Level, ss: u32, budget: u64) -> u32 {
    let unit = ss.max(8);
    let rows = budget / u64::from(fine.width).max(1);
    if rows >= u64::from(fine.height) {
        return fine.height;
    }
    ((rows as u32) / unit * unit).max(unit).min(fine.height)
}

/// The frame of the methods users pick instead of supersampling: one level at the
/// screen's rate (the upscaler's: 1/scale of it) whose trace writes radiance and display colour
/// directly, then their own passes.
fn baseline_plan(width: u32, height: u32, s: &SamplingSettings) -> Result<FramePlan> {
    let mut level = plan_levels(width, height, 1, 1, false, Lattice::Centred)?[0];
    if let Scheme::Upscale(u) = s.scheme {
        let down = |n: u32| ((n as f32 / u.scale).ceil() as u32).max(1);
        level.width = down(width);
        level.height = down(height);
        level.spacing = u.scale;
    }
    level.origin = [level.origin[0] + s.offset[0], level.origin[1] + s.offset[1]];
    let all = Step::TraceAll { level: 0, rows: Rows::all(level.height) };
    let (post, steps) = match s.scheme {
        Scheme::Fxaa => (Post::Fxaa, vec![all, Step::Fxaa]),
        Scheme::Upscale(u) if u.upscaler == Upscaler::Edge => {
            (Post::Upscale { edge: true }, vec![all, Step::Upscale, Step::Sharpen])
        }
        Scheme::Upscale(_) => (Post::Upscale { edge: false }, vec![all, Step::Upscale]),
        Scheme::Checkerboard => (Post::Checkerboard, vec![Step::TraceCheckerboard, Step::Reconstruct]),
        Scheme::Selective(sel) => {
            (Post::Selective { samples: sel.samples }, vec![all, Step::Mask, Step::TraceSamples, Step::Combine])
        }
        _ => unreachable!("baseline_plan is for the methods with their own passes"),
    };
    Ok(FramePlan {
        levels: vec![level],
        steps,
        ss: 1,
        direct: true,
        strip_rows: 0,
        post,
        geometry: false,
        prefiltered: false,
        temporal: false,
        screen: [width, height],
    })
}

pub fn plan_frame(width: u32, height: u32, s: &SamplingSettings) -> Result<FramePlan> {
    s.validate()?;
    let ss = s.effective_ss();
    let mut levels = match &s.scheme {
        Scheme::Fxaa | Scheme::Upscale(_) | Scheme::Checkerboard | Scheme::Selective(_) => {
            return baseline_plan(width, height, s)
        }
        Scheme::Classic | Scheme::Ssaa { .. } => plan_levels(width, height, ss, 1, false, Lattice::Centred)?,
        Scheme::Rgss => {
            let mut l = plan_levels(width, height, 2, 1, false, Lattice::Centred)?;
            l[0].pattern = Pattern::Rgss;
            l
        }
        Scheme::Adaptive(a) => {
            let mut l = plan_levels(width, height, ss, a.levels, a.grid == Grid::Tri, a.lattice)?;
            if let Some((pattern, _)) = a.finest.pattern() {
                with_finest_pattern(&mut l, pattern, a.lattice);
            }
            l
        }
    };
    for l in &mut levels {
        l.origin = [l.origin[0] + s.offset[0], l.origin[1] + s.offset[1]];
    }
    let finest = *levels.last().expect("at least one level");
    let direct = levels.len() == 1 && ss == 1 && finest.pattern == Pattern::Quad;
    if direct {
        let steps = vec![Step::TraceAll { level: 0, rows: Rows::all(finest.height) }];
        let plan = FramePlan {
            levels,
            steps,
            ss,
            direct,
            strip_rows: 0,
            post: Post::None,
            geometry: false,
            prefiltered: false,
            temporal: false,
            screen: [width, height],
        };
        return Ok(with_temporal(plan, s.temporal));
    }
    let n = levels.len();
    let mut steps = coarse_level_steps(&levels, s);
    let budget = if s.strip_samples == 0 { u64::from(width) * u64::from(height) } else { s.strip_samples };
    let strip = strip_rows(&finest, ss, budget);
    push_finest_strips(&mut steps, &finest, n, ss, strip);
    let geometry = n > 1 && s.metric().uses_geometry();
    let prefiltered = n > 1 && s.metric().uses_texture_detail() && s.lattice() == Lattice::Nested;
    let plan = FramePlan {
        levels,
        steps,
        ss,
        direct,
        strip_rows: strip,
        post: Post::None,
        geometry,
        prefiltered,
        temporal: false,
        screen: [width, height],
    };
    Ok(with_temporal(plan, s.temporal))
}

/// The steps of every level above the finest: the coarsest traced whole, each level between
/// decided from the one above it, refined and its marked samples traced, and the decision the
/// finest level refines from (no steps with one level).
fn coarse_level_steps(levels: &[Level], s: &SamplingSettings) -> Vec<Step> {
    let n = levels.len();
    let mut steps = Vec::new();
    if n > 1 {
        steps.push(Step::TraceAll { level: 0, rows: Rows::all(levels[0].height) });
    }
    let cover = s.adaptive().is_some_and(|a| a.coverage == Coverage::Thin);
    let deciding = Deciding { cover, remember: s.shape().hysteresis };
    for (level, l) in levels.iter().enumerate().take(n - 1).skip(1) {
        push_decide(&mut steps, level - 1, deciding);
        steps.push(Step::Refine { level, rows: Rows::all(l.height) });
        steps.push(Step::TraceMarked { level, rows: Rows::all(l.height) });
    }
    if n > 1 {
        // The finest level's strips all refine from one decision on the level above it.
        push_decide(&mut steps, n - 2, deciding);
    }
    steps
}

/// The finest level (index n - 1) strip by strip, `strip` rows at a time: refined and traced
/// (traced whole when it is the only level), then resolved onto the screen's matching rows.
fn push_finest_strips(steps: &mut Vec<Step>, finest: &Level, n: usize, ss: u32, strip: u32) {
    let mut first = 0;
    while first < finest.height {
        let rows = Rows { first, count: strip.min(finest.height - first) };
        if n > 1 {
            steps.push(Step::Refine { level: n - 1, rows });
            steps.push(Step::TraceMarked { level: n - 1, rows });
        } else {
            steps.push(Step::TraceAll { level: 0, rows });
        }
        steps.push(Step::Resolve { rows: Rows { first: first / ss, count: rows.count / ss } });
        first += rows.count;
    }
}

/// What a decided level's steps add to each frame beyond the decision itself.
#[derive(Clone, Copy)]
struct Deciding {
    /// `--coverage thin`: the slivers' flags too.
    cover: bool,
    /// `--hysteresis`: the flags kept for the next frame's decision.
    remember: bool,
}

/// The decision on `level`; with coverage the slivers' flags on the same level after it (both
/// only OR flag bits in, so the order is free; after keeps decide's captured flags its own); with
/// hysteresis, last, the level's flags kept for the next frame.
fn push_decide(steps: &mut Vec<Step>, level: usize, d: Deciding) {
    steps.push(Step::Decide { level });
    if d.cover {
        steps.push(Step::Cover { level });
    }
    if d.remember {
        steps.push(Step::Remember { level });
    }
}

/// Temporal reuse: the pixel hits first (then, where decisions follow, the history check), the
/// blend with history last.
fn with_temporal(mut plan: FramePlan, temporal: bool) -> FramePlan {
    if temporal {
        plan.temporal = true;
        if plan.steps.iter().any(|s| matches!(s, Step::Decide { .. })) {
            plan.steps.insert(0, Step::HistoryCheck);
        }
        plan.steps.insert(0, Step::PixelHits);
        plan.steps.push(Step::Temporal);
    }
    plan
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sampling::{Method, SamplingParams};

    #[test]
    fn hysteresis_remembers_each_decided_level_after_its_coverage() {
        let p = SamplingParams {
            method: Method::Tri,
            levels: 3.into(),
            hysteresis: 0.25,
            coverage: Some(Coverage::Thin),
            ..SamplingParams::default()
        };
        let s = p.settings().unwrap();
        let steps = plan_frame(64, 48, &s).unwrap().steps;
        for level in [0, 1] {
            let d = steps.iter().position(|x| *x == Step::Decide { level }).unwrap();
            assert_eq!(steps[d + 1..d + 3], [Step::Cover { level }, Step::Remember { level }], "{steps:?}");
        }
        let off = plan_frame(64, 48, &SamplingSettings { hysteresis: 0.0, ..s.clone() }).unwrap().steps;
        assert!(!off.iter().any(|x| matches!(x, Step::Remember { .. })));
        let classic = SamplingParams { method: Method::Classic, coverage: None, ..p }.settings().unwrap();
        assert!(!plan_frame(64, 48, &classic).unwrap().steps.iter().any(|x| matches!(x, Step::Remember { .. })));
    }

    fn params(method: Method, levels: u32, ss: u32) -> SamplingParams {
        // Coverage off unless a test asks for it: the pass lists below are the decision's alone.
        SamplingParams {
            method,
            ss,
            levels: levels.into(),
            threshold: 0.1,
            coverage: Some(Coverage::Off),
            ..SamplingParams::default()
        }
    }

    fn settings(method: Method, levels: u32, ss: u32) -> SamplingSettings {
        params(method, levels, ss).settings().unwrap()
    }

    #[test]
    fn adaptive_plan_refines_each_level_and_the_finest_in_strips() {
        let p = plan_frame(64, 48, &settings(Method::Tri, 3, 2)).unwrap();
        assert_eq!(p.levels.len(), 3);
        // One screen's worth of samples a strip: 128×24 of the 128×96 finest level, 4 strips.
        assert_eq!(p.strip_rows, 24);
        // Coarser levels reach past the finer one's last sample (levels.rs): 66×49, 35×25.
        assert_eq!((p.levels[1].width, p.levels[1].height, p.levels[0].width, p.levels[0].height), (66, 49, 35, 25));
        assert_eq!(p.steps[0], Step::TraceAll { level: 0, rows: Rows::all(25) });
        assert_eq!(p.steps[1], Step::Decide { level: 0 });
        assert_eq!(p.steps[2], Step::Refine { level: 1, rows: Rows::all(49) });
        assert_eq!(p.steps[3], Step::TraceMarked { level: 1, rows: Rows::all(49) });
        assert_eq!(p.steps[4], Step::Decide { level: 1 });
        assert_eq!(p.steps.len(), 5 + 4 * 3);
        assert_eq!(p.steps[7], Step::Resolve { rows: Rows { first: 0, count: 12 } });
        assert_eq!(p.steps[16], Step::Resolve { rows: Rows { first: 36, count: 12 } });
        // Tri at S = 2: offset-row coarse levels under the rotated grid, its default finest.
        assert!(p.levels[0].is_tri() && p.finest().pattern == Pattern::Rgss && !p.direct);
        let c = plan_frame(64, 48, &settings(Method::Classic, 3, 2)).unwrap();
        assert_eq!(c.steps, vec![Step::TraceAll { level: 0, rows: Rows::all(48) }]);
        assert_eq!((c.finest().width, c.ss, c.direct), (64, 1, true));
        let r = plan_frame(64, 48, &settings(Method::Rgss, 3, 2)).unwrap();
        assert_eq!((r.finest().width, r.finest().pattern, r.ss, r.direct), (128, Pattern::Rgss, 2, false));
        assert_eq!(r.steps[0], Step::TraceAll { level: 0, rows: Rows { first: 0, count: 24 } });
    }

    #[test]
    fn strips_cover_the_finest_level_once_in_whole_screen_rows() {
        for (w, h, ss, budget) in [
            (64, 48, 2, 0),
            (33, 17, 4, 1),
            (10, 10, 16, 0),
            (5, 3, 1, 0),
            (64, 48, 2, u64::MAX),
            (333, 197, 1, u64::MAX),
        ] {
            let mut s = settings(Method::Quad, 2, ss);
            s.strip_samples = budget;
            let p = plan_frame(w, h, &s).unwrap();
            let mut next = 0;
            for step in &p.steps {
                if let Step::Refine { level: 1, rows } = step {
                    assert_eq!(rows.first, next);
                    assert!(rows.first % ss == 0 && rows.first % 8 == 0 && rows.count <= p.strip_rows);
                    next += rows.count;
                }
            }
            assert_eq!(next, h * ss, "{w}x{h} S={ss}");
            if budget == u64::MAX {
                assert_eq!(p.strip_rows, h * ss, "{w}x{h}: an unbounded budget is one strip");
            }
        }
    }

    #[test]
    fn coverage_follows_every_decision_on_the_same_level() {
        let mut s = settings(Method::Quad, 3, 2);
        let off = plan_frame(64, 48, &s).unwrap();
        s.adaptive_mut().unwrap().coverage = Coverage::Thin;
        let thin = plan_frame(64, 48, &s).unwrap();
        let decided: Vec<usize> = thin
            .steps
            .iter()
            .filter_map(|s| if let Step::Decide { level } = s { Some(*level) } else { None })
            .collect();
        assert_eq!(decided, vec![0, 1]);
        for (k, step) in thin.steps.iter().enumerate() {
            if let Step::Decide { level } = step {
                assert_eq!(thin.steps[k + 1], Step::Cover { level: *level });
            }
        }
        // Without coverage the plan is what it was; with it, only the cover steps are new.
        let without: Vec<Step> = thin.steps.iter().copied().filter(|s| !matches!(s, Step::Cover { .. })).collect();
        assert_eq!(without, off.steps);
        assert!(off.steps.iter().all(|s| !matches!(s, Step::Cover { .. })));
    }

    #[test]
    fn coverage_is_for_the_adaptive_methods() {
        for method in [Method::Classic, Method::Ssaa, Method::Rgss, Method::Fxaa] {
            let p = SamplingParams { coverage: Some(Coverage::Thin), ..params(method, 3, 2) };
            assert!(p.settings().is_err(), "{method:?}");
        }
        let one = SamplingParams { coverage: Some(Coverage::Thin), ..params(Method::Tri, 1, 2) }.settings().unwrap();
        assert!(plan_frame(64, 48, &one).unwrap().steps.iter().all(|s| !matches!(s, Step::Cover { .. })));
    }

    #[test]
    fn impossible_levels_are_errors() {
        assert!(plan_frame(4, 4, &settings(Method::Quad, 5, 2)).is_err());
        assert!(plan_frame(4, 4, &settings(Method::Quad, 4, 2)).is_ok());
    }
}
