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
#![warn(missing_docs)]

pub mod lcm_log;

use std::collections::HashMap;
use std::os::unix::process::CommandExt;
use std::path::{Path, PathBuf};
use std::process::{Child, Command, Stdio};
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{Arc, Mutex};
use std::thread::JoinHandle;
use std::time::{Duration, Instant};
use tma_bus::Lcm;
use tma_lcmtypes::Message;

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
        "{} is not built: run `cargo build --release --workspace --bins` (scripts/test does)",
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

/// Children of one test, all on one LCM URL; killed on drop.
pub struct Processes {
    url: String,
    logs: PathBuf,
    children: Vec<(String, Child)>,
}

impl Processes {
    /// A new set of processes for `test` on `url`.
    pub fn new(test: &str, url: &str) -> Self {
        Self {
            url: url.to_string(),
            logs: log_dir(test),
            children: Vec::new(),
        }
    }

    /// Starts `binary args…` with `LCM_DEFAULT_URL` and `--lcm-url` set to this test's URL.
    /// `label` names its log files (`label.out`, `label.err`).
    pub fn spawn(&mut self, label: &str, binary: &str, args: &[&str]) -> &mut Child {
        let mut cmd = Command::new(bin(binary));
        cmd.args(args).arg("--lcm-url").arg(&self.url);
        self.start(label, binary, cmd)
    }

    /// Like [`Processes::spawn`], with `dir` as the working directory (a
    /// binary whose files are relative to the repository root, e.g. `tma run`).
    pub fn spawn_in(&mut self, dir: &Path, label: &str, binary: &str, args: &[&str]) -> &mut Child {
        let mut cmd = Command::new(bin(binary));
        cmd.current_dir(dir)
            .args(args)
            .arg("--lcm-url")
            .arg(&self.url);
        self.start(label, binary, cmd)
    }

    /// Starts any `program args…` (e.g. `lcm-logger`) with `LCM_DEFAULT_URL`
    /// set to this test's URL but no `--lcm-url` appended; logs as [`Processes::spawn`].
    pub fn spawn_program(&mut self, label: &str, program: &str, args: &[&str]) -> &mut Child {
        let mut cmd = Command::new(program);
        cmd.args(args);
        self.start(label, program, cmd)
    }

    fn start(&mut self, label: &str, binary: &str, mut cmd: Command) -> &mut Child {
        let out = std::fs::File::create(self.logs.join(format!("{label}.out"))).expect("log file");
        let err = std::fs::File::create(self.logs.join(format!("{label}.err"))).expect("log file");
        cmd.env("LCM_DEFAULT_URL", &self.url)
            .stdin(Stdio::null())
            .stdout(out)
            .stderr(err);
        // SAFETY: prctl is async-signal-safe; it only asks the kernel to
        // SIGTERM the child when this test process dies.
        unsafe {
            cmd.pre_exec(|| {
                libc::prctl(libc::PR_SET_PDEATHSIG, libc::SIGTERM);
                Ok(())
            });
        }
        let child = cmd
            .spawn()
            .unwrap_or_else(|e| panic!("cannot start {binary}: {e}"));
        self.children.push((label.to_string(), child));
        &mut self.children.last_mut().expect("just pushed").1
    }

    /// The child started under `label`.
    pub fn child(&mut self, label: &str) -> Option<&mut Child> {
        self.children
            .iter_mut()
            .find(|(l, _)| l == label)
            .map(|(_, c)| c)
    }

    /// True while the child under `label` has not exited.
    pub fn is_running(&mut self, label: &str) -> bool {
        self.child(label)
            .is_some_and(|c| matches!(c.try_wait(), Ok(None)))
    }

    /// What the child under `label` wrote to stderr so far.
    pub fn stderr_of(&self, label: &str) -> String {
        std::fs::read_to_string(self.logs.join(format!("{label}.err"))).unwrap_or_default()
    }

    /// What the child under `label` wrote to stdout so far.
    pub fn stdout_of(&self, label: &str) -> String {
        std::fs::read_to_string(self.logs.join(format!("{label}.out"))).unwrap_or_default()
    }

    /// Waits up to `timeout` for `label` to exit by itself; returns its exit code.
    pub fn wait_exit(&mut self, label: &str, timeout: Duration) -> Option<i32> {
        let child = self.child(label)?;
        let end = Instant::now() + timeout;
        while Instant::now() < end {
            if let Ok(Some(s)) = child.try_wait() {
                return s.code();
            }
            std::thread::sleep(Duration::from_millis(20));
        }
        None
    }

    /// Sends SIGTERM to `label` and waits up to `timeout` for it to exit; returns its exit code.
    pub fn stop(&mut self, label: &str, timeout: Duration) -> Option<i32> {
        let child = self.child(label)?;
        terminate(child, timeout)
    }
}

fn terminate(child: &mut Child, timeout: Duration) -> Option<i32> {
    if let Ok(Some(s)) = child.try_wait() {
        return s.code();
    }
    // SAFETY: plain kill(2) on our own child's pid.
    unsafe { libc::kill(child.id() as i32, libc::SIGTERM) };
    let end = Instant::now() + timeout;
    while Instant::now() < end {
        if let Ok(Some(s)) = child.try_wait() {
            return s.code();
        }
        std::thread::sleep(Duration::from_millis(20));
    }
    let _ = child.kill();
    child.wait().ok().and_then(|s| s.code())
}

impl Drop for Processes {
    fn drop(&mut self) {
        for (_, c) in self.children.iter_mut() {
            terminate(c, Duration::from_secs(2));
        }
    }
}

/// One recorded message.
#[derive(Clone, Debug)]
pub struct Recorded {
    /// Channel name.
    pub channel: String,
    /// The raw bytes.
    pub data: Vec<u8>,
    /// When it arrived.
    pub at: Instant,
}

/// Records every message on a URL in a background thread.
pub struct Recorder {
    log: Arc<Mutex<Vec<Recorded>>>,
    lcm_url: String,
    stop: Arc<AtomicBool>,
    thread: Option<JoinHandle<()>>,
    publisher: tma_bus::Publisher,
}

impl Recorder {
    /// Starts recording on `url`.
    pub fn start(url: &str) -> Self {
        let mut lcm = Lcm::new(url).unwrap_or_else(|e| panic!("recorder: {e}"));
        let log: Arc<Mutex<Vec<Recorded>>> = Arc::default();
        let l = log.clone();
        lcm.subscribe_raw(".*", move |ch, data, _| {
            l.lock().expect("recorder lock").push(Recorded {
                channel: ch.to_string(),
                data: data.to_vec(),
                at: Instant::now(),
            })
        })
        .expect("subscribe all");
        let publisher = lcm.publisher();
        let stop = Arc::new(AtomicBool::new(false));
        let s = stop.clone();
        let thread = std::thread::spawn(move || {
            while !s.load(Ordering::Relaxed) {
                if lcm.handle_timeout(Duration::from_millis(20)).is_err() {
                    return;
                }
            }
        });
        Self {
            log,
            lcm_url: url.to_string(),
            stop,
            thread: Some(thread),
            publisher,
        }
    }

    /// The URL recorded.
    pub fn url(&self) -> &str {
        &self.lcm_url
    }

    /// Publishes on the recorded bus (typed).
    pub fn publish<M: Message>(&self, channel: &str, msg: &M) {
        self.publisher
            .publish(channel, msg)
            .unwrap_or_else(|e| panic!("publish: {e}"))
    }

    /// Publishes raw bytes on the recorded bus.
    pub fn publish_raw(&self, channel: &str, data: &[u8]) {
        self.publisher
            .publish_raw(channel, data)
            .unwrap_or_else(|e| panic!("publish: {e}"))
    }

    /// Every message of `channel` decoded as `M` so far (undecodable ones skipped).
    pub fn decoded<M: Message>(&self, channel: &str) -> Vec<M> {
        let log = self.log.lock().expect("recorder lock");
        log.iter()
            .filter(|r| r.channel == channel)
            .filter_map(|r| M::decode(&r.data).ok())
            .collect()
    }

    /// How many messages each channel carried so far.
    pub fn counts(&self) -> HashMap<String, usize> {
        let mut m = HashMap::new();
        for r in self.log.lock().expect("recorder lock").iter() {
            *m.entry(r.channel.clone()).or_insert(0) += 1;
        }
        m
    }

    /// A copy of everything recorded so far.
    pub fn all(&self) -> Vec<Recorded> {
        self.log.lock().expect("recorder lock").clone()
    }

    /// Waits until a message on `channel` decodes as `M` and satisfies `pred`; returns it.
    pub fn wait_for<M: Message>(
        &self,
        channel: &str,
        timeout: Duration,
        pred: impl Fn(&M) -> bool,
    ) -> Option<M> {
        let end = Instant::now() + timeout;
        loop {
            if let Some(m) = self.decoded::<M>(channel).into_iter().find(|m| pred(m)) {
                return Some(m);
            }
            if Instant::now() >= end {
                return None;
            }
            std::thread::sleep(Duration::from_millis(20));
        }
    }

    /// Waits for a heartbeat of the process named `name` with state `state` (any state if `None`).
    pub fn wait_heartbeat(&self, name: &str, state: Option<&str>, timeout: Duration) -> bool {
        self.wait_for::<tma_lcmtypes::tma::Heartbeat>(
            tma_lcmtypes::channels::HEARTBEAT,
            timeout,
            |h| h.name == name && state.is_none_or(|s| h.state == s),
        )
        .is_some()
    }
}

impl Drop for Recorder {
    fn drop(&mut self) {
        self.stop.store(true, Ordering::Relaxed);
        if let Some(t) = self.thread.take() {
            let _ = t.join();
        }
    }
}
