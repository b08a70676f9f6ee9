//! `EXT_meshopt_compression` (and its successor `KHR_meshopt_compression`, the same bitstream):
//! a compressed buffer view is decoded with meshoptimizer's own decoder (the `meshopt` crate,
//! which vendors it) and its filter applied, giving the bytes the view would have held.
//!
//! meshoptimizer's decoders are safe on untrusted data (they return an error, never read or write
//! out of bounds) but `assert` their size arguments, so every argument is checked here first, and
//! the decoded size is bounded by the compressed size (the codecs cannot compress better than
//! 64:1; [`MAX_RATIO`] leaves room) before the output is allocated.

use anyhow::{anyhow, bail, Result};
use serde_json::Value;

/// Largest decoded size, as a multiple of the compressed size (plus [`SLACK`] bytes).
pub const MAX_RATIO: u128 = 128;
const SLACK: u128 = 1 << 16;

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Mode {
    Attributes,
    Triangles,
    Indices,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Filter {
    None,
    Octahedral,
    Quaternion,
    Exponential,
    Color,
}

/// A compressed view's extension object, checked.
pub(super) struct Compressed {
    pub buffer: usize,
    pub offset: u64,
    pub length: u64,
    pub stride: usize,
    pub count: usize,
    mode: Mode,
    filter: Filter,
}

fn uint(ext: &Value, key: &str, what: &str) -> Result<u64> {
    ext[key].as_u64().ok_or_else(|| anyhow!("{what}.{key} is missing or not a non-negative integer"))
}

impl Compressed {
    pub fn parse(ext: &Value, what: &str) -> Result<Compressed> {
        let buffer = uint(ext, "buffer", what)? as usize;
        let offset = if ext["byteOffset"].is_null() { 0 } else { uint(ext, "byteOffset", what)? };
        let length = uint(ext, "byteLength", what)?;
        let stride = uint(ext, "byteStride", what)?;
        let count = uint(ext, "count", what)?;
        let mode = match ext["mode"].as_str() {
            Some("ATTRIBUTES") => Mode::Attributes,
            Some("TRIANGLES") => Mode::Triangles,
            Some("INDICES") => Mode::Indices,
            _ => bail!("{what}.mode must be ATTRIBUTES, TRIANGLES or INDICES (got {})", ext["mode"]),
        };
        let filter = match ext["filter"].as_str() {
            None | Some("NONE") => Filter::None,
            Some("OCTAHEDRAL") => Filter::Octahedral,
            Some("QUATERNION") => Filter::Quaternion,
            Some("EXPONENTIAL") => Filter::Exponential,
            Some("COLOR") => Filter::Color,
            Some(f) => bail!("{what}.filter '{f}' is not NONE, OCTAHEDRAL, QUATERNION, EXPONENTIAL or COLOR"),
        };
        let ok_stride = match mode {
            Mode::Attributes => (4..=256).contains(&stride) && stride % 4 == 0,
            Mode::Triangles | Mode::Indices => stride == 2 || stride == 4,
        };
        if !ok_stride {
            bail!(
                "{what}.byteStride {stride} is not allowed for mode {mode:?} (attributes: a multiple of 4 up to 256; indices: 2 or 4)"
            );
        }
        if count == 0 {
            bail!("{what}.count is 0");
        }
        if mode == Mode::Triangles && count % 3 != 0 {
            bail!("{what}: mode TRIANGLES with count {count}, not a multiple of 3");
        }
        let filter_ok = match filter {
            Filter::None => true,
            _ if mode != Mode::Attributes => false,
            Filter::Octahedral | Filter::Color => stride == 4 || stride == 8,
            Filter::Quaternion => stride == 8,
            Filter::Exponential => stride % 4 == 0,
        };
        if !filter_ok {
            bail!("{what}: filter {filter:?} does not apply to mode {mode:?} with byteStride {stride}");
        }
        let decoded = u128::from(count) * u128::from(stride);
        if decoded > MAX_RATIO * u128::from(length) + SLACK {
            bail!(
                "{what}: {count} × {stride} bytes cannot come from {length} compressed bytes (more than {MAX_RATIO}:1)"
            );
        }
        Ok(Compressed { buffer, offset, length, stride: stride as usize, count: count as usize, mode, filter })
    }

    pub fn decoded_len(&self) -> u128 {
        self.count as u128 * self.stride as u128
    }

    /// The decoded bytes of the view (`source` holds exactly `length` compressed bytes).
    pub fn decode(&self, source: &[u8], what: &str) -> Result<Vec<u8>> {
        use meshopt::ffi;
        let len = self.count * self.stride;
        // u32 storage: the filters read the output as 16- and 32-bit integers.
        let mut out = vec![0u32; len.div_ceil(4)];
        let dst = out.as_mut_ptr().cast::<std::ffi::c_void>();
        // SAFETY: `out` holds at least count × stride bytes, the size the decoders write; `source` is a
        // live slice of `source.len()` bytes; the size arguments meet the decoders' asserts
        // (checked in `parse`), and the decoders bound their reads by `source.len()`.
        let code = unsafe {
            match self.mode {
                Mode::Attributes => {
                    ffi::meshopt_decodeVertexBuffer(dst, self.count, self.stride, source.as_ptr(), source.len())
                }
                Mode::Triangles => {
                    ffi::meshopt_decodeIndexBuffer(dst, self.count, self.stride, source.as_ptr(), source.len())
                }
                Mode::Indices => {
                    ffi::meshopt_decodeIndexSequence(dst, self.count, self.stride, source.as_ptr(), source.len())
                }
            }
        };
        if code != 0 {
            bail!("{what}: the compressed data does not decode (meshoptimizer error {code})");
        }
        // SAFETY: `out` holds count elements of `stride` bytes, a stride the filter accepts.
        unsafe {
            match self.filter {
                Filter::None => {}
                Filter::Octahedral => ffi::meshopt_decodeFilterOct(dst, self.count, self.stride),
                Filter::Quaternion => ffi::meshopt_decodeFilterQuat(dst, self.count, self.stride),
                Filter::Exponential => ffi::meshopt_decodeFilterExp(dst, self.count, self.stride),
                Filter::Color => ffi::meshopt_decodeFilterColor(dst, self.count, self.stride),
            }
        }
        let mut bytes: Vec<u8> = bytemuck::cast_slice(&out).to_vec();
        bytes.truncate(len);
        Ok(bytes)
    }
}
