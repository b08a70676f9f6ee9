//! A frame's passes as values: what each one is and the level it works for. Every step of the
//! plan records exactly one timed pass, so a frame's pass list follows from its plan, and its
//! timings are attributed to levels and kinds from these values, never from their names. The
//! name (`trace.level0`, `decide.level1`, `resolve` …) is derived here, for JSON and tables.

use crate::sampling::Step;

/// Declares `PassKind` with its timing names and `PassKind::ALL` from one list, so no kind can
/// be missing from `ALL` (which the module table's test walks).
macro_rules! pass_kinds {
    ($($(#[$doc:meta])* $kind:ident => $name:literal,)*) => {
        /// What a pass does.
        #[derive(Clone, Copy, Debug, PartialEq, Eq)]
        pub enum PassKind {
            $($(#[$doc])* $kind,)*
        }

        impl PassKind {
            /// Every kind, in declaration order.
            pub const ALL: &[PassKind] = &[$(PassKind::$kind,)*];

            /// The kind's part of a pass name (JSON `passes[].name`).
            pub(crate) fn name(self) -> &'static str {
                match self {
                    $(PassKind::$kind => $name,)*
                }
            }
        }
    };
}

pass_kinds! {
    Trace => "trace",
    Decide => "decide",
    Cover => "cover",
    Refine => "refine",
    Remember => "remember",
    Resolve => "resolve",
    /// Temporal reuse: every pixel's first hit.
    PixelHits => "temporal.hits",
    /// Temporal reuse: where the reprojected history still holds.
    HistoryCheck => "temporal.check",
    /// Temporal reuse: the blend with history.
    Temporal => "temporal",
    Fxaa => "fxaa",
    Upscale => "upscale",
    Sharpen => "sharpen",
    Reconstruct => "reconstruct",
    Mask => "mask",
    Combine => "combine",
    /// A debug view of the finished frame.
    ShowTraced => "view.traced",
}

/// One pass of a frame: its kind and the level whose time it counts towards (none for the
/// passes of the whole screen).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct PassId {
    pub kind: PassKind,
    pub level: Option<u32>,
}

impl PassId {
    fn at(kind: PassKind, level: usize) -> PassId {
        PassId { kind, level: Some(level as u32) }
    }

    fn whole(kind: PassKind) -> PassId {
        PassId { kind, level: None }
    }

    /// The pass a step records. A decision (with its coverage and its remembered flags) counts
    /// towards the level it decides for, so a level's time includes what refining it cost; the
    /// baselines' supersamples are their "level 1".
    pub fn of(step: Step) -> PassId {
        use PassKind as K;
        match step {
            Step::TraceAll { level, .. } | Step::TraceMarked { level, .. } => PassId::at(K::Trace, level),
            Step::Decide { level } => PassId::at(K::Decide, level + 1),
            Step::Cover { level } => PassId::at(K::Cover, level + 1),
            Step::Remember { level } => PassId::at(K::Remember, level + 1),
            Step::Refine { level, .. } => PassId::at(K::Refine, level),
            Step::Resolve { .. } => PassId::whole(K::Resolve),
            Step::PixelHits => PassId::whole(K::PixelHits),
            Step::HistoryCheck => PassId::whole(K::HistoryCheck),
            Step::Temporal => PassId::whole(K::Temporal),
            Step::Fxaa => PassId::whole(K::Fxaa),
            Step::Upscale => PassId::whole(K::Upscale),
            Step::Sharpen => PassId::whole(K::Sharpen),
            Step::Reconstruct => PassId::whole(K::Reconstruct),
            Step::TraceCheckerboard => PassId::at(K::Trace, 0),
            Step::Mask => PassId::at(K::Mask, 1),
            Step::TraceSamples => PassId::at(K::Trace, 1),
            Step::Combine => PassId::at(K::Combine, 1),
            Step::ShowTraced => PassId::whole(K::ShowTraced),
        }
    }

    /// `kind.levelN`, or the kind alone.
    pub fn name(&self) -> String {
        match self.level {
            Some(l) => format!("{}.level{l}", self.kind.name()),
            None => self.kind.name().to_string(),
        }
    }
}

/// GPU time of one pass of a frame (strips of one pass summed). JSON: `{name, gpu_ms}`.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct PassTime {
    #[serde(skip)]
    pub id: PassId,
    pub name: String,
    pub gpu_ms: f64,
}

/// The timings of a frame's passes `ids` (one per step, in order; none without timestamps),
/// each pass's strips summed, in order of first appearance.
pub fn pass_times(ids: &[PassId], gpu_ms: &[f64]) -> Vec<PassTime> {
    let mut out: Vec<PassTime> = Vec::new();
    for (&id, &ms) in ids.iter().zip(gpu_ms) {
        match out.iter_mut().find(|q| q.id == id) {
            Some(q) => q.gpu_ms += ms,
            None => out.push(PassTime { id, name: id.name(), gpu_ms: ms }),
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sampling::Rows;

    #[test]
    fn names_are_the_kind_and_the_level_it_counts_towards() {
        let rows = Rows::all(8);
        assert_eq!(PassId::of(Step::TraceAll { level: 0, rows }).name(), "trace.level0");
        assert_eq!(PassId::of(Step::Decide { level: 0 }).name(), "decide.level1");
        assert_eq!(PassId::of(Step::Cover { level: 1 }).name(), "cover.level2");
        assert_eq!(PassId::of(Step::Remember { level: 0 }).name(), "remember.level1");
        assert_eq!(PassId::of(Step::Refine { level: 2, rows }).name(), "refine.level2");
        assert_eq!(PassId::of(Step::Resolve { rows }).name(), "resolve");
        assert_eq!(PassId::of(Step::PixelHits).name(), "temporal.hits");
        assert_eq!(PassId::of(Step::HistoryCheck).name(), "temporal.check");
        assert_eq!(PassId::of(Step::TraceSamples).name(), "trace.level1");
        assert_eq!(PassId::of(Step::Mask).name(), "mask.level1");
    }

    #[test]
    fn strips_of_one_pass_are_summed_in_order_of_first_appearance() {
        let rows = Rows::all(8);
        let steps = [
            Step::Refine { level: 1, rows },
            Step::TraceMarked { level: 1, rows },
            Step::Resolve { rows },
            Step::Refine { level: 1, rows },
            Step::TraceMarked { level: 1, rows },
            Step::Resolve { rows },
        ];
        let ids: Vec<PassId> = steps.iter().map(|&s| PassId::of(s)).collect();
        let t = pass_times(&ids, &[1.0, 2.0, 0.5, 1.0, 2.0, 0.5]);
        let names: Vec<&str> = t.iter().map(|p| p.name.as_str()).collect();
        assert_eq!(names, ["refine.level1", "trace.level1", "resolve"]);
        assert_eq!(t.iter().map(|p| p.gpu_ms).collect::<Vec<_>>(), [2.0, 4.0, 1.0]);
        assert!(pass_times(&ids, &[]).is_empty(), "no timestamps, no timings");
    }
}
