//! The temporal passes (`temporal.comp`; images and history in `render/temporal.rs`): where the
//! reprojected history still holds, and the blend with it.

use super::{begin, FrameContext};
use crate::gpu::Recorder;
use crate::sampling::Step;
use anyhow::{Context, Result};

pub(super) fn record(rec: &mut Recorder, f: &FrameContext, step: Step) -> Result<()> {
    let images = f.targets.temporal.as_ref().context("a temporal frame without its images")?;
    let push = f.temporal.as_ref().context("a temporal frame without its history")?;
    begin(rec, step)?;
    match step {
        Step::HistoryCheck => images.record_check(rec, f.pipelines, push),
        _ => images.record(rec, f.pipelines, push),
    }
}
