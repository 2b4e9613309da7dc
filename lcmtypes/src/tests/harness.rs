//! Helpers shared by the cross-implementation tests: temp dirs, `lcm-gen`, `cc`.

use std::path::{Path, PathBuf};
use std::process::Command;

/// The `.lcm` files the crate is generated from, sorted, then the test fixtures.
pub fn lcm_files() -> Vec<PathBuf> {
    let mut files = crate_lcm_files();
    files.push(Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/fixtures/features.lcm"));
    files
}

/// Registry entries of the crate's types and the fixtures'.
pub fn all_types() -> Vec<&'static crate::TypeInfo> {
    crate::TYPES.iter().chain(crate::fixtures::TYPES).collect()
}

/// Random-value entries of the crate's types and the fixtures'.
pub fn all_random() -> Vec<&'static crate::wire::RandomType> {
    crate::RANDOM_TYPES
        .iter()
        .chain(crate::fixtures::RANDOM_TYPES)
        .collect()
}

/// The crate's own `.lcm` files, sorted.
pub fn crate_lcm_files() -> Vec<PathBuf> {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR"));
    let mut files: Vec<PathBuf> = std::fs::read_dir(dir)
        .expect("list lcmtypes/")
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| p.extension().is_some_and(|x| x == "lcm"))
        .collect();
    files.sort();
    files
}

/// A fresh, empty directory for one test.
pub fn temp_dir(test: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("tma-lcmtypes-{test}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).expect("create temp dir");
    dir
}

/// Runs a command, panicking with its output unless it succeeds; returns stdout.
pub fn run(cmd: &mut Command) -> String {
    let out = cmd
        .output()
        .unwrap_or_else(|e| panic!("cannot run {cmd:?}: {e}"));
    assert!(
        out.status.success(),
        "{cmd:?} failed: {}\n{}{}",
        out.status,
        String::from_utf8_lossy(&out.stdout),
        String::from_utf8_lossy(&out.stderr)
    );
    String::from_utf8_lossy(&out.stdout).into_owned()
}

/// C identifier of an LCM type (`tma.pose_t` → `tma_pose_t`).
pub fn c_name(full: &str) -> String {
    full.replace('.', "_")
}

/// Runs `lcm-gen -c` over [`lcm_files`] into `dir`; returns the `.c` files.
pub fn lcm_gen_c(dir: &Path) -> Vec<PathBuf> {
    run(Command::new("lcm-gen")
        .arg("-c")
        .arg("--c-cpath")
        .arg(dir)
        .arg("--c-hpath")
        .arg(dir)
        .args(lcm_files()));
    let mut c: Vec<PathBuf> = std::fs::read_dir(dir)
        .expect("list generated C")
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| p.extension().is_some_and(|x| x == "c"))
        .collect();
    c.sort();
    c
}

/// Compiles `main` with LCM's generated C files and runs it with `args`; returns stdout.
pub fn compile_and_run_c(dir: &Path, main: &str, args: &[&Path]) -> String {
    let gen = lcm_gen_c(dir);
    let main_c = dir.join("main.c");
    std::fs::write(&main_c, main).expect("write main.c");
    let exe = dir.join("main");
    run(Command::new("cc")
        .arg("-O1")
        .arg("-I")
        .arg(dir)
        .arg(&main_c)
        .args(&gen)
        .arg("-o")
        .arg(&exe)
        .arg("-llcm"));
    run(Command::new(&exe).args(args))
}
