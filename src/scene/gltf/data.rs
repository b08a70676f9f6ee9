//! The binary side of a glTF file: the GLB container, buffers (GLB BIN chunk, `data:` URIs,
//! external files), buffer views and accessors. Every offset, length and count is checked in
//! 128-bit arithmetic against the bytes actually present *before* anything is allocated or
//! read, so a malformed file is an error naming the element, never a panic or a huge allocation.

use anyhow::{anyhow, bail, Result};
use glam::Vec3;
use gltf::json::accessor::{ComponentType, Type};
use gltf::json::validation::Checked;
use gltf::json::Root;
use std::borrow::Cow;
use std::path::{Path, PathBuf};

const GLB_MAGIC: &[u8; 4] = b"glTF";
const CHUNK_JSON: u32 = 0x4E4F_534A; // "JSON"
const CHUNK_BIN: u32 = 0x004E_4942; // "BIN\0"

/// The JSON text and the optional BIN chunk of a file (plain `.gltf`: JSON only).
pub(super) struct Container<'a> {
    pub json: &'a [u8],
    pub bin: Option<&'a [u8]>,
}

/// Splits a `.gltf` or `.glb` file. `expect_glb` (the file is named `.glb`) makes a missing GLB
/// magic an error; otherwise the magic decides.
pub(super) fn split_container(bytes: &[u8], expect_glb: bool) -> Result<Container<'_>> {
    if !bytes.starts_with(GLB_MAGIC) {
        if expect_glb {
            let head: Vec<u8> = bytes.iter().take(4).copied().collect();
            bail!("not a binary glTF: the file starts with {:?} instead of the GLB magic \"glTF\"", Bytes(&head));
        }
        return Ok(Container { json: bytes, bin: None });
    }
    let u32_at = |at: usize| -> Option<u32> {
        let b = bytes.get(at..at.checked_add(4)?)?;
        Some(u32::from_le_bytes([b[0], b[1], b[2], b[3]]))
    };
    let (Some(version), Some(length)) = (u32_at(4), u32_at(8)) else {
        bail!("GLB header truncated: the file has {} bytes, the header needs 12", bytes.len());
    };
    if version != 2 {
        bail!("GLB header: container version {version} is not supported (only 2)");
    }
    let length = length as usize;
    if length < 12 {
        bail!("GLB header: declared length {length} is shorter than the 12-byte header");
    }
    if length > bytes.len() {
        bail!("GLB header declares {length} bytes but the file has {} (truncated?)", bytes.len());
    }
    let data = &bytes[..length];
    let mut at = 12usize;
    let mut json = None;
    let mut bin = None;
    let mut chunk = 0usize;
    while at < length {
        let (Some(len), Some(ty)) = (u32_at(at), u32_at(at + 4)) else {
            bail!("GLB chunk {chunk}: header truncated at byte {at} of {length}");
        };
        let start = at + 8;
        let end = start as u128 + len as u128;
        if end > length as u128 {
            bail!(
                "GLB chunk {chunk} ({}): declares {len} bytes but only {} remain in the file",
                chunk_name(ty),
                length.saturating_sub(start)
            );
        }
        let end = end as usize;
        match (chunk, ty) {
            (0, CHUNK_JSON) => json = Some(&data[start..end]),
            (0, _) => bail!("GLB chunk 0 is {} but must be JSON", chunk_name(ty)),
            (1, CHUNK_BIN) => bin = Some(&data[start..end]),
            (_, CHUNK_JSON) => bail!("GLB chunk {chunk}: a second JSON chunk"),
            (_, CHUNK_BIN) => bail!("GLB chunk {chunk}: a BIN chunk may only follow the JSON chunk"),
            _ => {} // unknown chunk types are skipped, as the spec asks
        }
        // Chunks are 4-byte aligned; tolerate a missing final pad.
        at = end.div_ceil(4) * 4;
        chunk += 1;
    }
    let json = json.ok_or_else(|| anyhow!("GLB has no JSON chunk"))?;
    Ok(Container { json, bin })
}

fn chunk_name(ty: u32) -> String {
    match ty {
        CHUNK_JSON => "JSON".into(),
        CHUNK_BIN => "BIN".into(),
        _ => format!("unknown type 0x{ty:08x}"),
    }
}

struct Bytes<'a>(&'a [u8]);

impl std::fmt::Debug for Bytes<'_> {
    fn fmt(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
        write!(f, "\"{}\"", self.0.iter().map(|&b| std::ascii::escape_default(b).to_string()).collect::<String>())
    }
}

/// Buffers, resolved on first use and then kept; buffer views compressed with
/// `EXT_meshopt_compression` are decoded on first use and kept too.
pub(super) struct Buffers<'a> {
    root: &'a Root,
    /// The same document as plain JSON, for extensions the `gltf` crate does not model.
    raw: &'a serde_json::Value,
    base_dir: PathBuf,
    glb_bin: Option<&'a [u8]>,
    cache: Vec<Option<Cow<'a, [u8]>>>,
    decoded: Vec<Option<Vec<u8>>>,
}

/// An accessor's elements, tightly packed (sparse substitution and zero-fill applied).
pub(super) struct Elements {
    pub bytes: Vec<u8>,
    pub count: usize,
    pub ty: Type,
    pub component: ComponentType,
    pub normalized: bool,
}

/// Most elements of an accessor that has no bufferView (zero-filled, usually sparse): such an
/// accessor has no bytes to check its count against.
pub(super) const MAX_ZERO_FILLED: u64 = 1 << 24;

impl Elements {
    fn component(&self, i: usize) -> f32 {
        let b = &self.bytes;
        let size = component_size(self.component);
        let at = i * size;
        let n = self.normalized;
        match self.component {
            ComponentType::F32 => f32::from_le_bytes([b[at], b[at + 1], b[at + 2], b[at + 3]]),
            ComponentType::I8 => {
                let v = f32::from(b[at] as i8);
                if n {
                    (v / 127.0).max(-1.0)
                } else {
                    v
                }
            }
            ComponentType::U8 => {
                let v = f32::from(b[at]);
                if n {
                    v / 255.0
                } else {
                    v
                }
            }
            ComponentType::I16 => {
                let v = f32::from(i16::from_le_bytes([b[at], b[at + 1]]));
                if n {
                    (v / 32767.0).max(-1.0)
                } else {
                    v
                }
            }
            ComponentType::U16 => {
                let v = f32::from(u16::from_le_bytes([b[at], b[at + 1]]));
                if n {
                    v / 65535.0
                } else {
                    v
                }
            }
            ComponentType::U32 => {
                let v = u32::from_le_bytes([b[at], b[at + 1], b[at + 2], b[at + 3]]) as f32;
                if n {
                    v / 4_294_967_295.0
                } else {
                    v
                }
            }
        }
    }

    /// Element `i` as N floats (integers normalized where the accessor says so).
    pub fn floats<const N: usize>(&self) -> Vec<[f32; N]> {
        let per = type_len(self.ty);
        (0..self.count)
            .map(|e| std::array::from_fn(|k| if k < per { self.component(e * per + k) } else { 1.0 }))
            .collect()
    }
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
    fn view(&mut self, v: usize) -> Result<(&[u8], Option<usize>)> {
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

    /// Accessor `a` (for `what`) of one of the types `types` and component types `components`,
    /// tightly packed: strided views gathered, a missing bufferView zero-filled, sparse values
    /// substituted. Every offset and count is checked before anything is allocated.
    pub fn elements(&mut self, a: usize, what: &str, types: &[Type], components: &[ComponentType]) -> Result<Elements> {
        let root = self.root;
        let Some(acc) = root.accessors.get(a) else {
            bail!("{what}: accessor {a} out of range: the file has {} accessors", root.accessors.len());
        };
        let here = || format!("{what} (accessors[{a}])");
        let component = match acc.component_type {
            Checked::Valid(c) if components.contains(&c.0) => c.0,
            Checked::Valid(c) => bail!(
                "{}: componentType {} is not supported here (supported: {})",
                here(),
                component_name(c.0),
                components.iter().map(|&c| component_name(c)).collect::<Vec<_>>().join(", ")
            ),
            Checked::Invalid => bail!("{}: componentType is not a glTF component type", here()),
        };
        let ty = match acc.type_ {
            Checked::Valid(t) if types.contains(&t) => t,
            Checked::Valid(t) => bail!(
                "{}: type {} where {} is needed",
                here(),
                type_name(t),
                types.iter().map(|&t| type_name(t)).collect::<Vec<_>>().join(" or ")
            ),
            Checked::Invalid => bail!("{}: type is not a glTF accessor type", here()),
        };
        let count = acc.count.0;
        if count == 0 {
            bail!("{}: count is 0 (empty geometry)", here());
        }
        let elem = component_size(component) * type_len(ty);
        let mut bytes = match acc.buffer_view {
            Some(view_index) => {
                let v = view_index.value();
                let offset = acc.byte_offset.map_or(0, |o| o.0);
                let (data, stride) = self.view(v).map_err(|e| anyhow!("{}: {e}", here()))?;
                let stride = stride.unwrap_or(elem);
                if stride < elem {
                    bail!("{}: bufferViews[{v}] byteStride {stride} is smaller than the {elem}-byte element", here());
                }
                // Checked before anything is allocated: a huge declared count is an error here.
                let need = u128::from(offset) + u128::from(count - 1) * stride as u128 + elem as u128;
                if need > data.len() as u128 {
                    bail!(
                        "{}: count {count} × stride {stride} from byteOffset {offset} needs {need} bytes but bufferViews[{v}] has {}",
                        here(),
                        data.len()
                    );
                }
                let data = &data[offset as usize..need as usize];
                if stride == elem {
                    data.to_vec()
                } else {
                    let mut packed = Vec::with_capacity(count as usize * elem);
                    for i in 0..count as usize {
                        packed.extend_from_slice(&data[i * stride..i * stride + elem]);
                    }
                    packed
                }
            }
            None => {
                if count > MAX_ZERO_FILLED {
                    bail!(
                        "{}: count {count} without a bufferView (zero-filled): at most {MAX_ZERO_FILLED} elements",
                        here()
                    );
                }
                vec![0u8; count as usize * elem]
            }
        };
        if let Some(sparse) = &acc.sparse {
            self.substitute(&mut bytes, sparse, count, elem, &here())?;
        }
        Ok(Elements { bytes, count: count as usize, ty, component, normalized: acc.normalized })
    }

    /// Writes a sparse accessor's values over its base elements.
    fn substitute(
        &mut self,
        bytes: &mut [u8],
        sparse: &gltf::json::accessor::sparse::Sparse,
        count: u64,
        elem: usize,
        here: &str,
    ) -> Result<()> {
        use gltf::json::accessor::IndexComponentType;
        let n = sparse.count.0;
        if n == 0 || n > count {
            bail!("{here}: sparse.count {n} must be in [1, count {count}]");
        }
        let index_size = match sparse.indices.component_type {
            Checked::Valid(IndexComponentType(ComponentType::U8)) => 1usize,
            Checked::Valid(IndexComponentType(ComponentType::U16)) => 2,
            Checked::Valid(IndexComponentType(ComponentType::U32)) => 4,
            _ => bail!("{here}: sparse.indices.componentType must be UNSIGNED_BYTE, UNSIGNED_SHORT or UNSIGNED_INT"),
        };
        let read = |this: &mut Self, view: usize, offset: u64, len: u128, what: &str| -> Result<Vec<u8>> {
            let (data, _) = this.view(view).map_err(|e| anyhow!("{here}: {what}: {e}"))?;
            let end = u128::from(offset) + len;
            if end > data.len() as u128 {
                bail!(
                    "{here}: {what}: {n} entries from byteOffset {offset} need {end} bytes but bufferViews[{view}] has {}",
                    data.len()
                );
            }
            Ok(data[offset as usize..end as usize].to_vec())
        };
        let idx = read(
            self,
            sparse.indices.buffer_view.value(),
            sparse.indices.byte_offset.0,
            u128::from(n) * index_size as u128,
            "sparse.indices",
        )?;
        let values = read(
            self,
            sparse.values.buffer_view.value(),
            sparse.values.byte_offset.0,
            u128::from(n) * elem as u128,
            "sparse.values",
        )?;
        let mut last: Option<u64> = None;
        for k in 0..n as usize {
            let at = k * index_size;
            let i = match index_size {
                1 => u64::from(idx[at]),
                2 => u64::from(u16::from_le_bytes([idx[at], idx[at + 1]])),
                _ => u64::from(u32::from_le_bytes([idx[at], idx[at + 1], idx[at + 2], idx[at + 3]])),
            };
            if i >= count {
                bail!("{here}: sparse index {i} (entry {k}) out of range for count {count}");
            }
            if last.is_some_and(|l| i <= l) {
                bail!("{here}: sparse indices must strictly increase (entry {k}: {i})");
            }
            last = Some(i);
            let i = i as usize;
            bytes[i * elem..(i + 1) * elem].copy_from_slice(&values[k * elem..(k + 1) * elem]);
        }
        Ok(())
    }

    /// A float accessor of type `ty`, or (KHR_mesh_quantization) of integers read as glTF says:
    /// normalized ones scaled to [0, 1] or [−1, 1], others converted as they are.
    pub fn read_floats<const N: usize>(&mut self, a: usize, what: &str, types: &[Type]) -> Result<Vec<[f32; N]>> {
        Ok(self.elements(a, what, types, ALL_COMPONENTS)?.floats::<N>())
    }

    /// A VEC3 accessor (positions, normals; float or quantized).
    pub fn read_vec3(&mut self, a: usize, what: &str) -> Result<Vec<Vec3>> {
        Ok(self.read_floats::<3>(a, what, &[Type::Vec3])?.into_iter().map(Vec3::from_array).collect())
    }

    /// A VEC2 accessor (texture coordinates; float or quantized).
    pub fn read_vec2(&mut self, a: usize, what: &str) -> Result<Vec<glam::Vec2>> {
        Ok(self.read_floats::<2>(a, what, &[Type::Vec2])?.into_iter().map(glam::Vec2::from_array).collect())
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

    /// A SCALAR accessor of unsigned integers (indices).
    pub fn read_indices(&mut self, a: usize, what: &str) -> Result<Vec<u32>> {
        let e =
            self.elements(a, what, &[Type::Scalar], &[ComponentType::U8, ComponentType::U16, ComponentType::U32])?;
        let b = &e.bytes;
        Ok(match e.component {
            ComponentType::U8 => b.iter().map(|&v| u32::from(v)).collect(),
            ComponentType::U16 => b.chunks_exact(2).map(|c| u32::from(u16::from_le_bytes([c[0], c[1]]))).collect(),
            _ => b.chunks_exact(4).map(|c| u32::from_le_bytes([c[0], c[1], c[2], c[3]])).collect(),
        })
    }
}

/// Every component type (KHR_mesh_quantization allows integers for most attributes).
pub(super) const ALL_COMPONENTS: &[ComponentType] = &[
    ComponentType::F32,
    ComponentType::I8,
    ComponentType::U8,
    ComponentType::I16,
    ComponentType::U16,
    ComponentType::U32,
];

pub(super) fn component_name(c: ComponentType) -> &'static str {
    match c {
        ComponentType::I8 => "BYTE",
        ComponentType::U8 => "UNSIGNED_BYTE",
        ComponentType::I16 => "SHORT",
        ComponentType::U16 => "UNSIGNED_SHORT",
        ComponentType::U32 => "UNSIGNED_INT",
        ComponentType::F32 => "FLOAT",
    }
}

fn type_name(t: Type) -> &'static str {
    match t {
        Type::Scalar => "SCALAR",
        Type::Vec2 => "VEC2",
        Type::Vec3 => "VEC3",
        Type::Vec4 => "VEC4",
        Type::Mat2 => "MAT2",
        Type::Mat3 => "MAT3",
        Type::Mat4 => "MAT4",
    }
}

pub(super) fn component_size(c: ComponentType) -> usize {
    match c {
        ComponentType::I8 | ComponentType::U8 => 1,
        ComponentType::I16 | ComponentType::U16 => 2,
        ComponentType::U32 | ComponentType::F32 => 4,
    }
}

fn type_len(t: Type) -> usize {
    match t {
        Type::Scalar => 1,
        Type::Vec2 => 2,
        Type::Vec3 => 3,
        Type::Vec4 | Type::Mat2 => 4,
        Type::Mat3 => 9,
        Type::Mat4 => 16,
    }
}

/// An external buffer's first `limit` bytes (its byteLength; the caller reports a shorter file).
/// Only regular files: a device or a FIFO (`/dev/zero`, `/dev/stdin`) would never end or never
/// start, and reading a whole file much longer than the buffer would waste memory.
fn read_external(path: &Path, limit: u64) -> std::io::Result<Vec<u8>> {
    use std::io::Read;
    let meta = std::fs::metadata(path)?;
    if !meta.is_file() {
        return Err(std::io::Error::new(std::io::ErrorKind::InvalidInput, "not a regular file"));
    }
    let mut data = Vec::with_capacity(meta.len().min(limit) as usize);
    std::fs::File::open(path)?.take(limit).read_to_end(&mut data)?;
    Ok(data)
}

/// A buffer `uri` that is not a data URI: a relative path (percent-encoded) beside the file.
fn resolve_uri(base_dir: &Path, uri: &str) -> Result<PathBuf> {
    let scheme_end = uri.find(':');
    let first_sep = uri.find(['/', '\\', '?', '#']);
    if let Some(colon) = scheme_end {
        let is_scheme = colon > 1 // "C:" is a drive letter, not a scheme
            && first_sep.is_none_or(|s| colon < s)
            && uri[..colon].chars().all(|c| c.is_ascii_alphanumeric() || "+-.".contains(c));
        if is_scheme {
            bail!("uri '{uri}' is not supported: only relative file paths and base64 data: URIs");
        }
    }
    let decoded = percent_decode(uri).ok_or_else(|| anyhow!("uri '{uri}' has a malformed percent-escape"))?;
    Ok(base_dir.join(decoded))
}

fn percent_decode(s: &str) -> Option<String> {
    let b = s.as_bytes();
    let mut out = Vec::with_capacity(b.len());
    let mut i = 0;
    while i < b.len() {
        if b[i] == b'%' {
            let hex = std::str::from_utf8(b.get(i + 1..i + 3)?).ok()?;
            out.push(u8::from_str_radix(hex, 16).ok()?);
            i += 3;
        } else {
            out.push(b[i]);
            i += 1;
        }
    }
    String::from_utf8(out).ok()
}

fn decode_data_uri(uri: &str) -> Result<Vec<u8>> {
    let rest = &uri["data:".len()..];
    let Some(comma) = rest.find(',') else {
        bail!("data URI has no ',' separating its header from its data");
    };
    if !rest[..comma].ends_with(";base64") {
        bail!("data URI '{}' is not base64-encoded", &rest[..comma]);
    }
    super::base64::decode(&rest[comma + 1..]).map_err(|e| anyhow!("data URI: {e}"))
}
