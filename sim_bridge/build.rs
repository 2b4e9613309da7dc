//! Generates the MuJoCo 2.2.2 bindings from Debian's `<mujoco/mujoco.h>` and links `libmujoco`.
//!
//! Only `mj.*` items are kept so the bindings stay small. The error and
//! warning hook variables (`mju_user_error`, `mju_user_warning`) are left out
//! here and declared by hand in `src/mujoco/sys.rs` with the `C-unwind` ABI,
//! because our error hook unwinds out of MuJoCo (see `src/mujoco/handlers.rs`).
//! Every function is declared `C-unwind` for the same reason.

fn main() {
    println!("cargo:rustc-link-lib=mujoco");
    println!("cargo:rerun-if-changed=build.rs");
    println!("cargo:rerun-if-changed=/usr/include/mujoco/mujoco.h");
    let bindings = bindgen::Builder::default()
        .header_contents("wrapper.h", "#include <mujoco/mujoco.h>\n")
        .allowlist_function("mj.*")
        .allowlist_type("mj.*")
        .allowlist_var("mj.*")
        .blocklist_item("mju_user_error")
        .blocklist_item("mju_user_warning")
        .override_abi(bindgen::Abi::CUnwind, "mj.*")
        .derive_default(true)
        .layout_tests(false)
        .generate_comments(false)
        .generate();
    let bindings = match bindings {
        Ok(b) => b,
        Err(e) => {
            panic!("bindgen over <mujoco/mujoco.h> failed (is libmujoco-dev 2.2.2 installed?): {e}")
        }
    };
    let out = std::path::PathBuf::from(std::env::var("OUT_DIR").unwrap_or_else(|_| ".".into()));
    if let Err(e) = bindings.write_to_file(out.join("mujoco_bindings.rs")) {
        panic!("cannot write the MuJoCo bindings: {e}");
    }
}
