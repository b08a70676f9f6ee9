//! Optional number fields of the plain JSON (extensions, and textureInfo fields the loader reads
//! as JSON): absent gives the default, present but malformed is an error naming the field.

use anyhow::{bail, Result};
use serde_json::Value;

/// A number field of a JSON object, or `default` when absent; an error when present but not a
/// number.
pub(super) fn number(v: &Value, key: &str, default: f64, what: &str) -> Result<f64> {
    match &v[key] {
        Value::Null => Ok(default),
        Value::Number(n) => n.as_f64().ok_or_else(|| anyhow::anyhow!("{what}.{key} is not a number")),
        other => bail!("{what}.{key} is {other}, not a number"),
    }
}

/// An array field of `N` numbers, or `default` when absent.
pub(super) fn numbers<const N: usize>(v: &Value, key: &str, default: [f64; N], what: &str) -> Result<[f64; N]> {
    match &v[key] {
        Value::Null => Ok(default),
        Value::Array(a) if a.len() == N => {
            let mut out = [0.0; N];
            for (k, x) in a.iter().enumerate() {
                out[k] = x.as_f64().ok_or_else(|| anyhow::anyhow!("{what}.{key}[{k}] is not a number"))?;
            }
            Ok(out)
        }
        other => bail!("{what}.{key} is {other}, not an array of {N} numbers"),
    }
}
