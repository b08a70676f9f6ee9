//! The output contracts of docs/OUTPUT.md, checked against real outputs: every field path a file
//! writes is listed there, and every listed path is written (or listed as optional, written only
//! with some flags). The lists are parsed from the document's `<!-- fields: NAME -->` and
//! `<!-- optional-fields: NAME -->` blocks, so the document and the program cannot drift.

use std::collections::BTreeSet;

/// The documented paths of output `name`: (always written, written only with some flags).
pub fn documented(name: &str) -> (BTreeSet<String>, BTreeSet<String>) {
    let doc = std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/docs/OUTPUT.md")).expect("docs/OUTPUT.md");
    let block = |marker: String| -> BTreeSet<String> {
        let Some(at) = doc.find(&marker) else { return BTreeSet::new() };
        let rest = &doc[at + marker.len()..];
        let start = rest.find("```text\n").expect("a fenced block after the marker") + "```text\n".len();
        let end = rest[start..].find("```").expect("the block's closing fence");
        rest[start..start + end].lines().map(str::trim).filter(|l| !l.is_empty()).map(String::from).collect()
    };
    let fields = block(format!("<!-- fields: {name} -->"));
    assert!(!fields.is_empty(), "docs/OUTPUT.md lists no fields for {name}");
    (fields, block(format!("<!-- optional-fields: {name} -->")))
}

/// Every path of a JSON value in the document's notation: `a`, `a.b`, `a[].b`; maps whose keys
/// are data (`keyed`: the paths whose members are names, not fields) as `a.*`.
pub fn json_paths(v: &serde_json::Value, keyed: &[&str]) -> BTreeSet<String> {
    let mut out = BTreeSet::new();
    walk(v, "", keyed, &mut out);
    out
}

fn walk(v: &serde_json::Value, path: &str, keyed: &[&str], out: &mut BTreeSet<String>) {
    match v {
        serde_json::Value::Object(m) => {
            for (k, x) in m {
                let seg = if keyed.contains(&path) { "*" } else { k.as_str() };
                let p = if path.is_empty() { seg.to_string() } else { format!("{path}.{seg}") };
                out.insert(p.clone());
                walk(x, &p, keyed, out);
            }
        }
        serde_json::Value::Array(a) => {
            for x in a {
                if x.is_object() {
                    walk(x, &format!("{path}[]"), keyed, out);
                }
            }
        }
        _ => {}
    }
}

/// Checks the paths `seen` of output `name` against the document: all written paths listed,
/// every always-written path present, and (`with_optional`) every optional one too.
pub fn check(name: &str, seen: &BTreeSet<String>, with_optional: bool) {
    let (fields, optional) = documented(name);
    let undocumented: Vec<&String> = seen.iter().filter(|p| !fields.contains(*p) && !optional.contains(*p)).collect();
    assert!(undocumented.is_empty(), "{name} writes fields docs/OUTPUT.md does not list: {undocumented:?}");
    let missing: Vec<&String> = fields.iter().filter(|p| !seen.contains(*p)).collect();
    assert!(missing.is_empty(), "{name} lacks fields docs/OUTPUT.md lists: {missing:?}");
    if with_optional {
        let missing: Vec<&String> = optional.iter().filter(|p| !seen.contains(*p)).collect();
        assert!(missing.is_empty(), "{name} lacks optional fields docs/OUTPUT.md lists: {missing:?}");
    }
}

/// Checks a CSV file's header against the document's column list, in order.
pub fn check_csv(name: &str, text: &str) {
    let header: Vec<&str> = text.lines().next().expect("a CSV header").split(',').collect();
    let doc = std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/docs/OUTPUT.md")).unwrap();
    let marker = format!("<!-- fields: {name} -->");
    let at = doc.find(&marker).unwrap_or_else(|| panic!("docs/OUTPUT.md has no block for {name}"));
    let rest = &doc[at + marker.len()..];
    let start = rest.find("```text\n").unwrap() + "```text\n".len();
    let end = rest[start..].find("```").unwrap();
    let listed: Vec<&str> = rest[start..start + end].lines().map(str::trim).filter(|l| !l.is_empty()).collect();
    assert_eq!(header, listed, "{name}'s columns against docs/OUTPUT.md");
}

/// Checks only that every path `seen` of output `name` is documented (always or optional).
pub fn check_subset(name: &str, seen: &BTreeSet<String>) {
    let (fields, optional) = documented(name);
    let undocumented: Vec<&String> = seen.iter().filter(|p| !fields.contains(*p) && !optional.contains(*p)).collect();
    assert!(undocumented.is_empty(), "{name} writes fields docs/OUTPUT.md does not list: {undocumented:?}");
}
