//! The binary side of a glTF file: buffers (GLB BIN chunk, `data:` URIs, external files) and
//! buffer views (plain or meshopt-compressed); accessors over them are read in `accessors.rs`.
//! Every offset, length and count is checked in 128-bit arithmetic against the bytes actually
//! present *before* anything is allocated or read, so a malformed file is an error naming the
//! element, never a panic or a huge allocation.

use super::uri::{decode_data_uri, read_external, resolve_uri};
use anyhow::{anyhow, bail, Result};
use gltf::json::Root;
use std::borrow::Cow;
use std::path::{Path, PathBuf};

/// Buffers, resolved on first use and then kept; buffer views compressed with
/// `EXT_meshopt_compression` are decoded on first use and kept too.
pub(super) struct Buffers<'a> {
    pub(super) root: &'a Root,
    /// The same document as plain JSON, for extensions the `gltf` crate does not model.
    raw: &'a serde_json::Value,
    base_dir: PathBuf,
    glb_bin: Option<&'a [u8]>,
    cache: Vec<Option<Cow<'a, [u8]>>>,
    decoded: Vec<Option<Vec<u8>>>,
}

impl<'a> Buffers<'a> {
    pub fn new(root: &'a Root, raw: &'a serde_json::Value, base_dir: &Path, glb_bin: Option<&'a [u8]>) -> Self {
        Buffers {
            root,
            raw,
            base_dir: base_dir.to_path_buf(),
            glb_bin,
            cache: vec![None; root.buffers.len()],
            decoded: vec![None; root.buffer_views.len()],
        }
    }

    fn buffer(&mut self, b: usize) -> Result<&[u8]> {
        let Some(buffer) = self.root.buffers.get(b) else {
            bail!("buffers[{b}] out of range: the file has {} buffers", self.root.buffers.len());
        };
        if self.cache[b].is_none() {
            let (data, what): (Cow<'a, [u8]>, String) = match buffer.uri.as_deref() {
                None => match self.glb_bin {
                    Some(bin) if b == 0 => (Cow::Borrowed(bin), "the GLB BIN chunk".into()),
                    _ if self.raw["buffers"][b]["extensions"]["EXT_meshopt_compression"]["fallback"] == true => {
                        bail!("buffers[{b}]: a fallback buffer of EXT_meshopt_compression (no data): only its compressed views can be read")
                    }
                    Some(_) => bail!("buffers[{b}]: no uri (only buffers[0] may refer to the GLB BIN chunk)"),
                    None => bail!("buffers[{b}]: no uri and no GLB BIN chunk to refer to"),
                },
                Some(uri) if uri.starts_with("data:") => {
                    let data = decode_data_uri(uri).map_err(|e| anyhow!("buffers[{b}]: {e}"))?;
                    (Cow::Owned(data), "its data URI".into())
                }
                Some(uri) => {
                    let path = resolve_uri(&self.base_dir, uri).map_err(|e| anyhow!("buffers[{b}]: {e}"))?;
                    let data = read_external(&path, buffer.byte_length.0)
                        .map_err(|e| anyhow!("buffers[{b}]: cannot read uri '{uri}' ({}): {e}", path.display()))?;
                    (Cow::Owned(data), format!("'{uri}'"))
                }
            };
            let declared = buffer.byte_length.0;
            if (data.len() as u64) < declared {
                bail!("buffers[{b}]: byteLength is {declared} but {what} holds only {} bytes", data.len());
            }
            let data = match data {
                Cow::Borrowed(d) => Cow::Borrowed(&d[..declared as usize]),
                Cow::Owned(mut d) => {
                    d.truncate(declared as usize);
                    Cow::Owned(d)
                }
            };
            self.cache[b] = Some(data);
        }
        Ok(self.cache[b].as_deref().unwrap_or_default())
    }

    /// `length` bytes at `offset` of buffers[b], checked.
    fn range(&mut self, b: usize, offset: u64, length: u64, what: &str) -> Result<&[u8]> {
        let data = self.buffer(b).map_err(|e| anyhow!("{what}: {e}"))?;
        let end = u128::from(offset) + u128::from(length);
        if end > data.len() as u128 {
            bail!(
                "{what}: byteOffset {offset} + byteLength {length} = {end} lies past the end of buffers[{b}] ({} bytes)",
                data.len()
            );
        }
        Ok(&data[offset as usize..end as usize])
    }

    /// The bytes of a buffer view (decoded, when it is meshopt-compressed), and its byte stride
    /// if it declares one.
    pub(super) fn view(&mut self, v: usize) -> Result<(&[u8], Option<usize>)> {
        let root = self.root;
        let Some(view) = root.buffer_views.get(v) else {
            bail!("bufferViews[{v}] out of range: the file has {} buffer views", root.buffer_views.len());
        };
        let stride = view.byte_stride.map(|s| s.0);
        if let Some(s) = stride {
            if !(4..=252).contains(&s) || !s.is_multiple_of(4) {
                bail!("bufferViews[{v}]: byteStride {s} is not a multiple of 4 in [4, 252]");
            }
        }
        let raw = self.raw;
        let ext = &raw["bufferViews"][v]["extensions"];
        let meshopt = match (&ext["EXT_meshopt_compression"], &ext["KHR_meshopt_compression"]) {
            (e, _) if e.is_object() => Some(e),
            (_, e) if e.is_object() => Some(e),
            _ => None,
        };
        if let Some(ext) = meshopt {
            if self.decoded[v].is_none() {
                let what = format!("bufferViews[{v}].extensions (meshopt)");
                let m = super::meshopt::Compressed::parse(ext, &what)?;
                let decoded_len = m.decoded_len();
                if decoded_len != u128::from(view.byte_length.0) {
                    bail!(
                        "{what}: count {} × byteStride {} = {decoded_len} bytes, but the view's byteLength is {}",
                        m.count,
                        m.stride,
                        view.byte_length.0
                    );
                }
                let source = self.range(m.buffer, m.offset, m.length, &what)?;
                let bytes = m.decode(source, &what)?;
                self.decoded[v] = Some(bytes);
            }
            return Ok((self.decoded[v].as_deref().unwrap_or_default(), stride));
        }
        let b = view.buffer.value();
        let offset = view.byte_offset.map_or(0, |o| o.0);
        let data = self.range(b, offset, view.byte_length.0, &format!("bufferViews[{v}]"))?;
        Ok((data, stride))
    }

    /// The encoded bytes of `images[i]`: from its bufferView, its data URI or the file its uri
    /// names (at most 256 MiB).
    pub fn image_bytes(&mut self, i: usize) -> Result<Vec<u8>> {
        let root = self.root;
        let Some(image) = root.images.get(i) else {
            bail!("images[{i}] out of range: the file has {} images", root.images.len());
        };
        match (&image.buffer_view, image.uri.as_deref()) {
            (Some(v), _) => Ok(self.view(v.value()).map_err(|e| anyhow!("images[{i}]: {e}"))?.0.to_vec()),
            (None, Some(uri)) if uri.starts_with("data:") => {
                decode_data_uri(uri).map_err(|e| anyhow!("images[{i}]: {e}"))
            }
            (None, Some(uri)) => {
                let path = resolve_uri(&self.base_dir, uri).map_err(|e| anyhow!("images[{i}]: {e}"))?;
                read_external(&path, 256 << 20)
                    .map_err(|e| anyhow!("images[{i}]: cannot read uri '{uri}' ({}): {e}", path.display()))
            }
            (None, None) => bail!("images[{i}]: neither a bufferView nor a uri"),
        }
    }
}
