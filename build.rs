//! Compiles every compute shader in shaders/ to SPIR-V (Vulkan 1.2, SPIR-V 1.4) with shaderc.
//! A shader whose source contains the marker line `// trisample: backend-variants` is compiled
//! twice, once per trace back-end (`BACKEND_BVH`, `BACKEND_RAYQUERY`), into `NAME.bvh.spv` and
//! `NAME.rayquery.spv`; the rest into `NAME.spv`. A compile error fails the build naming the
//! shader file and line.
//!
//! It also writes `$OUT_DIR/shader_contract.rs` (included by src/layout.rs): the host side of the
//! integer codes and specialisation-constant ids the shaders define, so each is written once, in
//! GLSL. See `write_shader_contract`.

use std::collections::BTreeMap;
use std::fmt::Write as _;
use std::fs;
use std::path::{Path, PathBuf};

const VARIANT_MARKER: &str = "// trisample: backend-variants";
const BACKENDS: [(&str, &str); 2] = [("bvh", "BACKEND_BVH"), ("rayquery", "BACKEND_RAYQUERY")];

fn main() {
    let shader_dir = Path::new("shaders");
    let out_dir = PathBuf::from(std::env::var("OUT_DIR").expect("cargo sets OUT_DIR"));
    println!("cargo:rerun-if-changed=shaders");
    emit_git_revision();

    let compiler = shaderc::Compiler::new().expect("shaderc compiler");
    let mut entries: Vec<PathBuf> =
        fs::read_dir(shader_dir).expect("read shaders/").map(|e| e.expect("dir entry").path()).collect();
    entries.sort();
    write_shader_contract(&entries, &out_dir.join("shader_contract.rs"));

    let mut failures = Vec::new();
    for path in &entries {
        println!("cargo:rerun-if-changed={}", path.display());
        if path.extension().and_then(|e| e.to_str()) != Some("comp") {
            continue;
        }
        let source = fs::read_to_string(path).expect("read shader");
        let stem = path.file_stem().unwrap().to_string_lossy().to_string();
        let variants: Vec<(String, Option<&str>)> = if source.contains(VARIANT_MARKER) {
            BACKENDS.iter().map(|(name, define)| (format!("{stem}.{name}"), Some(*define))).collect()
        } else {
            vec![(stem.clone(), None)]
        };
        for (name, define) in variants {
            match compile(&compiler, path, &source, define) {
                Ok(words) => fs::write(out_dir.join(format!("{name}.spv")), words).unwrap(),
                Err(msg) => failures.push(msg),
            }
        }
    }
    if !failures.is_empty() {
        for f in &failures {
            eprintln!("{f}");
        }
        panic!("shader compilation failed:\n{}", failures.join("\n"));
    }
}

fn compile(compiler: &shaderc::Compiler, path: &Path, source: &str, define: Option<&str>) -> Result<Vec<u8>, String> {
    let mut options = shaderc::CompileOptions::new().expect("shaderc options");
    options.set_target_env(shaderc::TargetEnv::Vulkan, shaderc::EnvVersion::Vulkan1_2 as u32);
    options.set_target_spirv(shaderc::SpirvVersion::V1_4);
    options.set_optimization_level(shaderc::OptimizationLevel::Performance);
    options.set_generate_debug_info();
    options.set_warnings_as_errors();
    if let Some(d) = define {
        options.add_macro_definition(d, Some("1"));
    }
    options.set_include_callback(|name, _kind, _from, _depth| {
        let full = Path::new("shaders").join(name);
        fs::read_to_string(&full)
            .map(|content| shaderc::ResolvedInclude { resolved_name: full.display().to_string(), content })
            .map_err(|e| format!("cannot include {}: {e}", full.display()))
    });
    let file = path.display().to_string();
    compiler
        .compile_into_spirv(source, shaderc::ShaderKind::Compute, &file, "main", Some(&options))
        .map(|art| art.as_binary_u8().to_vec())
        .map_err(|e| format!("{file} [{}]: {e}", define.unwrap_or("no variant")))
}

/// The header whose integer `#define`s the host mirrors.
const CONTRACT_HEADER: &str = "shaders/common.glsl";

/// Writes `out` with, for every integer `#define` of `CONTRACT_HEADER`, `pub const NAME: u32`,
/// and for every `layout(constant_id = N) const TYPE NAME` in the shaders (`*.glsl`, `*.comp`),
/// `pub const SPEC_NAME: u32 = N`; plus the lists `DEFINES` and `SPEC_IDS` for tests. Panics,
/// naming file and line, on a name defined twice with different values, a constant_id given to
/// two names, or a line the grammar below half-matches (e.g. `#define X 010u`, octal).
fn write_shader_contract(entries: &[PathBuf], out: &Path) {
    let mut errors = Vec::new();
    // (name, value, "file:line", doc comment), in file order.
    let mut defines: Vec<(String, u32, String, String)> = Vec::new();
    let header = Path::new(CONTRACT_HEADER);
    let source = fs::read_to_string(header).expect("read the contract header");
    for (n, (raw, line)) in source.lines().zip(strip_comments(&source).lines()).enumerate() {
        let at = format!("{}:{}", header.display(), n + 1);
        match parse_define(line) {
            None => {}
            Some(Err(e)) => errors.push(format!("{at}: {e}: `{}`", raw.trim())),
            Some(Ok((name, value))) => match defines.iter().find(|d| d.0 == name) {
                Some(d) if d.1 != value => {
                    errors.push(format!("{at}: {name} = {value}, but {} defines it as {}", d.2, d.1))
                }
                Some(_) => {}
                None => {
                    let note = raw.split_once("//").map_or(String::new(), |(_, c)| format!(": {}", c.trim()));
                    let doc = format!("`{}` ({at}){note}", line.split_whitespace().collect::<Vec<_>>().join(" "));
                    defines.push((name, value, at, doc));
                }
            },
        }
    }
    // constant_id -> (GLSL name, "file:line", declaration).
    let mut specs: BTreeMap<u32, (String, String, String)> = BTreeMap::new();
    for path in entries.iter().filter(|p| matches!(p.extension().and_then(|e| e.to_str()), Some("glsl" | "comp"))) {
        let source = fs::read_to_string(path).expect("read shader");
        for (n, line) in strip_comments(&source).lines().enumerate() {
            if !line.contains("constant_id") {
                continue;
            }
            let at = format!("{}:{}", path.display(), n + 1);
            let Some((id, name)) = parse_spec_constant(line) else {
                errors.push(format!("{at}: unrecognised constant_id declaration `{}`", line.trim()));
                continue;
            };
            match specs.iter().find(|(&i, s)| i == id || s.0 == name) {
                Some((&i, s)) if i != id || s.0 != name => errors.push(format!(
                    "{at}: constant_id {id} is {name} here, but {} declares constant_id {i} as {}",
                    s.1, s.0
                )),
                Some(_) => {}
                None => {
                    specs.insert(id, (name, at, line.trim().trim_end_matches(';').to_string()));
                }
            }
        }
    }
    for (name, _, at, _) in &defines {
        if let Some(s) = name.strip_prefix("SPEC_").and_then(|n| specs.values().find(|s| s.0 == n)) {
            errors.push(format!("{at}: {name} clashes with the constant_id of {} ({})", s.0, s.1));
        }
    }
    if !errors.is_empty() {
        panic!("shader contract (build.rs, write_shader_contract):\n{}", errors.join("\n"));
    }

    let mut rs = String::from("// @generated by build.rs (write_shader_contract) from the shaders; do not edit.\n\n");
    for (name, value, _, doc) in &defines {
        writeln!(rs, "/// {doc}\npub const {name}: u32 = {value};").unwrap();
    }
    for (id, (name, at, decl)) in &specs {
        writeln!(rs, "/// `{decl}` ({at}).\npub const SPEC_{name}: u32 = {id};").unwrap();
    }
    writeln!(rs, "\n/// Every integer `#define` of {CONTRACT_HEADER}, in file order: (name, value).").unwrap();
    writeln!(rs, "pub const DEFINES: [(&str, u32); {}] = [", defines.len()).unwrap();
    for (name, ..) in &defines {
        writeln!(rs, "    (\"{name}\", {name}),").unwrap();
    }
    writeln!(rs, "];\n\n/// Every specialisation constant the shaders declare, by id: (GLSL name, constant_id).")
        .unwrap();
    writeln!(rs, "pub const SPEC_IDS: [(&str, u32); {}] = [", specs.len()).unwrap();
    for (name, ..) in specs.values() {
        writeln!(rs, "    (\"{name}\", SPEC_{name}),").unwrap();
    }
    rs.push_str("];\n");
    fs::write(out, rs).expect("write shader_contract.rs");
}

/// Parses `#define NAME VALUE` where VALUE is a GLSL integer literal: decimal (no leading zero)
/// or `0x`/`0X` hex, with an optional `u`/`U` suffix. None for any other line, including
/// include guards (no value), function-like macros and non-integer values (`1.0`, `(A | B)`);
/// Err for a literal that is octal or does not fit a u32. `line` must be free of comments.
fn parse_define(line: &str) -> Option<Result<(String, u32), String>> {
    let words: Vec<&str> = line.split_whitespace().collect();
    let [directive, name, value] = words[..] else { return None };
    if directive != "#define" || !name.chars().all(|c| c.is_ascii_alphanumeric() || c == '_') {
        return None;
    }
    let digits = value.strip_suffix(['u', 'U']).unwrap_or(value);
    let (digits, radix) = match digits.strip_prefix("0x").or_else(|| digits.strip_prefix("0X")) {
        Some(hex) => (hex, 16),
        None => (digits, 10),
    };
    if digits.is_empty() || !digits.chars().all(|c| c.is_digit(radix)) {
        return None;
    }
    if radix == 10 && digits.len() > 1 && digits.starts_with('0') {
        return Some(Err("octal literals are not supported".into()));
    }
    Some(u32::from_str_radix(digits, radix).map(|v| (name.to_string(), v)).map_err(|e| format!("not a u32: {e}")))
}

/// Parses `layout(constant_id = N) const TYPE NAME ...` (N decimal; other layout qualifiers may
/// stand beside constant_id, the initialiser is ignored) into (N, NAME).
fn parse_spec_constant(line: &str) -> Option<(u32, String)> {
    let rest = line.trim_start().strip_prefix("layout")?.trim_start().strip_prefix('(')?;
    let (qualifiers, decl) = rest.split_once(')')?;
    let id = qualifiers.split(',').find_map(|q| {
        let (key, value) = q.split_once('=')?;
        (key.trim() == "constant_id").then(|| value.trim().parse().ok())?
    })?;
    let mut words = decl.split(|c: char| c.is_whitespace() || c == '=' || c == ';').filter(|w| !w.is_empty());
    let (Some("const"), Some(_ty), Some(name)) = (words.next(), words.next(), words.next()) else { return None };
    name.chars().all(|c| c.is_ascii_alphanumeric() || c == '_').then(|| (id, name.to_string()))
}

/// `source` with each `//` and `/* */` comment replaced by a space, newlines kept (so line
/// numbers hold).
fn strip_comments(source: &str) -> String {
    let mut out = String::with_capacity(source.len());
    let mut rest = source;
    while let Some(start) = rest.find("//").into_iter().chain(rest.find("/*")).min() {
        out.push_str(&rest[..start]);
        let from = &rest[start..];
        let end = if from.starts_with("//") {
            from.find('\n').unwrap_or(from.len())
        } else {
            from[2..].find("*/").map_or(from.len(), |e| e + 4)
        };
        out.push(' ');
        out.extend(from[..end].chars().filter(|&c| c == '\n'));
        rest = &from[end..];
    }
    out.push_str(rest);
    out
}

/// TRISAMPLE_GIT_REV: the commit the binary was built from ("unknown" outside a git checkout),
/// with "-dirty" when the work tree had changes; recorded in bench output.
fn emit_git_revision() {
    let run = |args: &[&str]| {
        std::process::Command::new("git")
            .args(args)
            .output()
            .ok()
            .filter(|o| o.status.success())
            .map(|o| String::from_utf8_lossy(&o.stdout).trim().to_string())
    };
    let rev = run(&["rev-parse", "--short=12", "HEAD"]).unwrap_or_else(|| "unknown".into());
    let dirty = run(&["status", "--porcelain", "--untracked-files=no"]).is_some_and(|s| !s.is_empty());
    println!("cargo:rustc-env=TRISAMPLE_GIT_REV={rev}{}", if dirty { "-dirty" } else { "" });
    println!("cargo:rerun-if-changed=.git/HEAD");
    println!("cargo:rerun-if-changed=.git/index");
}
