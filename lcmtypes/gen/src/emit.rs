//! Writes the Rust source for a checked set of types: one module per package,
//! one struct per LCM type, its constants, its `Message` impl and the registry.
//!
//! Representation: primitives map to `i8 i16 i32 i64 f32 f64 String bool u8`;
//! a fixed dimension of at most [`MAX_RUST_ARRAY`] elements becomes a Rust
//! array `[T; N]`, a larger fixed dimension or a variable one a `Vec<T>`
//! (a larger fixed one is length-checked at encode time like a variable one).
//! Package `a.b` becomes module `a_b`; a member named like a Rust keyword
//! becomes a raw identifier (`r#type`).

use crate::ast::{ConstValue, Dim, Primitive, Struct, TypeRef};
use crate::emit_codec::{build_body, encode_body, Mode};
use crate::{Error, Types};
use std::fmt::Write;

/// Largest fixed dimension emitted as a Rust array (std implements `Default` up to 32).
pub const MAX_RUST_ARRAY: usize = 32;

/// The Rust name of an LCM struct: CamelCase, trailing `_t` dropped (`heartbeat_t` → `Heartbeat`).
pub fn rust_type_name(lcm_name: &str) -> String {
    let base = lcm_name
        .strip_suffix("_t")
        .filter(|b| !b.is_empty())
        .unwrap_or(lcm_name);
    base.split('_')
        .filter(|p| !p.is_empty())
        .map(|p| {
            let mut c = p.chars();
            c.next().map_or_else(String::new, |f| {
                f.to_ascii_uppercase().to_string() + c.as_str()
            })
        })
        .collect()
}

const KEYWORDS: &[&str] = &[
    "as", "async", "await", "break", "const", "continue", "dyn", "else", "enum", "extern", "false",
    "fn", "for", "if", "impl", "in", "let", "loop", "match", "mod", "move", "mut", "pub", "ref",
    "return", "static", "struct", "trait", "true", "type", "unsafe", "use", "where", "while",
    "abstract", "become", "box", "do", "final", "gen", "macro", "override", "priv", "try",
    "typeof", "unsized", "virtual", "yield",
];

/// A member or const name as a Rust identifier (`r#type` for keywords).
pub(crate) fn ident(name: &str) -> String {
    if KEYWORDS.contains(&name) {
        format!("r#{name}")
    } else {
        name.to_string()
    }
}

fn module_name(package: &str) -> String {
    package.replace('.', "_")
}

/// Rust path of a struct type from anywhere in the generated code.
pub(crate) fn struct_path(types: &Types, full_name: &str) -> String {
    let root = &types.rust_root;
    match types.index(full_name).map(|i| &types.structs[i]) {
        Some(s) if !s.package.is_empty() => {
            format!(
                "{root}::{}::{}",
                module_name(&s.package),
                rust_type_name(&s.name)
            )
        }
        Some(s) => format!("{root}::{}", rust_type_name(&s.name)),
        None => format!("{root}::{}", rust_type_name(full_name)),
    }
}

pub(crate) fn prim_rust(p: Primitive) -> &'static str {
    match p {
        Primitive::Int8 => "i8",
        Primitive::Int16 => "i16",
        Primitive::Int32 => "i32",
        Primitive::Int64 => "i64",
        Primitive::Float => "f32",
        Primitive::Double => "f64",
        Primitive::String => "::std::string::String",
        Primitive::Boolean => "bool",
        Primitive::Byte => "u8",
    }
}

/// Whether a dimension becomes a Rust array (else a `Vec`).
pub(crate) fn is_rust_array(d: &Dim) -> bool {
    matches!(d, Dim::Const { size, .. } if *size <= MAX_RUST_ARRAY)
}

/// Rust type of a value with element type `ty` and the given (outermost-first) dimensions.
pub(crate) fn rust_type(types: &Types, ty: &TypeRef, dims: &[Dim]) -> String {
    let base = match ty {
        TypeRef::Primitive(p) => prim_rust(*p).to_string(),
        TypeRef::Struct(name) => struct_path(types, name),
    };
    dims.iter().rev().fold(base, |t, d| match d {
        Dim::Const { size, .. } if is_rust_array(d) => format!("[{t}; {size}]"),
        _ => format!("::std::vec::Vec<{t}>"),
    })
}

/// Writes `#[doc]` lines; `.lcm` comments are plain text, so Markdown is escaped outside `code`.
fn doc(out: &mut String, indent: &str, lines: &[String]) {
    for line in lines.iter().flat_map(|l| l.split('\n')) {
        let text = if line.is_empty() {
            String::new()
        } else {
            format!(" {}", escape_markdown(line))
        };
        let _ = writeln!(out, "{indent}#[doc = {text:?}]");
    }
}

fn escape_markdown(line: &str) -> String {
    let mut in_code = false;
    let mut out = String::with_capacity(line.len());
    for c in line.chars() {
        if c == '`' {
            in_code = !in_code;
        } else if !in_code && matches!(c, '\\' | '[' | ']' | '<' | '>' | '*' | '_') {
            out.push('\\');
        }
        out.push(c);
    }
    out
}

/// The declaration as written in the `.lcm` file, for documentation.
fn lcm_decl(m: &crate::ast::Member) -> String {
    let ty = match &m.ty {
        TypeRef::Primitive(p) => p.lcm_name().to_string(),
        TypeRef::Struct(n) => n.clone(),
    };
    let dims: String = m
        .dims
        .iter()
        .map(|d| format!("[{}]", d.size_text()))
        .collect();
    format!("`{ty} {}{dims}`", m.name)
}

fn check_names(types: &Types) -> Result<(), Error> {
    for (i, s) in types.structs.iter().enumerate() {
        let rust = rust_type_name(&s.name);
        if rust.is_empty() || !rust.starts_with(|c: char| c.is_ascii_alphabetic()) {
            return Err(Error::new(
                &s.file,
                s.line,
                format!("struct name `{}` has no usable Rust name", s.name),
            ));
        }
        if let Some(o) = types.structs[..i]
            .iter()
            .find(|o| o.package == s.package && rust_type_name(&o.name) == rust)
        {
            let msg = format!("`{}` and `{}` both become Rust type {rust}", o.name, s.name);
            return Err(Error::new(&s.file, s.line, msg));
        }
        for m in &s.members {
            if ["self", "Self", "super", "crate"].contains(&m.name.as_str()) {
                return Err(Error::new(
                    &s.file,
                    m.line,
                    format!("member name `{}` is reserved in Rust", m.name),
                ));
            }
        }
    }
    Ok(())
}

/// Emits the Rust source for every type, plus the `TYPES` registry.
pub fn emit_rust(types: &Types) -> Result<String, Error> {
    check_names(types)?;
    let mut out = String::from("// @generated by tma-lcmgen from lcmtypes/*.lcm; do not edit.\n\n");
    let mut packages: Vec<&str> = types.structs.iter().map(|s| s.package.as_str()).collect();
    packages.sort_unstable();
    packages.dedup();
    for pkg in packages {
        let indent = if pkg.is_empty() { "" } else { "    " };
        if !pkg.is_empty() {
            let _ = writeln!(out, "#[doc = \" Types of LCM package `{pkg}`.\"]");
            let _ = writeln!(
                out,
                "#[allow(clippy::all)]\npub mod {} {{",
                module_name(pkg)
            );
        }
        for i in (0..types.structs.len()).filter(|&i| types.structs[i].package == pkg) {
            emit_struct(&mut out, types, i, indent);
        }
        if !pkg.is_empty() {
            out.push_str("}\n\n");
        }
    }
    emit_registry(&mut out, types);
    Ok(out)
}

fn emit_struct(out: &mut String, types: &Types, i: usize, ind: &str) {
    let s: &Struct = &types.structs[i];
    let (full, fp, name) = (
        s.full_name(),
        types.fingerprints[i],
        rust_type_name(&s.name),
    );
    let file = s.file.rsplit('/').next().unwrap_or(&s.file);
    let mut lines = s.doc.clone();
    if !lines.is_empty() {
        lines.push(String::new());
    }
    lines.push(format!(
        "LCM type `{full}`, fingerprint `0x{fp:016x}`, defined in `{file}`."
    ));
    doc(out, ind, &lines);
    let _ = writeln!(
        out,
        "{ind}#[derive(Debug, Clone, PartialEq, Default)]\n{ind}pub struct {name} {{"
    );
    for m in &s.members {
        let mut lines = m.doc.clone();
        if lines.is_empty() {
            lines.push(format!("Member `{}`.", m.name));
        }
        lines.push(String::new());
        let mut wire = format!("LCM: {}.", lcm_decl(m));
        if s.is_size_field(&m.name) {
            wire.push_str(
                " Sizes arrays of this struct: `encode` fails unless their lengths match it.",
            );
        }
        lines.push(wire);
        doc(out, &format!("{ind}    "), &lines);
        let _ = writeln!(
            out,
            "{ind}    pub {}: {},",
            ident(&m.name),
            rust_type(types, &m.ty, &m.dims)
        );
    }
    let _ = writeln!(out, "{ind}}}\n");
    if !s.consts.is_empty() {
        let _ = writeln!(out, "{ind}impl {name} {{");
        for c in &s.consts {
            let lines = if c.doc.is_empty() {
                vec![format!("LCM constant `{}`.", c.name)]
            } else {
                c.doc.clone()
            };
            doc(out, &format!("{ind}    "), &lines);
            let value = match c.value {
                ConstValue::Int(v) => v.to_string(),
                ConstValue::Float(v) if c.ty == Primitive::Float => format!("{:?}_f32", v as f32),
                ConstValue::Float(v) => format!("{v:?}_f64"),
            };
            let _ = writeln!(
                out,
                "{ind}    pub const {}: {} = {value};",
                ident(&c.name),
                prim_rust(c.ty)
            );
        }
        let _ = writeln!(out, "{ind}}}\n");
    }
    let _ = writeln!(
        out,
        "{ind}impl crate::Message for {name} {{
{ind}    const TYPE_NAME: &'static str = {full:?};
{ind}    const FINGERPRINT: u64 = 0x{fp:016x};
{ind}    fn encode_body(&self, w: &mut ::std::vec::Vec<u8>) -> ::core::result::Result<(), crate::EncodeError> {{
{enc}{ind}        ::core::result::Result::Ok(())
{ind}    }}
{ind}    fn decode_body(r: &mut crate::wire::Reader<'_>) -> ::core::result::Result<Self, crate::DecodeError> {{
{dec}{ind}    }}
{ind}}}

{ind}#[cfg(any(test, feature = \"random\"))]
{ind}impl crate::wire::Random for {name} {{
{ind}    fn random(rng: &mut crate::wire::Rng) -> Self {{
{rnd}{ind}    }}
{ind}}}
",
        enc = encode_body(s, &format!("{ind}        ")),
        dec = build_body(types, s, Mode::Decode, &format!("{ind}        ")),
        rnd = build_body(types, s, Mode::Random, &format!("{ind}        ")),
    );
}

fn emit_registry(out: &mut String, types: &Types) {
    out.push_str(
        "/// Every generated type, sorted by LCM name: a spy identifies a message by its first 8 bytes.\n\
         pub static TYPES: &[crate::TypeInfo] = &[\n",
    );
    let paths: Vec<(String, String)> = types
        .structs
        .iter()
        .map(|s| (s.full_name(), struct_path(types, &s.full_name())))
        .collect();
    for ((name, path), fp) in paths.iter().zip(&types.fingerprints) {
        let _ = writeln!(
            out,
            "    crate::TypeInfo {{ name: {name:?}, fingerprint: 0x{fp:016x}, describe: crate::wire::describe::<{path}> }},"
        );
    }
    out.push_str(
        "];\n\n/// Random values of every type, for tests (same order as `TYPES`).\n\
         #[cfg(any(test, feature = \"random\"))]\n\
         pub static RANDOM_TYPES: &[crate::wire::RandomType] = &[\n",
    );
    for (name, path) in &paths {
        let _ = writeln!(out, "    crate::wire::RandomType::of::<{path}>({name:?}),");
    }
    out.push_str("];\n");
}
