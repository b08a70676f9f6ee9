//! Nothing relies on the host seeing GPU memory, as it can on lavapipe and integrated GPUs (one
//! memory type, device-local and host-visible). A discrete GPU cannot map its device-local
//! memory; `GpuDesc::discrete_memory` (or TRISAMPLE_DISCRETE_MEMORY=1, with which scripts/test
//! reruns the frame tests) makes mapping GPU-only buffers fail here as it would there.

mod common;

use common::*;
use gpu_allocator::MemoryLocation;
use trisample::gpu::{BufferDesc, BufferUsage, Gpu, GpuDesc};
use trisample::render::Renderer;
use trisample::scene::cornell_box;

fn discrete() -> GpuDesc {
    GpuDesc { validate: true, discrete_memory: true, ..Default::default() }
}

#[test]
fn gpu_only_buffers_are_not_mapped_as_on_a_discrete_gpu() {
    let gpu = Gpu::new(&discrete()).unwrap();
    let usage = BufferUsage::STORAGE | BufferUsage::TRANSFER_DST;
    let mut device_local =
        gpu.create_buffer(&BufferDesc::new("test.gpu_only", 64, usage, MemoryLocation::GpuOnly)).unwrap();
    let err = device_local.write(&[1u32; 4]).unwrap_err().to_string();
    assert!(err.contains("'test.gpu_only' is GPU-only"), "{err}");
    assert!(device_local.read::<u32>().is_err());
    // Staged uploads and host buffers go on working.
    let staged =
        gpu.create_buffer_with_data(&BufferDesc::new("test.staged", 0, usage, MemoryLocation::GpuOnly), &[7u32; 4]);
    assert!(staged.is_ok());
    let mut host = gpu
        .create_buffer(&BufferDesc::new("test.host", 64, BufferUsage::TRANSFER_SRC, MemoryLocation::CpuToGpu))
        .unwrap();
    host.write(&[1u32; 4]).unwrap();
    assert_eq!(gpu.validation().count(), 0, "{:#?}", gpu.validation().messages());
}

#[test]
fn frames_render_the_same_without_mapping_gpu_memory() {
    for backend in BACKENDS {
        let s = small_settings(32, 32);
        let plain = render_cornell(backend, &s);
        let mut r = Checked(Renderer::new(&discrete(), backend, cornell_box()).unwrap());
        let f = r.render(&s).unwrap();
        assert_eq!(f.image, plain.image, "{backend:?}");
        assert_eq!(f.stats.rays, plain.stats.rays);
    }
}
