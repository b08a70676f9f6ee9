//! trisample: multi-resolution adaptive supersampling on a triangular ("tri-adaptive",
//! offset-row) sample grid, ray traced with raw Vulkan.
//!
//! Modules follow the frame's flow: `scene` (host model) → `accel` (trace back-ends) →
//! `sampling` (the paper's method) → `render` (one frame end to end) → `image_io`.
//! Only `gpu` touches Vulkan.

pub mod accel;
pub mod bench;
pub mod cli;
pub mod gpu;
pub mod image_io;
pub mod json_number;
pub mod layout;
pub mod metrics;
pub mod oracles;
pub mod render;
pub mod sampling;
pub mod scene;
pub mod setting;
pub mod shaders;
pub mod tonemap;
pub mod viewer;
