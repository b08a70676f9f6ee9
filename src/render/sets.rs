//! The descriptor sets of one frame shape, each made by the pass module that binds it
//! (`passes::MODULES`) and found by the kind of pass and the level whose resources it binds.

use super::pass::PassKind;
use crate::gpu::DescriptorSet;
use anyhow::{bail, Context, Result};

/// What a set is for: a kind of pass, and the level whose resources it binds (0 for the passes
/// of the whole screen).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) struct SetKey {
    pub kind: PassKind,
    pub level: usize,
}

impl SetKey {
    pub fn at(kind: PassKind, level: usize) -> SetKey {
        SetKey { kind, level }
    }

    pub fn whole(kind: PassKind) -> SetKey {
        SetKey { kind, level: 0 }
    }
}

/// The frame shape's sets, by key.
#[derive(Default)]
pub(crate) struct Sets {
    by_key: Vec<(SetKey, DescriptorSet)>,
}

impl Sets {
    pub fn add(&mut self, key: SetKey, set: DescriptorSet) -> Result<()> {
        if self.by_key.iter().any(|(k, _)| *k == key) {
            bail!("two descriptor sets for {key:?}");
        }
        self.by_key.push((key, set));
        Ok(())
    }

    pub fn get(&self, key: SetKey) -> Result<&DescriptorSet> {
        let found = self.by_key.iter().find(|(k, _)| *k == key);
        found
            .map(|(_, s)| s)
            .with_context(|| format!("no descriptor set for the {:?} pass at level {}", key.kind, key.level))
    }
}
