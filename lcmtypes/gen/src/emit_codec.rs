//! The bodies of the generated `encode_body`, `decode_body` and `random`.
//!
//! Decoding and random generation build a value the same way (field by field,
//! arrays outermost dimension first, each `Vec` sized by an earlier field), so
//! one builder serves both; only the leaves and the count checks differ.

use crate::ast::{Dim, Member, Primitive, Struct, TypeRef};
use crate::resolve::Types;
use crate::rust_names::{ident, is_rust_array, prim_rust, rust_type, struct_path};
use std::fmt::Write;

/// What the builder produces values from.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum Mode {
    /// From a `crate::wire::Reader` named `r`, checking every count against the bytes left.
    Decode,
    /// From a `crate::wire::Rng` named `rng`; size fields get 0..=3.
    Random,
}

/// `type.field`, the name errors report.
fn field_name(s: &Struct, m: &Member) -> String {
    format!("{:?}", format!("{}.{}", s.full_name(), m.name))
}

/// Method suffix of the `wire` functions for a primitive (`put_f64`, `r.f64`): its Rust name.
fn suffix(p: Primitive) -> &'static str {
    match p {
        Primitive::String => "string",
        _ => prim_rust(p),
    }
}

/// Statements of `encode_body`: every member in order; every `Vec` level length-checked first.
pub(crate) fn encode_body(s: &Struct, ind: &str) -> String {
    let mut out = String::new();
    for m in &s.members {
        let stmt = encode_level(s, m, 0, &format!("self.{}", ident(&m.name)), false);
        let _ = writeln!(out, "{ind}{stmt}");
    }
    out
}

/// `place` names the value (`self.x`), or a reference to it when `is_ref` (`e0`).
fn encode_level(s: &Struct, m: &Member, level: usize, place: &str, is_ref: bool) -> String {
    let f = field_name(s, m);
    let Some(d) = m.dims.get(level) else {
        let (by_ref, by_val) = if is_ref {
            (place.to_string(), format!("*{place}"))
        } else {
            (format!("&{place}"), place.to_string())
        };
        return match &m.ty {
            TypeRef::Primitive(Primitive::String) => {
                format!("crate::wire::put_string(w, {by_ref}, {f})?;")
            }
            TypeRef::Primitive(p) => format!("crate::wire::put_{}(w, {by_val});", suffix(*p)),
            TypeRef::Struct(_) => format!("crate::Message::encode_body({by_ref}, w)?;"),
        };
    };
    let check = match d {
        _ if is_rust_array(d) => String::new(),
        Dim::Const { size, .. } => {
            format!("crate::wire::check_len({place}.len(), {size}i64, {f})?; ")
        }
        Dim::Var(v) => format!(
            "crate::wire::check_len({place}.len(), self.{} as i64, {f})?; ",
            ident(v)
        ),
    };
    let inner = encode_level(s, m, level + 1, &format!("e{level}"), true);
    format!("{check}for e{level} in {place}.iter() {{ {inner} }}")
}

/// Body of `decode_body` (returning `Ok(Self {..})`) or of `random` (returning `Self {..}`).
pub(crate) fn build_body(types: &Types, s: &Struct, mode: Mode, ind: &str) -> String {
    let mut out = String::new();
    for m in &s.members {
        let value = if mode == Mode::Random && s.is_size_field(&m.name) {
            format!("rng.size() as {}", rust_type(types, &m.ty, &[]))
        } else {
            build_level(types, s, m, 0, mode)
        };
        let _ = writeln!(out, "{ind}let f_{} = {value};", m.name);
    }
    let fields: Vec<String> = s
        .members
        .iter()
        .map(|m| format!("{}: f_{}", ident(&m.name), m.name))
        .collect();
    let value = format!("Self {{ {} }}", fields.join(", "));
    match mode {
        Mode::Decode => format!("{out}{ind}::core::result::Result::Ok({value})\n"),
        Mode::Random => format!("{out}{ind}{value}\n"),
    }
}

fn leaf(types: &Types, s: &Struct, m: &Member, mode: Mode) -> String {
    let f = field_name(s, m);
    match (&m.ty, mode) {
        (TypeRef::Primitive(p), Mode::Decode) => format!("r.{}({f})?", suffix(*p)),
        (TypeRef::Primitive(p), Mode::Random) => format!("rng.{}()", suffix(*p)),
        (TypeRef::Struct(n), Mode::Decode) => {
            format!(
                "r.nested({f}, <{} as crate::Message>::decode_body)?",
                struct_path(types, n)
            )
        }
        (TypeRef::Struct(n), Mode::Random) => format!(
            "<{} as crate::wire::Random>::random(rng)",
            struct_path(types, n)
        ),
    }
}

/// Fewest bytes one element of the primitive or struct type takes.
fn leaf_min_size(types: &Types, ty: &TypeRef) -> usize {
    match ty {
        TypeRef::Primitive(p) => p.min_size(),
        TypeRef::Struct(n) => types.index(n).map_or(0, |i| types.min_sizes[i]),
    }
}

/// A dimension's element count as a `usize` expression (negative sizes count as 0 here).
fn dim_expr(d: &Dim) -> String {
    match d {
        Dim::Const { size, .. } => format!("{size}usize"),
        Dim::Var(v) => format!("crate::wire::dim(f_{v} as i64)"),
    }
}

fn build_level(types: &Types, s: &Struct, m: &Member, level: usize, mode: Mode) -> String {
    let Some(d) = m.dims.get(level) else {
        return leaf(types, s, m, mode);
    };
    let inner = build_level(types, s, m, level + 1, mode);
    let l = level;
    if is_rust_array(d) {
        let ty = rust_type(types, &m.ty, &m.dims[level..]);
        return format!(
            "{{ let mut a{l}: {ty} = ::core::default::Default::default(); \
             for e{l} in a{l}.iter_mut() {{ *e{l} = {inner}; }} a{l} }}"
        );
    }
    let f = field_name(s, m);
    let count = match (d, mode) {
        (Dim::Const { size, .. }, _) => format!("{size}usize"),
        (Dim::Var(v), Mode::Decode) => format!("r.count(f_{v} as i64, {f})?"),
        (Dim::Var(v), Mode::Random) => format!("crate::wire::dim(f_{v} as i64)"),
    };
    let reserve = match mode {
        Mode::Decode => {
            let inner_dims: Vec<String> = m.dims[level + 1..].iter().map(dim_expr).collect();
            let min = leaf_min_size(types, &m.ty);
            format!(
                "r.reserve(n{l}, crate::wire::elem_bytes(&[{}], {min}), {f})?; ",
                inner_dims.join(", ")
            )
        }
        Mode::Random => String::new(),
    };
    format!(
        "{{ let n{l}: usize = {count}; {reserve}let mut v{l} = ::std::vec::Vec::with_capacity(n{l}); \
         for _ in 0..n{l} {{ v{l}.push({inner}); }} v{l} }}"
    )
}
