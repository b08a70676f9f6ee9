//! A host gate: a timeline semaphore that a submitted frame waits on until the host opens it.
//! It holds work back on the GPU for as long as the host chooses, so a test of what waits for
//! what (a frame's read-back must not wait for the frame after it) does not depend on how long
//! any frame takes. Timeline semaphores may be waited on before they are signalled (Vulkan 1.2).

use super::context::Shared;
use super::{Gpu, VkContext};
use anyhow::Result;
use ash::vk;
use std::sync::Arc;

/// Closed until `open`; a submission made with it starts only then.
pub struct HostGate {
    pub(crate) semaphore: vk::Semaphore,
    shared: Arc<Shared>,
}

/// The value the gate's submissions wait for.
const OPEN: u64 = 1;

impl Gpu {
    pub fn create_host_gate(&self, name: &str) -> Result<HostGate> {
        let mut timeline = vk::SemaphoreTypeCreateInfo::default().semaphore_type(vk::SemaphoreType::TIMELINE);
        let info = vk::SemaphoreCreateInfo::default().push_next(&mut timeline);
        let semaphore = unsafe { self.device().create_semaphore(&info, None) }.vk("vkCreateSemaphore")?;
        self.name(semaphore, name);
        Ok(HostGate { semaphore, shared: self.shared.clone() })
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
    /// Lets the submissions waiting on the gate start (from any thread).
    pub fn open(&self) -> Result<()> {
        let signal = vk::SemaphoreSignalInfo::default().semaphore(self.semaphore).value(OPEN);
        unsafe { self.shared.device.signal_semaphore(&signal) }.vk("vkSignalSemaphore")
    }

    fn is_open(&self) -> bool {
        unsafe { self.shared.device.get_semaphore_counter_value(self.semaphore) }.is_ok_and(|v| v >= OPEN)
    }
}

impl Drop for HostGate {
    /// Opens the gate and lets the device finish what waited on it before the semaphore goes.
    fn drop(&mut self) {
        unsafe {
            if !self.is_open() {
                let _ = self.open();
            }
            let _ = self.shared.device.device_wait_idle();
            self.shared.device.destroy_semaphore(self.semaphore, None);
        }
    }
}
