//! A host gate: a timeline semaphore that a submitted frame waits on until the host opens it.
//! It holds work back on the GPU for as long as the host chooses, so a test of what waits for
//! what (a frame's read-back must not wait for the frame after it) does not depend on how long
//! any frame takes. Timeline semaphores may be waited on before they are signalled (Vulkan 1.2).

use super::context::Shared;
use super::{Gpu, VkContext};
use anyhow::Result;
use ash::vk;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;

/// Closed until `open`; a submission made with it starts only then. The frame slot of a gated
/// submission holds the gate until that frame has finished (and opens it first if the slot is
/// dropped with the frame still waiting), so the semaphore never goes while a submission waits.
pub struct HostGate {
    pub(crate) semaphore: vk::Semaphore,
    opened: AtomicBool,
    shared: Arc<Shared>,
}

/// The value the gate's submissions wait for.
const OPEN: u64 = 1;

impl Gpu {
    pub fn create_host_gate(&self, name: &str) -> Result<Arc<HostGate>> {
        let mut timeline = vk::SemaphoreTypeCreateInfo::default().semaphore_type(vk::SemaphoreType::TIMELINE);
        let info = vk::SemaphoreCreateInfo::default().push_next(&mut timeline);
        let semaphore = unsafe { self.device().create_semaphore(&info, None) }.vk("vkCreateSemaphore")?;
        self.name(semaphore, name);
        Ok(Arc::new(HostGate { semaphore, opened: AtomicBool::new(false), shared: self.shared.clone() }))
    }
}

/// What a frame's submission waits on: the swapchain image being acquired (a binary semaphore,
/// its value ignored) before its copies, and a gate (at its open value) before anything.
pub(crate) struct Waits {
    pub semaphores: Vec<vk::Semaphore>,
    pub stages: Vec<vk::PipelineStageFlags>,
    pub values: Vec<u64>,
}

impl Waits {
    pub fn of(acquired: Option<vk::Semaphore>, gate: Option<&HostGate>) -> Waits {
        let mut w = Waits { semaphores: Vec::new(), stages: Vec::new(), values: Vec::new() };
        if let Some(a) = acquired {
            w.semaphores.push(a);
            w.stages.push(vk::PipelineStageFlags::TRANSFER);
            w.values.push(0);
        }
        if let Some(g) = gate {
            w.semaphores.push(g.semaphore);
            w.stages.push(vk::PipelineStageFlags::ALL_COMMANDS);
            w.values.push(OPEN);
        }
        w
    }
}

impl HostGate {
    /// Lets the submissions waiting on the gate start (from any thread; opening it again does
    /// nothing: a timeline may only be signalled forwards).
    pub fn open(&self) -> Result<()> {
        if self.opened.swap(true, Ordering::SeqCst) {
            return Ok(());
        }
        let signal = vk::SemaphoreSignalInfo::default().semaphore(self.semaphore).value(OPEN);
        unsafe { self.shared.device.signal_semaphore(&signal) }.vk("vkSignalSemaphore")
    }
}

impl Drop for HostGate {
    /// The last holder of a gate is never a pending submission's slot (it lets go only once its
    /// frame has finished), so nothing waits on the semaphore any more.
    fn drop(&mut self) {
        unsafe { self.shared.device.destroy_semaphore(self.semaphore, None) };
    }
}
