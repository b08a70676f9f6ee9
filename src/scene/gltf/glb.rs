//! The GLB container: a binary glTF's 12-byte header and its chunks (JSON first, then an
//! optional BIN), every length checked against the bytes present. A plain `.gltf` is all JSON.

use anyhow::{anyhow, bail, Result};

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
