//! LCM type-definition parser, fingerprint and Rust code generator.
//!
//! LCM 1.3.1 ships generators for C, C++, Java, Python, Lua and C#, none for
//! Rust. This crate reads `.lcm` files ([`parse`]), checks them as a set and
//! computes each type's fingerprint exactly as `lcm-gen` does
//! ([`Types::resolve`]), and writes Rust source ([`emit_rust`]) meant to be
//! `include!`d at the root of the `tma-lcmtypes` crate, which provides the
//! runtime it calls (`Message`, `EncodeError`, `DecodeError`, `wire`).
//! [`generate`] does all three for a list of files, as the build script does.
#![warn(missing_docs)]

pub mod ast;
mod emit;
mod emit_codec;
mod error;
mod lex;
mod parse;
mod resolve;
mod rust_names;

pub use emit::emit_rust;
pub use error::Error;
pub use parse::parse;
pub use resolve::{base_hash, Types};
pub use rust_names::rust_type_name;

use std::path::Path;

/// Reads and parses every file, resolves them together and returns the checked set.
pub fn load(paths: &[impl AsRef<Path>]) -> Result<Types, Error> {
    let mut files = Vec::new();
    for path in paths {
        let shown = path.as_ref().display().to_string();
        let src = std::fs::read_to_string(path)
            .map_err(|e| Error::new(&shown, 0, format!("cannot read: {e}")))?;
        files.push(parse(&shown, &src)?);
    }
    Types::resolve(files)
}

/// Parses, checks and emits Rust for every file: what `lcmtypes/build.rs` runs.
pub fn generate(paths: &[impl AsRef<Path>]) -> Result<String, Error> {
    emit_rust(&load(paths)?)
}

#[cfg(test)]
mod tests;
