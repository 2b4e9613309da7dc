//! A cell started by `tma launch` from a variant of `launch/cell.toml`, and
//! tasks sent to it by `tma run --attach` (the kill, fuzz and flood tests).

use crate::{Processes, Recorder};
use serde_json::Value;
use std::path::{Path, PathBuf};
use std::time::Duration;

/// The repository root (where `tma launch` and `tma run` find `models/`).
pub fn root() -> PathBuf {
    PathBuf::from(concat!(env!("CARGO_MANIFEST_DIR"), "/.."))
}

/// `launch/cell.toml` with each `(from, to)` of `edits` replaced, written
/// as `dir/name`; panics if a `from` is not in it.
pub fn variant(dir: &Path, name: &str, edits: &[(&str, &str)]) -> PathBuf {
    let mut changed =
        std::fs::read_to_string(root().join("launch/cell.toml")).expect("launch/cell.toml");
    for (from, to) in edits {
        assert!(changed.contains(from), "launch/cell.toml has no {from}");
        changed = changed.replace(from, to);
    }
    let p = dir.join(name);
    std::fs::write(&p, changed).expect("write the launch file");
    p
}

/// `tma launch FILE` as `launch` among `procs`, in the repository root;
/// returns once its sim bridge says `ready`.
pub fn launch(procs: &mut Processes, bus: &Recorder, file: &Path) {
    let f = file.display().to_string();
    procs.spawn_in(&root(), "launch", "tma", &["launch", &f]);
    assert!(
        bus.wait_heartbeat("sim-bridge", Some("ready"), Duration::from_secs(60)),
        "the cell did not come up: {}",
        procs.stderr_of("launch")
    );
}

/// Starts `tma run --attach --launch FILE args…` as `label`.
pub fn send(procs: &mut Processes, file: &Path, label: &str, args: &[&str]) {
    let f = file.display().to_string();
    let mut a = vec!["run", "--attach", "--launch", &f];
    a.extend_from_slice(args);
    procs.spawn_in(&root(), label, "tma", &a);
}

/// `label`'s exit code and the JSON report of its last line.
pub fn report(procs: &mut Processes, label: &str, timeout: Duration) -> (Option<i32>, Value) {
    let code = procs.wait_exit(label, timeout);
    let r = procs
        .stdout_of(label)
        .lines()
        .last()
        .and_then(|l| serde_json::from_str(l).ok())
        .unwrap_or_else(|| {
            panic!(
                "{label}: no JSON line (exit {code:?}): {}",
                procs.stderr_of(label)
            )
        });
    (code, r)
}
