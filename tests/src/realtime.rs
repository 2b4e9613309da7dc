//! [`one_at_a_time`]: real-time tests (the emulated driver, the sim bridge at
//! `--speed 1.0`, the rehearsal of the whole cell) judge timing, so they do
//! not run beside each other: each holds this lock, a `flock` on one file in
//! the temporary folder, across threads and test binaries alike.

use std::fs::File;
use std::os::fd::AsRawFd;

/// Held while a real-time test runs; the lock goes with the file when dropped.
pub struct RealTime {
    _file: File,
}

/// Waits until no other real-time test runs, then holds the lock.
pub fn one_at_a_time() -> RealTime {
    let path = std::env::temp_dir().join("tma-rs-realtime-tests.lock");
    let file = File::create(&path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    // SAFETY: flock on a file descriptor this function owns; blocks until granted.
    let rc = unsafe { libc::flock(file.as_raw_fd(), libc::LOCK_EX) };
    assert_eq!(rc, 0, "flock {}", path.display());
    RealTime { _file: file }
}
