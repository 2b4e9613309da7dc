//! Generates the Rust message types from every `lcmtypes/*.lcm` into `OUT_DIR/lcmtypes.rs`.

use std::path::{Path, PathBuf};

fn main() {
    let dir = PathBuf::from(std::env::var_os("CARGO_MANIFEST_DIR").unwrap_or_default());
    let out = PathBuf::from(std::env::var_os("OUT_DIR").unwrap_or_default()).join("lcmtypes.rs");
    let mut files: Vec<PathBuf> = match std::fs::read_dir(&dir) {
        Ok(entries) => entries
            .filter_map(|e| e.ok().map(|e| e.path()))
            .filter(|p| p.extension().is_some_and(|x| x == "lcm"))
            .collect(),
        Err(e) => fail(&format!("cannot list {}: {e}", dir.display())),
    };
    files.sort();
    println!("cargo:rerun-if-changed={}", dir.display());
    for f in &files {
        println!("cargo:rerun-if-changed={}", f.display());
    }
    generate(&files, "crate", &out);
    // Test fixtures covering every generator feature, compiled into unit tests only.
    let fixtures = dir.join("tests/fixtures/features.lcm");
    println!("cargo:rerun-if-changed={}", fixtures.display());
    generate(
        &[fixtures],
        "crate::fixtures",
        &out.with_file_name("fixtures.rs"),
    );
}

fn generate(files: &[PathBuf], root: &str, out: &Path) {
    let mut types = tma_lcmgen::load(files).unwrap_or_else(|e| fail(&e.to_string()));
    types.rust_root = root.to_string();
    let src = tma_lcmgen::emit_rust(&types).unwrap_or_else(|e| fail(&e.to_string()));
    if let Err(e) = std::fs::write(out, src) {
        fail(&format!("cannot write {}: {e}", out.display()));
    }
}

fn fail(msg: &str) -> ! {
    eprintln!("error: {msg}");
    std::process::exit(1);
}
