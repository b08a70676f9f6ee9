//! Instance, physical-device choice and capability probe, logical device, queue, allocator.

use super::limits::StageResources;
use super::validation::{messenger_info, ValidationLog};
use super::VkContext;
use crate::setting::{Setting, SettingError};
use anyhow::{anyhow, bail, Context as _, Result};
use ash::{ext, khr, vk};
use gpu_allocator::vulkan::{Allocator, AllocatorCreateDesc};
use std::ffi::{CStr, CString};
use std::sync::{Arc, Mutex};

const VALIDATION_LAYER: &CStr = c"VK_LAYER_KHRONOS_validation";
const RAY_QUERY_EXTENSIONS: [&CStr; 3] =
    [khr::acceleration_structure::NAME, khr::ray_query::NAME, khr::deferred_host_operations::NAME];

/// Which physical device to use.
#[derive(Clone, Debug, Default, PartialEq)]
pub enum DeviceSelector {
    /// Prefer a discrete GPU, then integrated, then anything; ray-query support breaks ties.
    #[default]
    Auto,
    Index(usize),
    /// The first device whose name contains this text (case-insensitive).
    Name(String),
}

impl std::str::FromStr for DeviceSelector {
    type Err = std::convert::Infallible;
    fn from_str(s: &str) -> std::result::Result<Self, Self::Err> {
        Ok(match s.parse::<usize>() {
            Ok(i) => DeviceSelector::Index(i),
            Err(_) if s.eq_ignore_ascii_case("auto") => DeviceSelector::Auto,
            Err(_) => DeviceSelector::Name(s.to_string()),
        })
    }
}

/// How to open the GPU.
#[derive(Clone, Debug, Default)]
pub struct GpuDesc {
    pub device: DeviceSelector,
    /// Enable VK_LAYER_KHRONOS_validation with synchronization validation.
    pub validate: bool,
    /// With `validate`: make one deliberately invalid call once the device is open, so that a
    /// run shows the validation layer is loaded and its messages are counted (and fail the
    /// command). Also set by TRISAMPLE_VALIDATION_SELF_TEST=1, for every command and the viewer.
    pub validation_self_test: bool,
    /// Treat GPU-only memory as a discrete GPU does, as not host-visible: mapping a GPU-only
    /// buffer fails even where (as on lavapipe and integrated GPUs) its memory could be mapped.
    /// Also set by TRISAMPLE_DISCRETE_MEMORY=1, which scripts/test uses to rerun the frame tests.
    pub discrete_memory: bool,
    /// Enable the ray-query extensions when the device has them.
    pub want_ray_query: bool,
    /// Extra instance extensions, e.g. a window surface's (`surface_instance_extensions`).
    pub instance_extensions: Vec<&'static CStr>,
    /// Extra device extensions, e.g. VK_KHR_swapchain; opening fails naming any the device lacks.
    pub device_extensions: Vec<&'static CStr>,
}

/// With `--validate`: `1` adds GPU-assisted validation (shaders instrumented to check their
/// buffer and image accesses on the GPU; slow to compile, so a test runs it on a few frames).
pub const GPU_ASSISTED_ENV: &str = "TRISAMPLE_GPU_ASSISTED";

/// The environment variable that sets `GpuDesc::discrete_memory` for every device opened.
pub const DISCRETE_MEMORY_ENV: &str = "TRISAMPLE_DISCRETE_MEMORY";
/// `1` sets `GpuDesc::validation_self_test` for every device opened (commands and viewer alike).
pub const VALIDATION_SELF_TEST_ENV: &str = "TRISAMPLE_VALIDATION_SELF_TEST";

/// Whether the environment variable `name` is set to `1`, the one spelling these switches take.
fn env_flag(name: &str) -> bool {
    std::env::var_os(name).is_some_and(|v| v == "1")
}

/// What a physical device is and can do.
#[derive(Clone, Debug, serde::Serialize)]
pub struct DeviceInfo {
    pub index: usize,
    pub name: String,
    pub device_type: String,
    pub driver: String,
    pub api_version: String,
    /// VK_KHR_ray_query + VK_KHR_acceleration_structure with their features.
    pub ray_query: bool,
    pub timestamps: bool,
    /// Invocations a subgroup (lavapipe: 8, or 4 with LP_NATIVE_VECTOR_WIDTH=128; NVIDIA 32,
    /// AMD 32 or 64). Nothing may depend on it: the compaction passes' ballots are checked
    /// under two sizes (tests/subgroups.rs).
    pub subgroup_size: u32,
}

impl DeviceInfo {
    /// A CPU implementation of Vulkan (lavapipe, SwiftShader): `VK_PHYSICAL_DEVICE_TYPE_CPU`.
    pub fn is_cpu(&self) -> bool {
        self.device_type == format!("{:?}", vk::PhysicalDeviceType::CPU)
    }
}

/// The device limits trisample sizes its work against, read once at open.
#[derive(Clone, Copy, Debug, serde::Serialize)]
pub struct DeviceLimits {
    pub max_image_dimension_2d: u32,
    pub max_storage_buffer_range: u64,
    pub max_memory_allocation_size: u64,
    pub max_compute_work_group_count: [u32; 3],
    /// The largest workgroup, per axis and in invocations (Vulkan guarantees 128×128×64 and 128).
    pub max_compute_work_group_size: [u32; 3],
    pub max_compute_work_group_invocations: u32,
    /// Valid bits of the compute queue's timestamps; 0: no per-pass GPU timing.
    pub timestamp_valid_bits: u32,
    /// The compute queue can also do graphics (and so blits).
    pub queue_graphics: bool,
    /// What one compute stage may bind and declare: every pipeline is checked against it.
    pub stage: StageResources,
    /// The subgroup operations compute shaders may use (`VkSubgroupFeatureFlags` bits of
    /// `supportedOperations`; none where `supportedStages` lacks compute): every pipeline's
    /// GroupNonUniform capabilities are checked against it.
    pub subgroup_operations: u32,
}

/// The parts every resource needs to destroy itself; dropped last.
pub(crate) struct Shared {
    pub entry: ash::Entry,
    pub instance: ash::Instance,
    pub device: ash::Device,
    pub physical: vk::PhysicalDevice,
    pub allocator: Mutex<Option<Allocator>>,
    pub debug_utils: Option<ext::debug_utils::Device>,
    pub accel: Option<khr::acceleration_structure::Device>,
    debug_instance: Option<(ext::debug_utils::Instance, vk::DebugUtilsMessengerEXT)>,
    /// Boxed so the callback's user-data pointer stays valid for the instance's life.
    pub validation: Arc<ValidationLog>,
    /// Set when the device hung or was lost: teardown must not wait for it.
    lost: std::sync::atomic::AtomicBool,
    /// GPU-only memory is treated as a discrete GPU's: never mapped (`GpuDesc::discrete_memory`).
    pub discrete_memory: bool,
}

impl Shared {
    pub(crate) fn mark_lost(&self) {
        self.lost.store(true, std::sync::atomic::Ordering::SeqCst);
    }

    pub(crate) fn is_lost(&self) -> bool {
        self.lost.load(std::sync::atomic::Ordering::SeqCst)
    }
}

impl Drop for Shared {
    fn drop(&mut self) {
        unsafe {
            if !self.is_lost() {
                let _ = self.device.device_wait_idle();
            }
            if let Ok(mut a) = self.allocator.lock() {
                a.take();
            }
            self.device.destroy_device(None);
            if let Some((loader, messenger)) = self.debug_instance.take() {
                loader.destroy_debug_utils_messenger(messenger, None);
            }
            self.instance.destroy_instance(None);
        }
        let _ = &self.entry;
    }
}

/// An open GPU: device, one compute queue, command pool, descriptor pool, timestamp queries.
///
/// `Gpu` is `Sync` (its allocator and validation log are locked), but its command pool,
/// descriptor pool and queue are not: Vulkan requires each to be used by one thread at a time,
/// so only one thread may create, record, submit or wait through a `Gpu` at once. Host work
/// beside it on other threads is fine (the BVH build collapses its tree while the triangles'
/// upload runs).
pub struct Gpu {
    pub(crate) shared: Arc<Shared>,
    pub(crate) queue: vk::Queue,
    /// The queue family of `queue` (a window must check it can present from it).
    pub queue_family: u32,
    pub(crate) command_pool: vk::CommandPool,
    pub(crate) descriptor_pool: vk::DescriptorPool,
    pub(crate) timestamp_period_ns: f64,
    pub(crate) timestamp_mask: u64,
    pub(crate) as_scratch_alignment: u64,
    pub info: DeviceInfo,
    pub ray_query: bool,
    pub limits: DeviceLimits,
}

impl Gpu {
    /// Lists the Vulkan devices without opening any.
    pub fn list_devices() -> Result<Vec<DeviceInfo>> {
        let entry = load_entry()?;
        let instance = create_instance(&entry, false, None, &[])?;
        let result = probe_all(&instance);
        unsafe { instance.destroy_instance(None) };
        result
    }

    pub fn new(desc: &GpuDesc) -> Result<Gpu> {
        let self_test = desc.validation_self_test || env_flag(VALIDATION_SELF_TEST_ENV);
        if self_test && !desc.validate {
            let problem = format!("off, but the validation self-test ({VALIDATION_SELF_TEST_ENV}) needs it: without the layer nothing would count its message");
            return Err(SettingError::new(Setting::Validation, "", problem).into());
        }
        let entry = load_entry()?;
        let validation = Arc::new(ValidationLog::default());
        let instance = create_instance(&entry, desc.validate, Some(&validation), &desc.instance_extensions)?;
        let debug_instance = if has_instance_ext(&entry, ext::debug_utils::NAME) || desc.validate {
            let loader = ext::debug_utils::Instance::new(&entry, &instance);
            let messenger = unsafe { loader.create_debug_utils_messenger(&messenger_info(&validation), None) }
                .vk("vkCreateDebugUtilsMessengerEXT")?;
            Some((loader, messenger))
        } else {
            None
        };
        let opened = open_device(&entry, &instance, desc);
        let (physical, info, device, queue_family, ray_query) = match opened {
            Ok(v) => v,
            Err(e) => {
                unsafe {
                    if let Some((l, m)) = &debug_instance {
                        l.destroy_debug_utils_messenger(*m, None);
                    }
                    instance.destroy_instance(None);
                }
                return Err(e);
            }
        };
        let allocator = Allocator::new(&AllocatorCreateDesc {
            instance: instance.clone(),
            device: device.clone(),
            physical_device: physical,
            debug_settings: Default::default(),
            buffer_device_address: ray_query,
            allocation_sizes: Default::default(),
        })
        .context("creating the GPU memory allocator")?;
        let debug_utils = debug_instance.as_ref().map(|_| ext::debug_utils::Device::new(&instance, &device));
        let accel = ray_query.then(|| khr::acceleration_structure::Device::new(&instance, &device));
        let shared = Arc::new(Shared {
            entry,
            instance,
            device,
            physical,
            allocator: Mutex::new(Some(allocator)),
            debug_utils,
            accel,
            debug_instance,
            validation,
            lost: Default::default(),
            discrete_memory: desc.discrete_memory || env_flag(DISCRETE_MEMORY_ENV),
        });
        let gpu = Gpu::finish(shared, info, queue_family, ray_query)?;
        if self_test {
            crate::gpu::validation::provoke(&gpu.shared.device);
        }
        Ok(gpu)
    }

    fn finish(shared: Arc<Shared>, info: DeviceInfo, queue_family: u32, ray_query: bool) -> Result<Gpu> {
        let dev = &shared.device;
        let props = unsafe { shared.instance.get_physical_device_properties(shared.physical) };
        let family_props = unsafe { shared.instance.get_physical_device_queue_family_properties(shared.physical) };
        let family = family_props[queue_family as usize];
        let bits = family.timestamp_valid_bits;
        let mut maintenance3 = vk::PhysicalDeviceMaintenance3Properties::default();
        let mut subgroup = vk::PhysicalDeviceSubgroupProperties::default();
        let mut as_props = vk::PhysicalDeviceAccelerationStructurePropertiesKHR::default();
        let mut props2 = vk::PhysicalDeviceProperties2::default().push_next(&mut maintenance3).push_next(&mut subgroup);
        if ray_query {
            props2 = props2.push_next(&mut as_props);
        }
        unsafe { shared.instance.get_physical_device_properties2(shared.physical, &mut props2) };
        let compute_subgroups = subgroup.supported_stages.contains(vk::ShaderStageFlags::COMPUTE);
        let subgroup_operations = if compute_subgroups { subgroup.supported_operations.as_raw() } else { 0 };
        // Kept for its limits alone: its chain pointer, into this frame, is cleared.
        let accel_props = ray_query.then_some(vk::PhysicalDeviceAccelerationStructurePropertiesKHR {
            p_next: std::ptr::null_mut(),
            ..as_props
        });
        let limits = DeviceLimits {
            max_image_dimension_2d: props.limits.max_image_dimension2_d,
            max_storage_buffer_range: u64::from(props.limits.max_storage_buffer_range),
            max_memory_allocation_size: maintenance3.max_memory_allocation_size,
            max_compute_work_group_count: props.limits.max_compute_work_group_count,
            max_compute_work_group_size: props.limits.max_compute_work_group_size,
            max_compute_work_group_invocations: props.limits.max_compute_work_group_invocations,
            timestamp_valid_bits: bits,
            queue_graphics: family.queue_flags.contains(vk::QueueFlags::GRAPHICS),
            stage: StageResources::of_device(&props.limits, accel_props.as_ref()),
            subgroup_operations,
        };
        let queue = unsafe { dev.get_device_queue(queue_family, 0) };
        let command_pool = unsafe {
            dev.create_command_pool(
                &vk::CommandPoolCreateInfo::default()
                    .queue_family_index(queue_family)
                    .flags(vk::CommandPoolCreateFlags::RESET_COMMAND_BUFFER),
                None,
            )
        }
        .vk("vkCreateCommandPool")?;
        let descriptor_pool = create_descriptor_pool(dev, ray_query)?;
        let as_scratch_alignment =
            accel_props.map_or(1, |a| u64::from(a.min_acceleration_structure_scratch_offset_alignment).max(1));
        let gpu = Gpu {
            queue,
            queue_family,
            command_pool,
            descriptor_pool,
            timestamp_period_ns: f64::from(props.limits.timestamp_period),
            timestamp_mask: if bits >= 64 { u64::MAX } else { (1u64 << bits) - 1 },
            as_scratch_alignment,
            info,
            ray_query,
            limits,
            shared,
        };
        gpu.name(command_pool, "trisample.command_pool");
        gpu.name(descriptor_pool, "trisample.descriptor_pool");
        gpu.name(queue, "trisample.compute_queue");
        Ok(gpu)
    }

    pub(crate) fn device(&self) -> &ash::Device {
        &self.shared.device
    }

    /// The validation layer's (and driver's) warnings and errors so far.
    pub fn validation(&self) -> &ValidationLog {
        &self.shared.validation
    }

    /// The same log, kept alive past this GPU's teardown (leaks are reported at device destroy).
    pub fn validation_log(&self) -> Arc<ValidationLog> {
        self.shared.validation.clone()
    }

    /// Gives a Vulkan object a debug name (no-op without VK_EXT_debug_utils).
    pub fn name<H: vk::Handle>(&self, handle: H, name: &str) {
        let Some(utils) = &self.shared.debug_utils else { return };
        let Ok(cname) = CString::new(name) else { return };
        let info = vk::DebugUtilsObjectNameInfoEXT::default().object_handle(handle).object_name(&cname);
        if let Err(e) = unsafe { utils.set_debug_utils_object_name(&info) } {
            log::debug!("naming {name}: {e:?}");
        }
    }
}

impl Drop for Gpu {
    fn drop(&mut self) {
        unsafe {
            let dev = &self.shared.device;
            if !self.shared.is_lost() {
                let _ = dev.device_wait_idle();
            }
            dev.destroy_descriptor_pool(self.descriptor_pool, None);
            dev.destroy_command_pool(self.command_pool, None);
        }
    }
}

fn load_entry() -> Result<ash::Entry> {
    unsafe { ash::Entry::load() }.map_err(|e| {
        anyhow!("cannot load the Vulkan loader (libvulkan.so.1): {e}; install libvulkan1 and a driver (e.g. mesa-vulkan-drivers)")
    })
}

fn has_instance_ext(entry: &ash::Entry, name: &CStr) -> bool {
    unsafe { entry.enumerate_instance_extension_properties(None) }
        .map(|exts| exts.iter().any(|e| e.extension_name_as_c_str() == Ok(name)))
        .unwrap_or(false)
}

fn has_layer(entry: &ash::Entry, name: &CStr) -> bool {
    unsafe { entry.enumerate_instance_layer_properties() }
        .map(|layers| layers.iter().any(|l| l.layer_name_as_c_str() == Ok(name)))
        .unwrap_or(false)
}

fn create_instance(
    entry: &ash::Entry,
    validate: bool,
    log: Option<&Arc<ValidationLog>>,
    extra: &[&CStr],
) -> Result<ash::Instance> {
    let app = vk::ApplicationInfo::default()
        .application_name(c"trisample")
        .engine_name(c"trisample")
        .api_version(vk::API_VERSION_1_2);
    let mut layers = Vec::new();
    if validate {
        if !has_layer(entry, VALIDATION_LAYER) {
            let problem =
                "VK_LAYER_KHRONOS_validation is not installed (Debian: apt-get install vulkan-validationlayers)";
            return Err(SettingError::new(Setting::Validation, "", problem).into());
        }
        layers.push(VALIDATION_LAYER.as_ptr());
    }
    let mut names: Vec<&CStr> = Vec::new();
    if has_instance_ext(entry, ext::debug_utils::NAME) {
        names.push(ext::debug_utils::NAME);
    }
    if validate {
        names.push(ext::validation_features::NAME);
    }
    for &name in extra {
        if !has_instance_ext(entry, name) {
            bail!("the Vulkan instance has no {}", name.to_string_lossy());
        }
        if !names.contains(&name) {
            names.push(name);
        }
    }
    let exts: Vec<*const i8> = names.iter().map(|n| n.as_ptr()).collect();
    let mut enables = vec![vk::ValidationFeatureEnableEXT::SYNCHRONIZATION_VALIDATION];
    if env_flag(GPU_ASSISTED_ENV) {
        enables.push(vk::ValidationFeatureEnableEXT::GPU_ASSISTED);
    }
    let mut features = vk::ValidationFeaturesEXT::default().enabled_validation_features(&enables);
    let mut messenger = log.map(|l| messenger_info(l));
    let mut info = vk::InstanceCreateInfo::default()
        .application_info(&app)
        .enabled_layer_names(&layers)
        .enabled_extension_names(&exts);
    if validate {
        info = info.push_next(&mut features);
    }
    if let (Some(m), true) = (messenger.as_mut(), has_instance_ext(entry, ext::debug_utils::NAME)) {
        info = info.push_next(m);
    }
    unsafe { entry.create_instance(&info, None) }.vk("vkCreateInstance")
}

fn probe_all(instance: &ash::Instance) -> Result<Vec<DeviceInfo>> {
    let physicals = unsafe { instance.enumerate_physical_devices() }.vk("vkEnumeratePhysicalDevices")?;
    Ok(physicals.iter().enumerate().map(|(i, &p)| probe(instance, i, p)).collect())
}

fn probe(instance: &ash::Instance, index: usize, p: vk::PhysicalDevice) -> DeviceInfo {
    let mut driver = vk::PhysicalDeviceDriverProperties::default();
    let mut subgroup = vk::PhysicalDeviceSubgroupProperties::default();
    let mut props2 = vk::PhysicalDeviceProperties2::default().push_next(&mut driver).push_next(&mut subgroup);
    unsafe { instance.get_physical_device_properties2(p, &mut props2) };
    let props = props2.properties;
    let v = props.api_version;
    let name = props.device_name_as_c_str().map(|s| s.to_string_lossy().into_owned()).unwrap_or_default();
    let driver_name = driver.driver_name_as_c_str().map(|s| s.to_string_lossy().into_owned()).unwrap_or_default();
    let driver_info = driver.driver_info_as_c_str().map(|s| s.to_string_lossy().into_owned()).unwrap_or_default();
    DeviceInfo {
        index,
        name,
        device_type: format!("{:?}", props.device_type),
        driver: format!("{driver_name} {driver_info}").trim().to_string(),
        api_version: format!("{}.{}.{}", vk::api_version_major(v), vk::api_version_minor(v), vk::api_version_patch(v)),
        ray_query: supports_ray_query(instance, p),
        timestamps: props.limits.timestamp_compute_and_graphics == vk::TRUE,
        subgroup_size: subgroup.subgroup_size,
    }
}

fn supports_ray_query(instance: &ash::Instance, p: vk::PhysicalDevice) -> bool {
    let Ok(exts) = (unsafe { instance.enumerate_device_extension_properties(p) }) else { return false };
    let has = |n: &CStr| exts.iter().any(|e| e.extension_name_as_c_str() == Ok(n));
    if !RAY_QUERY_EXTENSIONS.iter().all(|n| has(n)) {
        return false;
    }
    let mut v12 = vk::PhysicalDeviceVulkan12Features::default();
    let mut asf = vk::PhysicalDeviceAccelerationStructureFeaturesKHR::default();
    let mut rq = vk::PhysicalDeviceRayQueryFeaturesKHR::default();
    let mut f2 = vk::PhysicalDeviceFeatures2::default().push_next(&mut v12).push_next(&mut asf).push_next(&mut rq);
    unsafe { instance.get_physical_device_features2(p, &mut f2) };
    v12.buffer_device_address == vk::TRUE && asf.acceleration_structure == vk::TRUE && rq.ray_query == vk::TRUE
}

fn choose(devices: &[DeviceInfo], sel: &DeviceSelector) -> Result<usize> {
    let listing = || devices.iter().map(|d| format!("{}: {}", d.index, d.name)).collect::<Vec<_>>().join(", ");
    if devices.is_empty() {
        bail!("no Vulkan device found (on Debian 12 install mesa-vulkan-drivers from bookworm-backports for lavapipe)");
    }
    match sel {
        DeviceSelector::Index(i) => {
            if *i < devices.len() {
                Ok(*i)
            } else {
                Err(SettingError::new(Setting::Device, i, format!("no such device (have {})", listing())).into())
            }
        }
        DeviceSelector::Name(n) => {
            devices.iter().position(|d| d.name.to_lowercase().contains(&n.to_lowercase())).ok_or_else(|| {
                SettingError::new(
                    Setting::Device,
                    format!("'{n}'"),
                    format!("no device name contains it (have {})", listing()),
                )
                .into()
            })
        }
        DeviceSelector::Auto => {
            let rank = |d: &DeviceInfo| {
                let t = match d.device_type.as_str() {
                    "DISCRETE_GPU" => 3,
                    "INTEGRATED_GPU" => 2,
                    "VIRTUAL_GPU" => 1,
                    _ => 0,
                };
                (t, d.ray_query as u8)
            };
            Ok(devices.iter().max_by_key(|d| rank(d)).map(|d| d.index).unwrap_or(0))
        }
    }
}

type Opened = (vk::PhysicalDevice, DeviceInfo, ash::Device, u32, bool);

fn open_device(_entry: &ash::Entry, instance: &ash::Instance, desc: &GpuDesc) -> Result<Opened> {
    let physicals = unsafe { instance.enumerate_physical_devices() }.vk("vkEnumeratePhysicalDevices")?;
    let infos = probe_all(instance)?;
    let idx = choose(&infos, &desc.device)?;
    let physical = physicals[idx];
    let info = infos[idx].clone();
    let props = unsafe { instance.get_physical_device_properties(physical) };
    if props.api_version < vk::API_VERSION_1_2 {
        bail!("device '{}' supports Vulkan {} only; trisample needs 1.2", info.name, info.api_version);
    }
    let families = unsafe { instance.get_physical_device_queue_family_properties(physical) };
    let queue_family = families
        .iter()
        .position(|f| f.queue_flags.contains(vk::QueueFlags::COMPUTE))
        .ok_or_else(|| anyhow!("device '{}' has no compute queue", info.name))? as u32;
    let ray_query = desc.want_ray_query && info.ray_query;
    let priorities = [1.0f32];
    let queues = [vk::DeviceQueueCreateInfo::default().queue_family_index(queue_family).queue_priorities(&priorities)];
    let mut names: Vec<&CStr> = if ray_query { RAY_QUERY_EXTENSIONS.to_vec() } else { Vec::new() };
    if !desc.device_extensions.is_empty() {
        let available = unsafe { instance.enumerate_device_extension_properties(physical) }
            .vk("vkEnumerateDeviceExtensionProperties")?;
        for &name in &desc.device_extensions {
            if !available.iter().any(|e| e.extension_name_as_c_str() == Ok(name)) {
                bail!("device '{}' has no {}", info.name, name.to_string_lossy());
            }
            if !names.contains(&name) {
                names.push(name);
            }
        }
    }
    let ext_names: Vec<*const i8> = names.iter().map(|n| n.as_ptr()).collect();
    // Timeline semaphores (core in Vulkan 1.2, required of every 1.2 device): `HostGate`.
    let mut v12 =
        vk::PhysicalDeviceVulkan12Features::default().buffer_device_address(ray_query).timeline_semaphore(true);
    let mut asf = vk::PhysicalDeviceAccelerationStructureFeaturesKHR::default().acceleration_structure(true);
    let mut rq = vk::PhysicalDeviceRayQueryFeaturesKHR::default().ray_query(true);
    let mut f2 = vk::PhysicalDeviceFeatures2::default().push_next(&mut v12);
    if ray_query {
        f2 = f2.push_next(&mut asf).push_next(&mut rq);
    }
    let info_ci = vk::DeviceCreateInfo::default()
        .queue_create_infos(&queues)
        .enabled_extension_names(&ext_names)
        .push_next(&mut f2);
    let device = unsafe { instance.create_device(physical, &info_ci, None) }.vk("vkCreateDevice")?;
    Ok((physical, info, device, queue_family, ray_query))
}

fn create_descriptor_pool(dev: &ash::Device, ray_query: bool) -> Result<vk::DescriptorPool> {
    let mut sizes = vec![
        vk::DescriptorPoolSize { ty: vk::DescriptorType::STORAGE_BUFFER, descriptor_count: 4096 },
        vk::DescriptorPoolSize { ty: vk::DescriptorType::UNIFORM_BUFFER, descriptor_count: 512 },
        vk::DescriptorPoolSize { ty: vk::DescriptorType::STORAGE_IMAGE, descriptor_count: 2048 },
        vk::DescriptorPoolSize { ty: vk::DescriptorType::COMBINED_IMAGE_SAMPLER, descriptor_count: 2048 },
    ];
    if ray_query {
        sizes
            .push(vk::DescriptorPoolSize { ty: vk::DescriptorType::ACCELERATION_STRUCTURE_KHR, descriptor_count: 512 });
    }
    unsafe {
        dev.create_descriptor_pool(
            &vk::DescriptorPoolCreateInfo::default()
                .flags(vk::DescriptorPoolCreateFlags::FREE_DESCRIPTOR_SET)
                .max_sets(1024)
                .pool_sizes(&sizes),
            None,
        )
    }
    .vk("vkCreateDescriptorPool")
}
