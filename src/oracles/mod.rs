//! Host twins of the shaders, kept as test oracles. Each module is named after the shader it
//! mirrors and follows its formulas in its order, so a test can run the twin on what the GPU read
//! and compare it with what the GPU wrote. No frame calls them. Twins that the renderer itself
//! also needs stay beside their users: the level colour packing (`sampling::pack`), the per-sample bits
//! (`sampling::bits`), the lattices and support tables (`sampling::lattice`), the tone curve
//! (`tonemap`) and the BVH traversal's CPU side (`accel::bvh`).

/// shaders/cover.comp: coverage for thin features.
pub mod cover;
/// shaders/decide.comp: the decision.
pub mod decide;
/// shaders/geometry.glsl: packed first hits and geometric edges.
pub mod geometry;
/// shaders/refine.comp: the refinement's fates and interpolation.
pub mod refine;
/// shaders/resolve.comp: the finest level to the screen.
pub mod resolve;
/// shaders/temporal.comp: reprojection and the history test.
pub mod temporal;
