//! The descriptor bindings of a compute shader, read out of its SPIR-V: the GLSL source is the
//! one place a binding is declared. Each binding is named after its GLSL variable, or after its
//! block when the block has no instance name (`buffer List { uint list[]; }` is "List"), and the
//! host binds resources by these names (`Gpu::create_descriptor_set`).

use anyhow::{bail, Result};
use ash::vk;
use std::collections::HashMap;

/// One descriptor binding of set 0.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct ReflectedBinding {
    pub name: String,
    pub binding: u32,
    pub kind: vk::DescriptorType,
    /// Array elements (1 for a plain binding).
    pub count: u32,
}

const OP_NAME: u32 = 5;
const OP_CAPABILITY: u32 = 17;
const OP_EXECUTION_MODE: u32 = 16;
const EXECUTION_MODE_LOCAL_SIZE: u32 = 17;
const OP_TYPE_BOOL: u32 = 20;
const OP_TYPE_INT: u32 = 21;
const OP_TYPE_FLOAT: u32 = 22;
const OP_TYPE_VECTOR: u32 = 23;
const OP_TYPE_MATRIX: u32 = 24;
const OP_TYPE_IMAGE: u32 = 25;
const OP_TYPE_SAMPLED_IMAGE: u32 = 27;
const OP_TYPE_ARRAY: u32 = 28;
const OP_TYPE_STRUCT: u32 = 30;
const OP_TYPE_POINTER: u32 = 32;
const OP_CONSTANT: u32 = 43;
const OP_VARIABLE: u32 = 59;
const OP_DECORATE: u32 = 71;
const OP_TYPE_ACCELERATION_STRUCTURE: u32 = 5341;
const DECORATION_BLOCK: u32 = 2;
const DECORATION_BUFFER_BLOCK: u32 = 3;
const DECORATION_BINDING: u32 = 33;
const DECORATION_DESCRIPTOR_SET: u32 = 34;
const STORAGE_UNIFORM_CONSTANT: u32 = 0;
const STORAGE_UNIFORM: u32 = 2;
const STORAGE_WORKGROUP: u32 = 4;
const STORAGE_PUSH_CONSTANT: u32 = 9;
const STORAGE_STORAGE_BUFFER: u32 = 12;

fn read_string(words: &[u32]) -> String {
    let bytes: Vec<u8> = words.iter().flat_map(|w| w.to_le_bytes()).collect();
    let end = bytes.iter().position(|&b| b == 0).unwrap_or(bytes.len());
    String::from_utf8_lossy(&bytes[..end]).into_owned()
}

#[derive(Default)]
struct Module {
    names: HashMap<u32, String>,
    /// id → (decoration → first operand)
    decorations: HashMap<u32, HashMap<u32, u32>>,
    /// pointer type id → (storage class, pointee)
    pointers: HashMap<u32, (u32, u32)>,
    /// image type id → `sampled` operand (1 sampled, 2 storage)
    images: HashMap<u32, u32>,
    sampled_images: Vec<u32>,
    /// struct type id → member type ids
    structs: HashMap<u32, Vec<u32>>,
    /// scalar type id → bytes (a bool taken as 4, as shared memory holds it)
    scalars: HashMap<u32, u32>,
    /// vector or matrix type id → (component or column type, count)
    vectors: HashMap<u32, (u32, u32)>,
    accels: Vec<u32>,
    /// array type id → (element, length constant id)
    arrays: HashMap<u32, (u32, u32)>,
    constants: HashMap<u32, u32>,
    /// (pointer type, variable id, storage class)
    variables: Vec<(u32, u32, u32)>,
    /// The entry point's workgroup size (OpExecutionMode LocalSize).
    local_size: Option<[u32; 3]>,
    /// The module's OpCapability operands.
    capabilities: Vec<u32>,
}

fn parse(spirv: &[u8]) -> Result<Module> {
    if spirv.len() < 20 || !spirv.len().is_multiple_of(4) {
        bail!("not a SPIR-V module ({} bytes)", spirv.len());
    }
    let words: Vec<u32> = bytemuck::pod_collect_to_vec(spirv);
    if words[0] != 0x0723_0203 {
        bail!("not a SPIR-V module (magic {:#x})", words[0]);
    }
    let mut m = Module::default();
    let mut i = 5;
    while i < words.len() {
        let count = (words[i] >> 16) as usize;
        let op = words[i] & 0xffff;
        if count == 0 || i + count > words.len() {
            bail!("malformed SPIR-V instruction at word {i}");
        }
        let ins = &words[i..i + count];
        match op {
            OP_NAME if count >= 3 => {
                m.names.insert(ins[1], read_string(&ins[2..]));
            }
            OP_DECORATE if count >= 3 => {
                m.decorations.entry(ins[1]).or_default().insert(ins[2], ins.get(3).copied().unwrap_or(0));
            }
            OP_TYPE_POINTER if count >= 4 => {
                m.pointers.insert(ins[1], (ins[2], ins[3]));
            }
            OP_TYPE_IMAGE if count >= 8 => {
                m.images.insert(ins[1], ins[7]);
            }
            OP_TYPE_SAMPLED_IMAGE => m.sampled_images.push(ins[1]),
            OP_TYPE_STRUCT => {
                m.structs.insert(ins[1], ins[2..].to_vec());
            }
            OP_TYPE_BOOL => {
                m.scalars.insert(ins[1], 4);
            }
            OP_TYPE_INT | OP_TYPE_FLOAT if count >= 3 => {
                m.scalars.insert(ins[1], ins[2].div_ceil(8));
            }
            OP_TYPE_VECTOR | OP_TYPE_MATRIX if count >= 4 => {
                m.vectors.insert(ins[1], (ins[2], ins[3]));
            }
            OP_TYPE_ACCELERATION_STRUCTURE => m.accels.push(ins[1]),
            OP_TYPE_ARRAY if count >= 4 => {
                m.arrays.insert(ins[1], (ins[2], ins[3]));
            }
            OP_CONSTANT if count >= 4 => {
                m.constants.insert(ins[2], ins[3]);
            }
            OP_VARIABLE if count >= 4 => m.variables.push((ins[1], ins[2], ins[3])),
            OP_CAPABILITY if count >= 2 => m.capabilities.push(ins[1]),
            OP_EXECUTION_MODE if count >= 6 && ins[2] == EXECUTION_MODE_LOCAL_SIZE => {
                m.local_size = Some([ins[3], ins[4], ins[5]]);
            }
            _ => {}
        }
        i += count;
    }
    Ok(m)
}

impl Module {
    fn decoration(&self, id: u32, d: u32) -> Option<u32> {
        self.decorations.get(&id).and_then(|ds| ds.get(&d)).copied()
    }

    /// The descriptor type and element count of a variable of pointer type `ptr`.
    fn kind(&self, ptr: u32) -> Option<(vk::DescriptorType, u32, u32)> {
        let &(class, mut ty) = self.pointers.get(&ptr)?;
        let mut count = 1;
        if let Some(&(element, length)) = self.arrays.get(&ty) {
            count = *self.constants.get(&length)?;
            ty = element;
        }
        let kind = if class == STORAGE_STORAGE_BUFFER {
            vk::DescriptorType::STORAGE_BUFFER
        } else if class == STORAGE_UNIFORM && self.structs.contains_key(&ty) {
            if self.decoration(ty, DECORATION_BUFFER_BLOCK).is_some() {
                vk::DescriptorType::STORAGE_BUFFER
            } else if self.decoration(ty, DECORATION_BLOCK).is_some() {
                vk::DescriptorType::UNIFORM_BUFFER
            } else {
                return None;
            }
        } else if class == STORAGE_UNIFORM_CONSTANT {
            if self.sampled_images.contains(&ty) {
                vk::DescriptorType::COMBINED_IMAGE_SAMPLER
            } else if self.accels.contains(&ty) {
                vk::DescriptorType::ACCELERATION_STRUCTURE_KHR
            } else {
                match self.images.get(&ty) {
                    Some(2) => vk::DescriptorType::STORAGE_IMAGE,
                    Some(_) => vk::DescriptorType::SAMPLED_IMAGE,
                    None => return None,
                }
            }
        } else {
            return None;
        };
        Some((kind, count, ty))
    }

    /// A type's (size, alignment) in bytes as std430 lays it out: a vec3 takes 12 bytes at a
    /// 16-byte alignment, a matrix is an array of its columns, an array's stride is its element
    /// rounded up to its alignment. None for a type it cannot size (an array whose length is a
    /// specialisation constant, an opaque type) or a size past u32.
    fn layout(&self, ty: u32) -> Option<(u32, u32)> {
        if let Some(&bytes) = self.scalars.get(&ty) {
            return Some((bytes, bytes));
        }
        if let Some(&(part, n)) = self.vectors.get(&ty) {
            let (size, align) = self.layout(part)?;
            if self.scalars.contains_key(&part) {
                // A vector of 2 or 4 is aligned to its size, of 3 to the size of 4.
                return Some((size.checked_mul(n)?, size.checked_mul(if n == 3 { 4 } else { n })?));
            }
            return Some((size.next_multiple_of(align).checked_mul(n)?, align));
        }
        if let Some(&(element, length)) = self.arrays.get(&ty) {
            let (size, align) = self.layout(element)?;
            return Some((size.next_multiple_of(align).checked_mul(*self.constants.get(&length)?)?, align));
        }
        let members = self.structs.get(&ty)?;
        let (mut offset, mut align) = (0u32, 1u32);
        for &member in members {
            let (size, a) = self.layout(member)?;
            offset = offset.next_multiple_of(a).checked_add(size)?;
            align = align.max(a);
        }
        Some((offset.next_multiple_of(align), align))
    }
}

/// What trisample checks of one compute shader against a device, from one parse of its SPIR-V.
#[derive(Clone, Debug)]
pub struct Reflection {
    /// The workgroup size (`layout(local_size_x = …)`).
    pub local_size: [u32; 3],
    /// Set 0's bindings, as [`reflect_bindings`] gives them.
    pub bindings: Vec<ReflectedBinding>,
    /// The shared (Workgroup) variables' bytes: at the smallest std430 offsets in declaration
    /// order, bools as 32-bit, which is the bound Vulkan puts on what a driver may need for them
    /// (the specification's takes any order; orders differ only in alignment padding): what
    /// `maxComputeSharedMemorySize` is checked against.
    pub shared_memory_bytes: u32,
    /// The push-constant block's bytes, sized the same way (std430, as GLSL lays out a
    /// push-constant block without explicit offsets).
    pub push_constant_bytes: u32,
    /// The subgroup operations used, from the GroupNonUniform* capabilities (SPIR-V 61-68, in
    /// the order of `VkSubgroupFeatureFlagBits`): what the device's `supportedOperations` must
    /// hold.
    pub subgroup_operations: vk::SubgroupFeatureFlags,
}

/// Everything [`Reflection`] holds of a compute shader.
pub fn reflect(spirv: &[u8]) -> Result<Reflection> {
    let m = parse(spirv)?;
    Ok(Reflection {
        local_size: local_size_of(&m)?,
        bindings: bindings_of(&m)?,
        shared_memory_bytes: declared_bytes(&m, STORAGE_WORKGROUP)?,
        push_constant_bytes: declared_bytes(&m, STORAGE_PUSH_CONSTANT)?,
        subgroup_operations: subgroup_operations_of(&m),
    })
}

fn declared_bytes(m: &Module, storage: u32) -> Result<u32> {
    let mut total = 0;
    for &(ptr, var, class) in &m.variables {
        if class != storage {
            continue;
        }
        let pointee = m.pointers.get(&ptr).map(|&(_, ty)| ty);
        let Some((size, align)) = pointee.and_then(|ty| m.layout(ty)) else {
            let name = m.names.get(&var).cloned().unwrap_or_default();
            bail!("variable '{name}': a type trisample cannot size (an array sized by a specialisation constant, an opaque type, or over 4 GB)");
        };
        let Some(end) = u32::next_multiple_of(total, align).checked_add(size) else {
            bail!("declared variables past 4 GB");
        };
        total = end;
    }
    Ok(total)
}

fn subgroup_operations_of(m: &Module) -> vk::SubgroupFeatureFlags {
    const GROUP_NON_UNIFORM: u32 = 61;
    let ops = m.capabilities.iter().filter(|c| (GROUP_NON_UNIFORM..GROUP_NON_UNIFORM + 8).contains(*c));
    ops.fold(vk::SubgroupFeatureFlags::empty(), |ops, c| {
        ops | vk::SubgroupFeatureFlags::from_raw(1 << (c - GROUP_NON_UNIFORM))
    })
}

/// A compute shader's workgroup size, from its `layout(local_size_x = …)`.
pub fn reflect_local_size(spirv: &[u8]) -> Result<[u32; 3]> {
    local_size_of(&parse(spirv)?)
}

fn local_size_of(m: &Module) -> Result<[u32; 3]> {
    match m.local_size {
        Some(size) => Ok(size),
        None => bail!("no literal workgroup size (OpExecutionMode LocalSize) in the SPIR-V"),
    }
}

/// The set-0 bindings a compute shader declares, sorted by binding number. Bindings in other
/// sets, or of kinds trisample does not create, are errors.
pub fn reflect_bindings(spirv: &[u8]) -> Result<Vec<ReflectedBinding>> {
    bindings_of(&parse(spirv)?)
}

fn bindings_of(m: &Module) -> Result<Vec<ReflectedBinding>> {
    let mut out = Vec::new();
    for &(ptr, var, _class) in &m.variables {
        let Some(binding) = m.decoration(var, DECORATION_BINDING) else { continue };
        let set = m.decoration(var, DECORATION_DESCRIPTOR_SET).unwrap_or(0);
        let var_name = m.names.get(&var).cloned().unwrap_or_default();
        let Some((kind, count, ty)) = m.kind(ptr) else {
            bail!("binding {binding} ('{var_name}'): a descriptor type trisample does not create");
        };
        if set != 0 {
            bail!("binding {binding} ('{var_name}') is in set {set}: trisample uses set 0 only");
        }
        let name = if var_name.is_empty() { m.names.get(&ty).cloned().unwrap_or_default() } else { var_name };
        if name.is_empty() {
            bail!("binding {binding} has no name in the SPIR-V (compile with debug info)");
        }
        if out.iter().any(|b: &ReflectedBinding| b.binding == binding || b.name == name) {
            bail!("binding {binding} ('{name}') declared twice");
        }
        out.push(ReflectedBinding { name, binding, kind, count });
    }
    out.sort_by_key(|b| b.binding);
    Ok(out)
}
