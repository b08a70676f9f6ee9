//! Routes VK_EXT_debug_utils messages (validation layer included) to the log and counts the
//! warnings and errors, so tests can demand zero.

use ash::vk;
use std::ffi::CStr;
use std::sync::atomic::{AtomicU64, Ordering};
use std::sync::Mutex;

/// Messages of warning or error severity seen since the instance was created.
#[derive(Default)]
pub struct ValidationLog {
    count: AtomicU64,
    messages: Mutex<Vec<String>>,
}

impl ValidationLog {
    pub fn count(&self) -> u64 {
        self.count.load(Ordering::SeqCst)
    }

    pub fn messages(&self) -> Vec<String> {
        self.messages.lock().map(|m| m.clone()).unwrap_or_default()
    }

    fn record(&self, text: String) {
        self.count.fetch_add(1, Ordering::SeqCst);
        if let Ok(mut m) = self.messages.lock() {
            if m.len() < 100 {
                m.push(text);
            }
        }
    }
}

/// One deliberately invalid call: a buffer with no usage flags, which the layer reports
/// (VUID-VkBufferCreateInfo-usage-requiredbitmask, or its maintenance5 form) and refuses to
/// pass to the driver, so nothing is created. Without the layer a driver may create it, and it
/// is destroyed at once.
pub(crate) fn provoke(device: &ash::Device) {
    let info = vk::BufferCreateInfo::default().size(16).usage(vk::BufferUsageFlags::empty());
    if let Ok(buffer) = unsafe { device.create_buffer(&info, None) } {
        unsafe { device.destroy_buffer(buffer, None) };
    }
}

pub(crate) fn messenger_info(log: &ValidationLog) -> vk::DebugUtilsMessengerCreateInfoEXT<'static> {
    vk::DebugUtilsMessengerCreateInfoEXT::default()
        .message_severity(
            vk::DebugUtilsMessageSeverityFlagsEXT::ERROR
                | vk::DebugUtilsMessageSeverityFlagsEXT::WARNING
                | vk::DebugUtilsMessageSeverityFlagsEXT::INFO,
        )
        .message_type(
            vk::DebugUtilsMessageTypeFlagsEXT::GENERAL
                | vk::DebugUtilsMessageTypeFlagsEXT::VALIDATION
                | vk::DebugUtilsMessageTypeFlagsEXT::PERFORMANCE,
        )
        .pfn_user_callback(Some(callback))
        .user_data(log as *const ValidationLog as *mut std::ffi::c_void)
}

unsafe extern "system" fn callback(
    severity: vk::DebugUtilsMessageSeverityFlagsEXT,
    kind: vk::DebugUtilsMessageTypeFlagsEXT,
    data: *const vk::DebugUtilsMessengerCallbackDataEXT<'_>,
    user: *mut std::ffi::c_void,
) -> vk::Bool32 {
    let text = if data.is_null() || (*data).p_message.is_null() {
        String::from("(no message)")
    } else {
        CStr::from_ptr((*data).p_message).to_string_lossy().into_owned()
    };
    let serious = severity
        .intersects(vk::DebugUtilsMessageSeverityFlagsEXT::ERROR | vk::DebugUtilsMessageSeverityFlagsEXT::WARNING);
    if serious {
        log::warn!(target: "vulkan", "[{kind:?}] {text}");
        if !user.is_null() {
            (*(user as *const ValidationLog)).record(text);
        }
    } else {
        log::debug!(target: "vulkan", "[{kind:?}] {text}");
    }
    vk::FALSE
}
