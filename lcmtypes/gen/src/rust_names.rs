//! The Rust names and types the generated code gives LCM types, members
//! and packages: what [`crate::emit`] writes and [`crate::emit_codec`]'s
//! bodies refer to.

use crate::ast::{Dim, Primitive, TypeRef};
use crate::resolve::Types;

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

/// The Rust module of an LCM package (`a.b` → `a_b`).
pub(crate) fn module_name(package: &str) -> String {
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
