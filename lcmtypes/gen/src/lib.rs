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
mod lex;
mod parse;
mod resolve;

pub use emit::{emit_rust, rust_type_name};
pub use parse::parse;
pub use resolve::{base_hash, Types};

use std::path::Path;

/// A problem in a `.lcm` file: where, and what was expected there.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Error {
    /// The file, as given.
    pub file: String,
    /// 1-based line.
    pub line: usize,
    /// What was wrong, usually "expected X, found Y".
    pub message: String,
}

impl Error {
    pub(crate) fn new(file: &str, line: usize, message: impl Into<String>) -> Error {
        Error {
            file: file.to_string(),
            line,
            message: message.into(),
        }
    }
}

impl std::fmt::Display for Error {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{}:{}: {}", self.file, self.line, self.message)
    }
}

impl std::error::Error for Error {}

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
