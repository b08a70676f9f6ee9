//! Ray-query acceleration structures: one BLAS per mesh, one TLAS of instances, built on the
//! device with vkCmdBuildAccelerationStructuresKHR (lavapipe has no host builds).

use super::context::{Gpu, Shared};
use super::resources::{Buffer, BufferDesc, BufferUsage};
use super::VkContext;
use anyhow::{bail, Context as _, Result};
use ash::vk;
use gpu_allocator::MemoryLocation;
use std::sync::Arc;

/// One triangle mesh for a BLAS: positions (xyz) and 32-bit indices, three per triangle.
pub struct BlasDesc<'a> {
    pub name: &'a str,
    pub positions: &'a [[f32; 3]],
    pub indices: &'a [u32],
    /// Built with the OPAQUE geometry flag (no candidate hits reach the shader); false for
    /// geometry the shader tests itself (alpha masks).
    pub opaque: bool,
}

/// One instance of a BLAS in the TLAS.
pub struct TlasInstance {
    pub blas: usize,
    /// Row-major 3x4 object-to-world matrix.
    pub transform: [f32; 12],
    /// Read in shaders as rayQueryGetIntersectionInstanceCustomIndexEXT (24 bits).
    pub custom_index: u32,
}

pub struct TlasDesc<'a> {
    pub name: &'a str,
    pub instances: &'a [TlasInstance],
}

/// A built acceleration structure and the buffer that holds it.
pub struct AccelStruct {
    pub raw: vk::AccelerationStructureKHR,
    pub address: u64,
    pub buffer: Buffer,
    shared: Arc<Shared>,
}

impl Drop for AccelStruct {
    fn drop(&mut self) {
        if let Some(loader) = &self.shared.accel {
            unsafe { loader.destroy_acceleration_structure(self.raw, None) };
        }
    }
}

/// VkAccelerationStructureInstanceKHR, laid out by hand so it can be written as bytes.
#[repr(C)]
#[derive(Clone, Copy, bytemuck::Pod, bytemuck::Zeroable)]
struct RawInstance {
    transform: [f32; 12],
    custom_index_and_mask: u32,
    sbt_offset_and_flags: u32,
    blas_address: u64,
}

/// Inputs that must live until the build's commands have run.
struct Pending {
    inputs: Vec<Buffer>,
}

const BUILD_INPUT: BufferUsage = BufferUsage(vk::BufferUsageFlags::from_raw(
    vk::BufferUsageFlags::ACCELERATION_STRUCTURE_BUILD_INPUT_READ_ONLY_KHR.as_raw()
        | vk::BufferUsageFlags::SHADER_DEVICE_ADDRESS.as_raw(),
));

impl Gpu {
    /// Builds every BLAS, then the TLAS over them, in one submission with a build→build
    /// barrier between the levels and a build→compute barrier at the end.
    pub fn create_scene_accel(&self, blases: &[BlasDesc], tlas: &TlasDesc) -> Result<(Vec<AccelStruct>, AccelStruct)> {
        let loader = self.shared.accel.as_ref().context("this device was opened without ray-query support")?;
        let mut pending = Pending { inputs: Vec::new() };
        let mut built = Vec::new();
        let mut builds = Vec::new(); // (geometry, build info parts, range)
        for desc in blases {
            let (geometry, count) = self.triangle_geometry(desc, &mut pending)?;
            let (accel, scratch) =
                self.prepare(loader, desc.name, vk::AccelerationStructureTypeKHR::BOTTOM_LEVEL, geometry, count)?;
            builds.push((geometry, count, accel.raw, scratch.address, vk::AccelerationStructureTypeKHR::BOTTOM_LEVEL));
            pending.inputs.push(scratch);
            built.push(accel);
        }
        let (tgeometry, tcount) = self.instance_geometry(tlas, &built, &mut pending)?;
        let (top, tscratch) =
            self.prepare(loader, tlas.name, vk::AccelerationStructureTypeKHR::TOP_LEVEL, tgeometry, tcount)?;
        let top_build = (tgeometry, tcount, top.raw, tscratch.address, vk::AccelerationStructureTypeKHR::TOP_LEVEL);
        pending.inputs.push(tscratch);
        self.one_shot("accel build", |dev, cmd| {
            for b in &builds {
                record_build(loader, cmd, b);
            }
            as_barrier(
                dev,
                cmd,
                vk::PipelineStageFlags::ACCELERATION_STRUCTURE_BUILD_KHR,
                vk::AccessFlags::ACCELERATION_STRUCTURE_READ_KHR,
            );
            record_build(loader, cmd, &top_build);
            as_barrier(
                dev,
                cmd,
                vk::PipelineStageFlags::COMPUTE_SHADER,
                vk::AccessFlags::ACCELERATION_STRUCTURE_READ_KHR,
            );
        })?;
        drop(pending);
        Ok((built, top))
    }

    fn host_buffer<T: bytemuck::Pod>(&self, name: &str, data: &[T], pending: &mut Pending) -> Result<u64> {
        let bytes: &[u8] = bytemuck::cast_slice(data);
        let mut buf = self.create_buffer(&BufferDesc::new(
            name,
            (bytes.len() as u64).max(16),
            BUILD_INPUT,
            MemoryLocation::CpuToGpu,
        ))?;
        buf.write(bytes)?;
        let address = buf.address;
        pending.inputs.push(buf);
        Ok(address)
    }

    fn triangle_geometry(
        &self,
        desc: &BlasDesc,
        pending: &mut Pending,
    ) -> Result<(vk::AccelerationStructureGeometryKHR<'static>, u32)> {
        if desc.indices.is_empty() || !desc.indices.len().is_multiple_of(3) || desc.positions.is_empty() {
            bail!("BLAS '{}': needs at least one triangle (3 indices each)", desc.name);
        }
        let vaddr = self.host_buffer(&format!("{}.vertices", desc.name), desc.positions, pending)?;
        let iaddr = self.host_buffer(&format!("{}.indices", desc.name), desc.indices, pending)?;
        let triangles = vk::AccelerationStructureGeometryTrianglesDataKHR::default()
            .vertex_format(vk::Format::R32G32B32_SFLOAT)
            .vertex_data(vk::DeviceOrHostAddressConstKHR { device_address: vaddr })
            .vertex_stride(12)
            .max_vertex(desc.positions.len() as u32 - 1)
            .index_type(vk::IndexType::UINT32)
            .index_data(vk::DeviceOrHostAddressConstKHR { device_address: iaddr });
        let geometry = vk::AccelerationStructureGeometryKHR::default()
            .geometry_type(vk::GeometryTypeKHR::TRIANGLES)
            .geometry(vk::AccelerationStructureGeometryDataKHR { triangles })
            .flags(if desc.opaque { vk::GeometryFlagsKHR::OPAQUE } else { vk::GeometryFlagsKHR::empty() });
        Ok((geometry, (desc.indices.len() / 3) as u32))
    }

    fn instance_geometry(
        &self,
        desc: &TlasDesc,
        blases: &[AccelStruct],
        pending: &mut Pending,
    ) -> Result<(vk::AccelerationStructureGeometryKHR<'static>, u32)> {
        let mut raw = Vec::with_capacity(desc.instances.len());
        for (i, inst) in desc.instances.iter().enumerate() {
            let blas = blases.get(inst.blas).with_context(|| {
                format!("TLAS '{}': instance {i} names BLAS {} of {}", desc.name, inst.blas, blases.len())
            })?;
            if inst.custom_index >= 1 << 24 {
                bail!("TLAS '{}': instance {i} custom index {} does not fit 24 bits", desc.name, inst.custom_index);
            }
            raw.push(RawInstance {
                transform: inst.transform,
                custom_index_and_mask: inst.custom_index | (0xff << 24),
                sbt_offset_and_flags: vk::GeometryInstanceFlagsKHR::TRIANGLE_FACING_CULL_DISABLE.as_raw() << 24,
                blas_address: blas.address,
            });
        }
        if raw.is_empty() {
            bail!("TLAS '{}': no instances", desc.name);
        }
        let addr = self.host_buffer(&format!("{}.instances", desc.name), &raw, pending)?;
        let instances = vk::AccelerationStructureGeometryInstancesDataKHR::default()
            .array_of_pointers(false)
            .data(vk::DeviceOrHostAddressConstKHR { device_address: addr });
        let geometry = vk::AccelerationStructureGeometryKHR::default()
            .geometry_type(vk::GeometryTypeKHR::INSTANCES)
            .geometry(vk::AccelerationStructureGeometryDataKHR { instances })
            .flags(vk::GeometryFlagsKHR::OPAQUE);
        Ok((geometry, raw.len() as u32))
    }

    /// Sizes, allocates and creates an acceleration structure and its scratch buffer.
    fn prepare(
        &self,
        loader: &ash::khr::acceleration_structure::Device,
        name: &str,
        ty: vk::AccelerationStructureTypeKHR,
        geometry: vk::AccelerationStructureGeometryKHR<'static>,
        count: u32,
    ) -> Result<(AccelStruct, Buffer)> {
        let geometries = [geometry];
        let info = build_info(ty, &geometries);
        let mut sizes = vk::AccelerationStructureBuildSizesInfoKHR::default();
        unsafe {
            loader.get_acceleration_structure_build_sizes(
                vk::AccelerationStructureBuildTypeKHR::DEVICE,
                &info,
                &[count],
                &mut sizes,
            )
        };
        let storage = BufferUsage::AS_STORAGE | BufferUsage::DEVICE_ADDRESS;
        let buffer = self.create_buffer(&BufferDesc::new(
            name,
            sizes.acceleration_structure_size,
            storage,
            MemoryLocation::GpuOnly,
        ))?;
        let create = vk::AccelerationStructureCreateInfoKHR::default()
            .buffer(buffer.raw)
            .size(sizes.acceleration_structure_size)
            .ty(ty);
        let raw =
            unsafe { loader.create_acceleration_structure(&create, None) }.vk("vkCreateAccelerationStructureKHR")?;
        let address = unsafe {
            loader.get_acceleration_structure_device_address(
                &vk::AccelerationStructureDeviceAddressInfoKHR::default().acceleration_structure(raw),
            )
        };
        self.name(raw, name);
        let accel = AccelStruct { raw, address, buffer, shared: self.shared.clone() };
        let scratch_name = format!("{name}.scratch");
        let mut scratch_desc = BufferDesc::new(
            &scratch_name,
            sizes.build_scratch_size.max(16),
            BufferUsage::STORAGE | BufferUsage::DEVICE_ADDRESS,
            MemoryLocation::GpuOnly,
        );
        scratch_desc.alignment = self.as_scratch_alignment;
        let scratch = self.create_buffer(&scratch_desc)?;
        Ok((accel, scratch))
    }
}

fn build_info<'a>(
    ty: vk::AccelerationStructureTypeKHR,
    geometries: &'a [vk::AccelerationStructureGeometryKHR<'a>],
) -> vk::AccelerationStructureBuildGeometryInfoKHR<'a> {
    vk::AccelerationStructureBuildGeometryInfoKHR::default()
        .ty(ty)
        .flags(vk::BuildAccelerationStructureFlagsKHR::PREFER_FAST_TRACE)
        .mode(vk::BuildAccelerationStructureModeKHR::BUILD)
        .geometries(geometries)
}

type Build = (
    vk::AccelerationStructureGeometryKHR<'static>,
    u32,
    vk::AccelerationStructureKHR,
    u64,
    vk::AccelerationStructureTypeKHR,
);

fn record_build(loader: &ash::khr::acceleration_structure::Device, cmd: vk::CommandBuffer, b: &Build) {
    let geometries = [b.0];
    let info = build_info(b.4, &geometries)
        .dst_acceleration_structure(b.2)
        .scratch_data(vk::DeviceOrHostAddressKHR { device_address: b.3 });
    let range = [vk::AccelerationStructureBuildRangeInfoKHR {
        primitive_count: b.1,
        primitive_offset: 0,
        first_vertex: 0,
        transform_offset: 0,
    }];
    unsafe { loader.cmd_build_acceleration_structures(cmd, &[info], &[&range[..]]) };
}

fn as_barrier(
    dev: &ash::Device,
    cmd: vk::CommandBuffer,
    dst_stage: vk::PipelineStageFlags,
    dst_access: vk::AccessFlags,
) {
    let mem = vk::MemoryBarrier::default()
        .src_access_mask(vk::AccessFlags::ACCELERATION_STRUCTURE_WRITE_KHR)
        .dst_access_mask(dst_access);
    unsafe {
        dev.cmd_pipeline_barrier(
            cmd,
            vk::PipelineStageFlags::ACCELERATION_STRUCTURE_BUILD_KHR,
            dst_stage,
            vk::DependencyFlags::empty(),
            &[mem],
            &[],
            &[],
        )
    };
}
