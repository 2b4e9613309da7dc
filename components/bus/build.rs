//! Generates Rust bindings for Debian's `<lcm/lcm.h>` (LCM 1.3.1) and links `liblcm`.
use std::path::PathBuf;

fn main() {
    println!("cargo:rustc-link-lib=lcm");
    println!("cargo:rerun-if-changed=build.rs");
    let bindings = bindgen::Builder::default()
        .header_contents("wrapper.h", "#include <lcm/lcm.h>\n")
        .allowlist_function("lcm_.*")
        .allowlist_type("lcm_.*")
        .allowlist_var("LCM_.*")
        .generate()
        .unwrap_or_else(|e| {
            panic!("bindgen over <lcm/lcm.h> failed ({e}); install liblcm-dev and libclang-dev (scripts/setup)")
        });
    let out = PathBuf::from(std::env::var("OUT_DIR").expect("cargo sets OUT_DIR"));
    bindings
        .write_to_file(out.join("lcm_bindings.rs"))
        .expect("OUT_DIR is writable");
}
