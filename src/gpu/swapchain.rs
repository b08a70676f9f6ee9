//! A window surface and its swapchain. A frame is presented without the host touching pixels:
//! the renderer tone-maps into a device-local display image and, in the frame's own command
//! buffer, copies it into the acquired swapchain image (`Recorder::copy_to_present`; a copy
//! needs no graphics queue and no format conversion, because the display image already holds
//! the swapchain's byte order), then `present` queues it.
//!
//! Synchronisation: `FRAMES_IN_FLIGHT` acquire semaphores, used in turn; the caller finishes the
//! frame that used one before acquiring with it again (a render loop with that many frames in
//! flight does). Render-finished semaphores are per swapchain image (an image is only
//! re-acquired after its previous present has consumed the semaphore, which a per-frame semaphore
//! would not guarantee). The swapchain is recreated (after a device wait) on a resize request,
//! VK_ERROR_OUT_OF_DATE_KHR and VK_SUBOPTIMAL_KHR.

use super::context::{Gpu, Shared};
use super::VkContext;
use anyhow::{anyhow, bail, Context as _, Result};
use ash::{khr, vk};
use raw_window_handle::{RawDisplayHandle, RawWindowHandle};
use std::ffi::CStr;
use std::sync::Arc;

/// Frames a render loop keeps in flight (one recorded while the GPU runs the other).
pub const FRAMES_IN_FLIGHT: usize = 2;

/// The instance extensions a surface on this display needs (for `GpuDesc::instance_extensions`).
pub fn surface_instance_extensions(display: RawDisplayHandle) -> Result<Vec<&'static CStr>> {
    let raw = ash_window::enumerate_required_extensions(display)
        .map_err(|e| anyhow!("this window system has no Vulkan surface support: {e:?}"))?;
    // SAFETY: ash-window returns pointers to 'static NUL-terminated extension names.
    Ok(raw.iter().map(|&p| unsafe { CStr::from_ptr(p) }).collect())
}

/// The device extensions presentation needs (for `GpuDesc::device_extensions`).
pub fn swapchain_device_extensions() -> Vec<&'static CStr> {
    vec![khr::swapchain::NAME]
}

/// What became of a frame handed to `Swapchain::present`.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Presented {
    /// It was queued for presentation.
    Shown,
    /// The swapchain was out of date or the window has no area; it was dropped (the swapchain
    /// is recreated on the next call).
    Skipped,
}

/// An acquired swapchain image, to be filled by a frame (`Recorder::copy_to_present`, then
/// `Gpu::submit_frame` with it) and handed back to `Swapchain::present`.
pub struct PresentTarget {
    pub(crate) image: vk::Image,
    pub(crate) index: u32,
    pub(crate) acquired: vk::Semaphore,
    pub(crate) rendered: vk::Semaphore,
    extent: [u32; 2],
    bgra: bool,
}

impl PresentTarget {
    pub fn extent(&self) -> [u32; 2] {
        self.extent
    }

    /// The swapchain stores bytes B, G, R, A (else R, G, B, A).
    pub fn bgra(&self) -> bool {
        self.bgra
    }
}

/// A surface with its swapchain and presentation resources; everything is destroyed on drop.
pub struct Swapchain {
    shared: Arc<Shared>,
    surface_loader: khr::surface::Instance,
    surface: vk::SurfaceKHR,
    loader: khr::swapchain::Device,
    raw: vk::SwapchainKHR,
    images: Vec<vk::Image>,
    /// Signalled by the blit of image i, waited by its present.
    render_finished: Vec<vk::Semaphore>,
    format: vk::SurfaceFormatKHR,
    extent: vk::Extent2D,
    wanted: [u32; 2],
    stale: bool,
    queue: vk::Queue,
    /// Signalled by acquires, waited by the frames that fill the images; used in turn.
    acquire: Vec<vk::Semaphore>,
    next_acquire: usize,
    /// Swapchains created so far (names the objects of each generation apart).
    generation: u32,
}

impl Swapchain {
    /// Creates a surface on the window and a swapchain of about `size` pixels. The device must
    /// have been opened with `surface_instance_extensions` and `swapchain_device_extensions`.
    ///
    /// # Safety
    /// The handles must be valid and the window must outlive the returned swapchain.
    pub unsafe fn new(
        gpu: &Gpu,
        display: RawDisplayHandle,
        window: RawWindowHandle,
        size: [u32; 2],
    ) -> Result<Swapchain> {
        let shared = gpu.shared.clone();
        let surface_loader = khr::surface::Instance::new(&shared.entry, &shared.instance);
        let surface = ash_window::create_surface(&shared.entry, &shared.instance, display, window, None)
            .vk("vkCreate*SurfaceKHR")?;
        gpu.name(surface, "trisample.surface");
        let mut sc = Swapchain {
            loader: khr::swapchain::Device::new(&shared.instance, &shared.device),
            shared,
            surface_loader,
            surface,
            raw: vk::SwapchainKHR::null(),
            images: Vec::new(),
            render_finished: Vec::new(),
            format: vk::SurfaceFormatKHR::default(),
            extent: vk::Extent2D::default(),
            wanted: size,
            stale: true,
            queue: gpu.queue,
            acquire: Vec::new(),
            next_acquire: 0,
            generation: 0,
        };
        // From here on `sc`'s Drop cleans up whatever was created.
        let supported = sc
            .surface_loader
            .get_physical_device_surface_support(sc.shared.physical, gpu.queue_family, surface)
            .vk("vkGetPhysicalDeviceSurfaceSupportKHR")?;
        if !supported {
            bail!("device '{}': its queue family {} cannot present to this window", gpu.info.name, gpu.queue_family);
        }
        sc.format = choose_format(&sc.surface_loader, sc.shared.physical, surface)?;
        for i in 0..FRAMES_IN_FLIGHT {
            let semaphore =
                sc.shared.device.create_semaphore(&vk::SemaphoreCreateInfo::default(), None).vk("vkCreateSemaphore")?;
            gpu.name(semaphore, &format!("trisample.present.acquire{i}"));
            sc.acquire.push(semaphore);
        }
        sc.recreate(gpu)?;
        Ok(sc)
    }

    /// The swapchain images' size (what a frame should be rendered at).
    pub fn extent(&self) -> [u32; 2] {
        [self.extent.width, self.extent.height]
    }

    /// The swapchain's pixel format, for logs.
    pub fn format_name(&self) -> String {
        format!("{:?}", self.format.format)
    }

    pub fn image_count(&self) -> usize {
        self.images.len()
    }

    /// Asks for a swapchain of `size` (the window's new inner size), made on the next present.
    pub fn resize(&mut self, size: [u32; 2]) {
        if size != self.wanted || size != self.extent() {
            self.wanted = size;
            self.stale = true;
        }
    }

    /// Recreates the swapchain now if a resize or an out-of-date result asked for it.
    pub fn refresh(&mut self, gpu: &Gpu) -> Result<()> {
        if self.stale {
            self.recreate(gpu)?;
        }
        Ok(())
    }

    fn recreate(&mut self, gpu: &Gpu) -> Result<()> {
        let dev = &self.shared.device;
        // Every earlier blit and present has finished with the old images and semaphores.
        unsafe { dev.device_wait_idle() }.vk("vkDeviceWaitIdle")?;
        let caps =
            unsafe { self.surface_loader.get_physical_device_surface_capabilities(self.shared.physical, self.surface) }
                .vk("vkGetPhysicalDeviceSurfaceCapabilitiesKHR")?;
        let extent = if caps.current_extent.width == u32::MAX {
            vk::Extent2D {
                width: self.wanted[0].clamp(caps.min_image_extent.width, caps.max_image_extent.width),
                height: self.wanted[1].clamp(caps.min_image_extent.height, caps.max_image_extent.height),
            }
        } else {
            caps.current_extent
        };
        if extent.width == 0 || extent.height == 0 {
            // Minimised: keep the old swapchain (if any) and try again later.
            self.stale = true;
            self.extent = extent;
            return Ok(());
        }
        if !caps.supported_usage_flags.contains(vk::ImageUsageFlags::TRANSFER_DST) {
            bail!("the window's swapchain images cannot be transfer destinations (needed to copy frames in)");
        }
        let mut count = caps.min_image_count + 1;
        if caps.max_image_count != 0 {
            count = count.min(caps.max_image_count);
        }
        let alpha = [
            vk::CompositeAlphaFlagsKHR::OPAQUE,
            vk::CompositeAlphaFlagsKHR::INHERIT,
            vk::CompositeAlphaFlagsKHR::PRE_MULTIPLIED,
            vk::CompositeAlphaFlagsKHR::POST_MULTIPLIED,
        ]
        .into_iter()
        .find(|&a| caps.supported_composite_alpha.contains(a))
        .unwrap_or(vk::CompositeAlphaFlagsKHR::OPAQUE);
        let old = self.raw;
        let info = vk::SwapchainCreateInfoKHR::default()
            .surface(self.surface)
            .min_image_count(count)
            .image_format(self.format.format)
            .image_color_space(self.format.color_space)
            .image_extent(extent)
            .image_array_layers(1)
            .image_usage(vk::ImageUsageFlags::TRANSFER_DST)
            .image_sharing_mode(vk::SharingMode::EXCLUSIVE)
            .pre_transform(caps.current_transform)
            .composite_alpha(alpha)
            .present_mode(vk::PresentModeKHR::FIFO)
            .clipped(true)
            .old_swapchain(old);
        let raw = unsafe { self.loader.create_swapchain(&info, None) }.vk("vkCreateSwapchainKHR")?;
        unsafe {
            for &s in &self.render_finished {
                dev.destroy_semaphore(s, None);
            }
            self.render_finished.clear();
            if old != vk::SwapchainKHR::null() {
                self.loader.destroy_swapchain(old, None);
            }
        }
        self.raw = raw;
        self.generation += 1;
        let g = self.generation;
        gpu.name(raw, &format!("trisample.swapchain.gen{g}"));
        self.images = unsafe { self.loader.get_swapchain_images(raw) }.vk("vkGetSwapchainImagesKHR")?;
        for (i, &image) in self.images.iter().enumerate() {
            gpu.name(image, &format!("trisample.swapchain.gen{g}.image{i}"));
            let s =
                unsafe { dev.create_semaphore(&vk::SemaphoreCreateInfo::default(), None) }.vk("vkCreateSemaphore")?;
            gpu.name(s, &format!("trisample.swapchain.gen{g}.render_finished{i}"));
            self.render_finished.push(s);
        }
        self.extent = extent;
        self.wanted = [extent.width, extent.height];
        self.stale = false;
        log::debug!("swapchain {g}: {}x{}, {} images, {:?}", extent.width, extent.height, count, self.format.format);
        Ok(())
    }

    /// The next swapchain image to fill, or None when the swapchain is out of date or the window
    /// has no area (the frame is then skipped; the swapchain is recreated on the next call).
    pub fn acquire(&mut self, gpu: &Gpu) -> Result<Option<PresentTarget>> {
        self.refresh(gpu)?;
        if self.raw == vk::SwapchainKHR::null() || self.extent.width == 0 || self.extent.height == 0 {
            return Ok(None);
        }
        let acquired = self.acquire[self.next_acquire];
        let result = unsafe { self.loader.acquire_next_image(self.raw, u64::MAX, acquired, vk::Fence::null()) };
        let index = match result {
            Ok((i, suboptimal)) => {
                // The semaphore is signalled even when suboptimal: present this one, then recreate.
                self.stale |= suboptimal;
                i
            }
            Err(vk::Result::ERROR_OUT_OF_DATE_KHR) => {
                self.stale = true;
                return Ok(None);
            }
            Err(e) => return Err(super::VkError { call: "vkAcquireNextImageKHR", result: e }.into()),
        };
        self.next_acquire = (self.next_acquire + 1) % self.acquire.len();
        Ok(Some(PresentTarget {
            image: self.images[index as usize],
            index,
            acquired,
            rendered: self.render_finished[index as usize],
            extent: self.extent(),
            bgra: matches!(self.format.format, vk::Format::B8G8R8A8_UNORM | vk::Format::B8G8R8A8_SRGB),
        }))
    }

    /// Queues a filled image (its frame was submitted with it) for presentation.
    pub fn present(&mut self, target: PresentTarget) -> Result<Presented> {
        let swapchains = [self.raw];
        let indices = [target.index];
        let waits = [target.rendered];
        let present =
            vk::PresentInfoKHR::default().wait_semaphores(&waits).swapchains(&swapchains).image_indices(&indices);
        match unsafe { self.loader.queue_present(self.queue, &present) } {
            Ok(suboptimal) => self.stale |= suboptimal,
            Err(vk::Result::ERROR_OUT_OF_DATE_KHR) => self.stale = true,
            Err(e) => return Err(super::VkError { call: "vkQueuePresentKHR", result: e }.into()),
        }
        Ok(Presented::Shown)
    }
}

/// An 8-bit BGRA or RGBA format, UNORM preferred (the display image's sRGB-encoded bytes are
/// copied in unchanged; an SRGB swapchain shows the same bytes the same way). Anything else is an
/// error naming what the surface offers.
fn choose_format(
    loader: &khr::surface::Instance,
    physical: vk::PhysicalDevice,
    surface: vk::SurfaceKHR,
) -> Result<vk::SurfaceFormatKHR> {
    let formats = unsafe { loader.get_physical_device_surface_formats(physical, surface) }
        .vk("vkGetPhysicalDeviceSurfaceFormatsKHR")?;
    let preferred =
        [vk::Format::B8G8R8A8_UNORM, vk::Format::R8G8B8A8_UNORM, vk::Format::B8G8R8A8_SRGB, vk::Format::R8G8B8A8_SRGB];
    preferred.iter().find_map(|&p| formats.iter().find(|f| f.format == p).copied()).with_context(|| {
        let offered: Vec<String> = formats.iter().map(|f| format!("{:?}", f.format)).collect();
        format!("the window's surface offers no 8-bit BGRA/RGBA format (it offers {})", offered.join(", "))
    })
}

impl Drop for Swapchain {
    fn drop(&mut self) {
        unsafe {
            let dev = &self.shared.device;
            let _ = dev.device_wait_idle();
            for &s in &self.acquire {
                dev.destroy_semaphore(s, None);
            }
            for &s in &self.render_finished {
                dev.destroy_semaphore(s, None);
            }
            if self.raw != vk::SwapchainKHR::null() {
                self.loader.destroy_swapchain(self.raw, None);
            }
            self.surface_loader.destroy_surface(self.surface, None);
        }
    }
}
