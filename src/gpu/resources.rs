//! Buffers and images with their memory, created from plain descriptions (samplers live in
//! samplers.rs, texture arrays and their upload in textures.rs).

use super::context::{Gpu, Shared};
use super::VkContext;
use anyhow::{bail, Context as _, Result};
use ash::vk;
use gpu_allocator::vulkan::{Allocation, AllocationCreateDesc, AllocationScheme};
use gpu_allocator::MemoryLocation;
use std::sync::Arc;

/// What a buffer is used for: Vulkan usage flags under trisample's names, combined with `|`.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct BufferUsage(pub(crate) vk::BufferUsageFlags);

impl BufferUsage {
    pub const STORAGE: BufferUsage = BufferUsage(vk::BufferUsageFlags::STORAGE_BUFFER);
    pub const UNIFORM: BufferUsage = BufferUsage(vk::BufferUsageFlags::UNIFORM_BUFFER);
    pub const INDIRECT: BufferUsage = BufferUsage(vk::BufferUsageFlags::INDIRECT_BUFFER);
    pub const TRANSFER_SRC: BufferUsage = BufferUsage(vk::BufferUsageFlags::TRANSFER_SRC);
    pub const TRANSFER_DST: BufferUsage = BufferUsage(vk::BufferUsageFlags::TRANSFER_DST);
    pub const DEVICE_ADDRESS: BufferUsage = BufferUsage(vk::BufferUsageFlags::SHADER_DEVICE_ADDRESS);
    /// Read by acceleration-structure builds (vertices, indices, instances).
    pub const AS_BUILD_INPUT: BufferUsage =
        BufferUsage(vk::BufferUsageFlags::ACCELERATION_STRUCTURE_BUILD_INPUT_READ_ONLY_KHR);
    pub const AS_STORAGE: BufferUsage = BufferUsage(vk::BufferUsageFlags::ACCELERATION_STRUCTURE_STORAGE_KHR);

    pub fn contains(self, other: BufferUsage) -> bool {
        self.0.contains(other.0)
    }
}

impl std::ops::BitOr for BufferUsage {
    type Output = BufferUsage;
    fn bitor(self, rhs: BufferUsage) -> BufferUsage {
        BufferUsage(self.0 | rhs.0)
    }
}

/// What an image is used for, combined with `|`.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct ImageUsage(pub(crate) vk::ImageUsageFlags);

impl ImageUsage {
    pub const STORAGE: ImageUsage = ImageUsage(vk::ImageUsageFlags::STORAGE);
    pub const SAMPLED: ImageUsage = ImageUsage(vk::ImageUsageFlags::SAMPLED);
    pub const TRANSFER_SRC: ImageUsage = ImageUsage(vk::ImageUsageFlags::TRANSFER_SRC);
    pub const TRANSFER_DST: ImageUsage = ImageUsage(vk::ImageUsageFlags::TRANSFER_DST);
}

impl std::ops::BitOr for ImageUsage {
    type Output = ImageUsage;
    fn bitor(self, rhs: ImageUsage) -> ImageUsage {
        ImageUsage(self.0 | rhs.0)
    }
}

/// The texel formats trisample uses.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Format {
    /// Linear RGBA, 32-bit float a channel (the screen's radiance).
    Rgba32Float,
    /// One 32-bit unsigned integer (packed level colours, packed display bytes).
    R32Uint,
    /// Two 32-bit unsigned integers (packed first hits of geometry-aware decisions).
    Rg32Uint,
    /// Four 32-bit unsigned integers (temporal reuse's pixel hits).
    Rgba32Uint,
    /// 8-bit sRGB-encoded RGBA (sampled colour textures).
    Rgba8Srgb,
    /// 8-bit linear RGBA (sampled data textures: normals, metallic-roughness, occlusion).
    Rgba8Unorm,
}

impl Format {
    pub(crate) fn vk(self) -> vk::Format {
        match self {
            Format::Rgba32Float => vk::Format::R32G32B32A32_SFLOAT,
            Format::R32Uint => vk::Format::R32_UINT,
            Format::Rg32Uint => vk::Format::R32G32_UINT,
            Format::Rgba32Uint => vk::Format::R32G32B32A32_UINT,
            Format::Rgba8Srgb => vk::Format::R8G8B8A8_SRGB,
            Format::Rgba8Unorm => vk::Format::R8G8B8A8_UNORM,
        }
    }

    /// Bytes a texel.
    pub fn texel_bytes(self) -> u64 {
        match self {
            Format::Rgba32Float | Format::Rgba32Uint => 16,
            Format::Rg32Uint => 8,
            Format::R32Uint | Format::Rgba8Srgb | Format::Rgba8Unorm => 4,
        }
    }
}

/// A buffer to create.
#[derive(Clone, Debug)]
pub struct BufferDesc<'a> {
    pub name: &'a str,
    pub size: u64,
    pub usage: BufferUsage,
    pub location: MemoryLocation,
    /// Extra alignment the allocator cannot know (e.g. acceleration-structure scratch).
    pub alignment: u64,
}

impl<'a> BufferDesc<'a> {
    pub fn new(name: &'a str, size: u64, usage: BufferUsage, location: MemoryLocation) -> Self {
        BufferDesc { name, size, usage, location, alignment: 1 }
    }
}

pub struct Buffer {
    pub raw: vk::Buffer,
    pub size: u64,
    /// The device address, when created with SHADER_DEVICE_ADDRESS usage.
    pub address: u64,
    pub name: String,
    location: MemoryLocation,
    allocation: Option<Allocation>,
    shared: Arc<Shared>,
}

impl Buffer {
    /// Refuses to map GPU-only memory when the device is treated as discrete, where it could
    /// not be mapped at all.
    fn check_mappable(&self) -> Result<()> {
        if self.shared.discrete_memory && self.location == MemoryLocation::GpuOnly {
            bail!("buffer '{}' is GPU-only: a discrete GPU cannot map it (copy through a staging buffer)", self.name);
        }
        Ok(())
    }

    /// The first `len` elements of a host-visible buffer's mapping, to write in place.
    pub fn mapped_mut<T: bytemuck::Pod>(&mut self, len: usize) -> Result<&mut [T]> {
        self.check_mappable()?;
        let name = self.name.clone();
        let bytes = len * std::mem::size_of::<T>();
        let slice = self
            .allocation
            .as_mut()
            .and_then(|a| a.mapped_slice_mut())
            .with_context(|| format!("buffer '{name}' is not host-visible"))?;
        if bytes > slice.len() {
            bail!("buffer '{name}': mapping {bytes} bytes of {}", slice.len());
        }
        bytemuck::try_cast_slice_mut(&mut slice[..bytes]).map_err(|e| {
            anyhow::anyhow!("buffer '{name}': its mapping cannot hold {}: {e}", std::any::type_name::<T>())
        })
    }

    /// Copies `data` into a host-visible buffer.
    pub fn write<T: bytemuck::Pod>(&mut self, data: &[T]) -> Result<()> {
        let bytes: &[u8] = bytemuck::cast_slice(data);
        self.mapped_mut::<u8>(bytes.len())?.copy_from_slice(bytes);
        Ok(())
    }

    /// Reads a host-visible buffer as a vector of `T` (the whole buffer).
    pub fn read<T: bytemuck::Pod>(&self) -> Result<Vec<T>> {
        self.check_mappable()?;
        let slice = self
            .allocation
            .as_ref()
            .and_then(|a| a.mapped_slice())
            .with_context(|| format!("buffer '{}' is not host-visible", self.name))?;
        let n = self.size as usize / std::mem::size_of::<T>();
        Ok(bytemuck::pod_collect_to_vec(&slice[..n * std::mem::size_of::<T>()]))
    }
}

impl Drop for Buffer {
    fn drop(&mut self) {
        unsafe { self.shared.device.destroy_buffer(self.raw, None) };
        free(&self.shared, self.allocation.take());
    }
}

/// A 2D image to create. `create_image` keeps it in GENERAL layout for its whole life (storage
/// images); `create_texture` fills a sampled one and leaves it SHADER_READ_ONLY_OPTIMAL.
#[derive(Clone, Debug)]
pub struct ImageDesc<'a> {
    pub name: &'a str,
    pub width: u32,
    pub height: u32,
    pub format: Format,
    pub usage: ImageUsage,
    /// Mip levels (1 for a storage image; `full_mip_chain` for a texture).
    pub mip_levels: u32,
}

/// Levels of a full mip chain down to 1×1.
pub fn full_mip_chain(width: u32, height: u32) -> u32 {
    32 - width.max(height).max(1).leading_zeros()
}

pub struct Image {
    pub raw: vk::Image,
    pub view: vk::ImageView,
    pub width: u32,
    pub height: u32,
    pub format: Format,
    pub mip_levels: u32,
    pub name: String,
    allocation: Option<Allocation>,
    shared: Arc<Shared>,
}

impl Drop for Image {
    fn drop(&mut self) {
        unsafe {
            self.shared.device.destroy_image_view(self.view, None);
            self.shared.device.destroy_image(self.raw, None);
        }
        free(&self.shared, self.allocation.take());
    }
}

fn free(shared: &Shared, allocation: Option<Allocation>) {
    let (Some(a), Ok(mut guard)) = (allocation, shared.allocator.lock()) else { return };
    if let Some(alloc) = guard.as_mut() {
        if let Err(e) = alloc.free(a) {
            log::error!("freeing GPU memory: {e}");
        }
    }
}

impl Gpu {
    fn allocate(
        &self,
        name: &str,
        mut req: vk::MemoryRequirements,
        location: MemoryLocation,
        linear: bool,
    ) -> Result<Allocation> {
        let mut guard = self.shared.allocator.lock().map_err(|_| anyhow::anyhow!("allocator lock poisoned"))?;
        let alloc = guard.as_mut().context("allocator already destroyed")?;
        req.alignment = req.alignment.max(1);
        alloc
            .allocate(&AllocationCreateDesc {
                name,
                requirements: req,
                location,
                linear,
                allocation_scheme: AllocationScheme::GpuAllocatorManaged,
            })
            .with_context(|| format!("allocating {} bytes of GPU memory for '{name}'", req.size))
    }

    pub fn create_buffer(&self, desc: &BufferDesc) -> Result<Buffer> {
        if desc.size == 0 {
            bail!("buffer '{}': size 0", desc.name);
        }
        let dev = self.device();
        let info = vk::BufferCreateInfo::default()
            .size(desc.size)
            .usage(desc.usage.0)
            .sharing_mode(vk::SharingMode::EXCLUSIVE);
        let raw = unsafe { dev.create_buffer(&info, None) }.vk("vkCreateBuffer")?;
        let mut req = unsafe { dev.get_buffer_memory_requirements(raw) };
        req.alignment = req.alignment.max(desc.alignment);
        let allocation = match self.allocate(desc.name, req, desc.location, true) {
            Ok(a) => a,
            Err(e) => {
                unsafe { dev.destroy_buffer(raw, None) };
                return Err(e);
            }
        };
        let mut buffer = Buffer {
            raw,
            size: desc.size,
            address: 0,
            name: desc.name.to_string(),
            location: desc.location,
            allocation: None,
            shared: self.shared.clone(),
        };
        let (memory, offset) = unsafe { (allocation.memory(), allocation.offset()) };
        buffer.allocation = Some(allocation);
        unsafe { dev.bind_buffer_memory(raw, memory, offset) }
            .vk("vkBindBufferMemory")
            .with_context(|| format!("buffer '{}' ({} bytes)", desc.name, desc.size))?;
        if desc.usage.contains(BufferUsage::DEVICE_ADDRESS) {
            buffer.address =
                unsafe { dev.get_buffer_device_address(&vk::BufferDeviceAddressInfo::default().buffer(raw)) };
        }
        self.name(raw, desc.name);
        Ok(buffer)
    }

    /// A device-local buffer filled with `data` through a staging copy.
    pub fn create_buffer_with_data<T: bytemuck::Pod>(&self, desc: &BufferDesc, data: &[T]) -> Result<Buffer> {
        self.create_buffer_filled(desc, data.len(), |dst: &mut [T]| dst.copy_from_slice(data))
    }

    /// A device-local buffer of `len` elements written by `fill` straight into the staging
    /// memory: a list made for the GPU alone (48 MB of BVH triangles at a million) then needs no
    /// host copy of its own.
    pub fn create_buffer_filled<T: bytemuck::Pod>(
        &self,
        desc: &BufferDesc,
        len: usize,
        fill: impl FnOnce(&mut [T]),
    ) -> Result<Buffer> {
        let bytes = len * std::mem::size_of::<T>();
        let size = (bytes as u64).max(16);
        let usage = desc.usage | BufferUsage::TRANSFER_DST;
        let buffer = self.create_buffer(&BufferDesc { size, usage, ..desc.clone() })?;
        if bytes == 0 {
            return Ok(buffer);
        }
        let staging_name = format!("{}.staging", desc.name);
        let mut staging = self.create_buffer(&BufferDesc::new(
            &staging_name,
            size,
            BufferUsage::TRANSFER_SRC,
            MemoryLocation::CpuToGpu,
        ))?;
        fill(staging.mapped_mut(len)?);
        self.one_shot("upload", |dev, cmd| unsafe {
            let region = vk::BufferCopy { src_offset: 0, dst_offset: 0, size: bytes as u64 };
            dev.cmd_copy_buffer(cmd, staging.raw, buffer.raw, &[region]);
        })?;
        Ok(buffer)
    }

    /// An image in GENERAL layout (all its mip levels).
    pub fn create_image(&self, desc: &ImageDesc) -> Result<Image> {
        self.create_image_in(desc, true)
    }

    /// An image, moved to GENERAL when `to_general` (else left UNDEFINED for the caller).
    fn create_image_in(&self, desc: &ImageDesc, to_general: bool) -> Result<Image> {
        self.create_image_layers(desc, 1, vk::ImageViewType::TYPE_2D, to_general)
    }

    /// An image of `layers` array layers seen through a view of `view_type`.
    pub(super) fn create_image_layers(
        &self,
        desc: &ImageDesc,
        layers: u32,
        view_type: vk::ImageViewType,
        to_general: bool,
    ) -> Result<Image> {
        if desc.width == 0 || desc.height == 0 {
            bail!("image '{}': size {}x{} is empty", desc.name, desc.width, desc.height);
        }
        let mut image = self.create_bound_image(desc, layers)?;
        let view_info = vk::ImageViewCreateInfo::default()
            .image(image.raw)
            .view_type(view_type)
            .format(desc.format.vk())
            .subresource_range(layer_range(0, desc.mip_levels.max(1), layers.max(1)));
        image.view = unsafe { self.device().create_image_view(&view_info, None) }.vk("vkCreateImageView")?;
        self.name(image.raw, desc.name);
        self.name(image.view, &format!("{}.view", desc.name));
        if !to_general {
            return Ok(image); // a texture: create_texture sets its layouts
        }
        self.transition_to_general(image.raw, desc.mip_levels.max(1))?;
        Ok(image)
    }

    /// The image of `desc` with `layers` array layers and its device-local memory bound, but no
    /// view yet. From the allocation on, the returned `Image` owns image and memory, so a failure
    /// after this (binding here, the view in the caller) frees both when it drops.
    fn create_bound_image(&self, desc: &ImageDesc, layers: u32) -> Result<Image> {
        let dev = self.device();
        let info = vk::ImageCreateInfo::default()
            .image_type(vk::ImageType::TYPE_2D)
            .format(desc.format.vk())
            .extent(vk::Extent3D { width: desc.width, height: desc.height, depth: 1 })
            .mip_levels(desc.mip_levels.max(1))
            .array_layers(layers.max(1))
            .samples(vk::SampleCountFlags::TYPE_1)
            .tiling(vk::ImageTiling::OPTIMAL)
            .usage(desc.usage.0)
            .initial_layout(vk::ImageLayout::UNDEFINED);
        let raw = unsafe { dev.create_image(&info, None) }
            .vk("vkCreateImage")
            .with_context(|| format!("image '{}' ({}x{})", desc.name, desc.width, desc.height))?;
        let req = unsafe { dev.get_image_memory_requirements(raw) };
        let allocation = match self.allocate(desc.name, req, MemoryLocation::GpuOnly, false) {
            Ok(a) => a,
            Err(e) => {
                unsafe { dev.destroy_image(raw, None) };
                return Err(e);
            }
        };
        let (memory, offset) = unsafe { (allocation.memory(), allocation.offset()) };
        let image = Image {
            raw,
            view: vk::ImageView::null(),
            width: desc.width,
            height: desc.height,
            format: desc.format,
            mip_levels: desc.mip_levels.max(1),
            name: desc.name.to_string(),
            allocation: Some(allocation),
            shared: self.shared.clone(),
        };
        unsafe { dev.bind_image_memory(raw, memory, offset) }
            .vk("vkBindImageMemory")
            .with_context(|| format!("image '{}' ({}x{})", desc.name, desc.width, desc.height))?;
        Ok(image)
    }

    /// Moves all `mip_levels` of a new image from UNDEFINED to GENERAL, the one layout a storage
    /// image keeps for its whole life: shaders and transfers may then read and write it alike.
    fn transition_to_general(&self, raw: vk::Image, mip_levels: u32) -> Result<()> {
        self.one_shot("image layout", |dev, cmd| unsafe {
            let barrier = image_barrier(
                raw,
                mip_range(0, mip_levels),
                (vk::ImageLayout::UNDEFINED, vk::ImageLayout::GENERAL),
                vk::AccessFlags::empty(),
                vk::AccessFlags::SHADER_READ
                    | vk::AccessFlags::SHADER_WRITE
                    | vk::AccessFlags::TRANSFER_READ
                    | vk::AccessFlags::TRANSFER_WRITE,
            );
            dev.cmd_pipeline_barrier(
                cmd,
                vk::PipelineStageFlags::TOP_OF_PIPE,
                // Images are only used by compute shaders and transfers here.
                vk::PipelineStageFlags::COMPUTE_SHADER | vk::PipelineStageFlags::TRANSFER,
                vk::DependencyFlags::empty(),
                &[],
                &[],
                &[barrier],
            );
        })
    }
}

pub(crate) fn layer_range(base: u32, count: u32, layers: u32) -> vk::ImageSubresourceRange {
    vk::ImageSubresourceRange {
        aspect_mask: vk::ImageAspectFlags::COLOR,
        base_mip_level: base,
        level_count: count,
        base_array_layer: 0,
        layer_count: layers,
    }
}

pub(crate) fn mip_range(base: u32, count: u32) -> vk::ImageSubresourceRange {
    vk::ImageSubresourceRange {
        aspect_mask: vk::ImageAspectFlags::COLOR,
        base_mip_level: base,
        level_count: count,
        base_array_layer: 0,
        layer_count: 1,
    }
}

/// A layout transition of `range` of `image` (no queue-family transfer).
pub(crate) fn image_barrier(
    image: vk::Image,
    range: vk::ImageSubresourceRange,
    (old, new): (vk::ImageLayout, vk::ImageLayout),
    src_access: vk::AccessFlags,
    dst_access: vk::AccessFlags,
) -> vk::ImageMemoryBarrier<'static> {
    vk::ImageMemoryBarrier::default()
        .old_layout(old)
        .new_layout(new)
        .src_access_mask(src_access)
        .dst_access_mask(dst_access)
        .src_queue_family_index(vk::QUEUE_FAMILY_IGNORED)
        .dst_queue_family_index(vk::QUEUE_FAMILY_IGNORED)
        .image(image)
        .subresource_range(range)
}

pub(crate) fn color_range() -> vk::ImageSubresourceRange {
    vk::ImageSubresourceRange {
        aspect_mask: vk::ImageAspectFlags::COLOR,
        base_mip_level: 0,
        level_count: 1,
        base_array_layer: 0,
        layer_count: 1,
    }
}
