//! Where the built binaries and a test's logs are, and a bus URL of its own per test.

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
