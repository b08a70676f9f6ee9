//! Subtrees built on separate cores, kept apart until the whole tree is known and then copied
//! into place once, in parallel. Appending each subtree to its parent's list instead copied the
//! deepest nodes once for every parallel level above them (six copies of a 1 M-triangle tree's
//! 32 MB of binary nodes).

use rayon::prelude::*;

/// A depth-first node list in parts: each part's node indices are relative to its own first
/// node, and `shift` is where that first node lands in the whole list.
pub(super) struct Chunks<T> {
    parts: Vec<(Vec<T>, u32)>,
    len: usize,
}

impl<T: Copy + Default + Send + Sync> Chunks<T> {
    pub(super) fn new(nodes: Vec<T>) -> Self {
        let len = nodes.len();
        Self { parts: vec![(nodes, 0)], len }
    }

    pub(super) fn len(&self) -> usize {
        self.len
    }

    /// Puts `other`'s nodes after this list's.
    pub(super) fn append(&mut self, other: Chunks<T>) {
        let base = self.len as u32;
        self.parts.extend(other.parts.into_iter().map(|(nodes, shift)| (nodes, shift + base)));
        self.len += other.len;
    }

    /// The whole list, each node moved by `relocate(node, shift)` to where its part lands.
    pub(super) fn flatten(self, relocate: impl Fn(&mut T, u32) + Sync) -> Vec<T> {
        let mut out = vec![T::default(); self.len];
        let mut rest = out.as_mut_slice();
        let mut jobs = Vec::with_capacity(self.parts.len());
        for (nodes, shift) in self.parts {
            let (dst, tail) = rest.split_at_mut(nodes.len());
            rest = tail;
            jobs.push((dst, nodes, shift));
        }
        jobs.into_par_iter().for_each(|(dst, nodes, shift)| {
            for (d, mut n) in dst.iter_mut().zip(nodes) {
                relocate(&mut n, shift);
                *d = n;
            }
        });
        out
    }
}
