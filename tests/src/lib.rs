//! The multi-process test harness.
//!
//! * [`unique_url`]: an LCM udpm URL of its own per test (random multicast
//!   group and port), so tests run in parallel without crosstalk.
//! * [`Processes`]: spawns the built `tma-…` binaries on that URL with their
//!   output in a log folder, and kills every child on drop (also when the test
//!   fails; children also die with the test process via `PR_SET_PDEATHSIG`).
//! * [`Recorder`]: records every message on the URL in a background thread,
//!   and waits for heartbeats or any message a test expects.
//! * [`lcm_log`]: reads the log files `lcm-logger` writes.
//! * [`cell_tasks`]: the GMP process tests' task requests and planner processes.
//! * [`hw`]: what the hardware bridge's tests share (emulated gripper,
//!   trajectories, the per-cycle jump check).
//! * [`moves`]: smooth joint-space moves to send, and joint differences.
//! * [`sim`]: the sim bridge on a test's URL, for its process tests.
//! * [`realtime`]: the lock that runs real-time tests one at a time.
#![warn(missing_docs)]

pub mod cell_tasks;
pub mod hw;
pub mod lcm_log;
pub mod moves;
mod processes;
pub mod realtime;
mod recorder;
pub mod sim;

pub use processes::Processes;
pub use recorder::{Recorded, Recorder};

use std::path::PathBuf;
use std::time::Instant;

/// The folder holding the built binaries: `TMA_BIN_DIR`, else the profile
/// folder this test executable was built into (`target/<profile>/deps/..`).
pub fn bin_dir() -> PathBuf {
    if let Some(d) = std::env::var_os("TMA_BIN_DIR") {
        return PathBuf::from(d);
    }
    let exe = std::env::current_exe().expect("the test knows its own path");
    let deps = exe
        .parent()
        .expect("test executables live in target/<profile>/deps");
    deps.parent().unwrap_or(deps).to_path_buf()
}

/// The path of one built binary; panics with the build command when missing.
pub fn bin(name: &str) -> PathBuf {
    let p = bin_dir().join(name);
    assert!(
        p.exists(),
        "{} is not built: build it in this test's profile first \
         (`cargo build -p PACKAGE --bins`; scripts/test builds every binary)",
        p.display()
    );
    p
}

/// A udpm URL no other test uses: a random group in 239.255.0.0/16 and a random port.
pub fn unique_url() -> String {
    let mut seed = [0u8; 4];
    // /dev/urandom is always there on Linux; fall back to time and pid.
    let r = std::fs::File::open("/dev/urandom")
        .and_then(|mut f| std::io::Read::read_exact(&mut f, &mut seed));
    let x = if r.is_ok() {
        u32::from_le_bytes(seed)
    } else {
        std::process::id() ^ Instant::now().elapsed().subsec_nanos()
    };
    let group = format!("239.255.{}.{}", (x >> 8) & 0xff, (x & 0xfe) | 1);
    let port = 20000 + (x >> 16) % 30000;
    format!("udpm://{group}:{port}?ttl=0")
}

/// A folder for one test's logs, under the system temp dir.
pub fn log_dir(test: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("tma-it-{}-{}", test, std::process::id()));
    std::fs::create_dir_all(&d).expect("temp dir writable");
    d
}
