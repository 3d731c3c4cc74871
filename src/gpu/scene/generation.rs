//! A [`GpuScene`](super::GpuScene)'s generation: a counter that [`GpuScene::update`](super::GpuScene::update)
//! bumps, and the [`Stamp`] a pass keeps of it with the bind groups it built.
//!
//! Why: a bind group holds the buffers it was made with. After `update` grows a buffer, a bind
//! group from before binds the old, smaller positions beside new triangle indices, and the
//! trusted (unchecked) shaders would read past them. `encode` gets no scene, so the stamp
//! shares the scene's counter (an `Arc`) and can tell, with no scene in hand, that its bind
//! groups are stale; a new scene has a new counter, so a stamp names one scene.

use std::sync::atomic::{AtomicU64, Ordering};
use std::sync::Arc;

use crate::error::{Error, Result};

/// The scene's counter. Not `Clone`: one scene, one counter.
#[derive(Debug, Default)]
pub(crate) struct Generation(Arc<AtomicU64>);

impl Generation {
    /// The count so far (0 after upload).
    pub fn get(&self) -> u64 {
        self.0.load(Ordering::Acquire)
    }
    /// Marks the scene's buffers as changed.
    pub fn bump(&self) {
        self.0.fetch_add(1, Ordering::AcqRel);
    }
    /// What a pass keeps with the bind groups it builds now.
    pub fn stamp(&self) -> Stamp {
        Stamp {
            cell: Arc::clone(&self.0),
            at: self.get(),
        }
    }
}

/// A scene's generation when a pass bound it.
#[derive(Clone, Debug)]
pub(crate) struct Stamp {
    cell: Arc<AtomicU64>,
    at: u64,
}

impl Stamp {
    /// Whether `other` names the same scene at the same generation.
    pub fn same_as(&self, other: &Stamp) -> bool {
        Arc::ptr_eq(&self.cell, &other.cell) && self.at == other.at
    }

    /// [`Error::InvalidArgument`] where the scene was updated since `pass`'s `prepare`.
    pub fn check(&self, pass: &str) -> Result<()> {
        let now = self.cell.load(Ordering::Acquire);
        if now == self.at {
            return Ok(());
        }
        Err(Error::InvalidArgument(format!(
            "the scene was updated (GpuScene::update, generation {} → {now}) after {pass}::prepare \
             bound it: call prepare again",
            self.at
        )))
    }
}
