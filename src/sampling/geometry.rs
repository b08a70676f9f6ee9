//! A coarse sample's packed first hit as geometry-aware decisions (`--metric geometry|both`)
//! store it (shaders/geometry.glsl); its twin, the geometric edge test, is `oracles::geometry`.

/// The object key of a miss.
pub const MISS: u32 = u32::MAX;

/// A packed first hit as the GPU stores it: (object key, snorm8 octahedral normal in the low 16
/// bits + half-float inverse distance in the high 16).
pub type PackedGeo = [u32; 2];
