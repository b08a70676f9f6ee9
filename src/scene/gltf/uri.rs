//! Where a buffer's or an image's bytes live when they are not in the GLB: base64 `data:` URIs
//! and relative, percent-encoded file paths beside the glTF file (regular files only).

use anyhow::{anyhow, bail, Result};
use std::path::{Path, PathBuf};

/// An external buffer's first `limit` bytes (its byteLength; the caller reports a shorter file).
/// Only regular files: a device or a FIFO (`/dev/zero`, `/dev/stdin`) would never end or never
/// start, and reading a whole file much longer than the buffer would waste memory.
pub(super) fn read_external(path: &Path, limit: u64) -> std::io::Result<Vec<u8>> {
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
pub(super) fn resolve_uri(base_dir: &Path, uri: &str) -> Result<PathBuf> {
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

pub(super) fn decode_data_uri(uri: &str) -> Result<Vec<u8>> {
    let rest = &uri["data:".len()..];
    let Some(comma) = rest.find(',') else {
        bail!("data URI has no ',' separating its header from its data");
    };
    if !rest[..comma].ends_with(";base64") {
        bail!("data URI '{}' is not base64-encoded", &rest[..comma]);
    }
    super::base64::decode(&rest[comma + 1..]).map_err(|e| anyhow!("data URI: {e}"))
}
