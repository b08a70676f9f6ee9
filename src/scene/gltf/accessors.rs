//! Accessors: a bufferView's bytes read as typed elements, tightly packed (strided views
//! gathered, a missing bufferView zero-filled, sparse values substituted), then as floats
//! (integers normalized where `KHR_mesh_quantization` says so) or as indices. Every offset and
//! count is checked in 128-bit arithmetic before anything is allocated.

use super::data::Buffers;
use anyhow::{anyhow, bail, Result};
use glam::Vec3;
use gltf::json::accessor::{ComponentType, Type};
use gltf::json::validation::Checked;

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

impl Buffers<'_> {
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
