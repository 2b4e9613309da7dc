//! The multi-process harness of these tests: a udpm URL per test, this
//! crate's binaries spawned on it (killed on drop, and with the test process
//! through `PR_SET_PDEATHSIG`), and a recorder of everything on the bus.
//! A local equivalent of `tma-integration-tests`' harness, using
//! `CARGO_BIN_EXE_*` paths instead of looking binaries up by name.
#![allow(dead_code)]

use std::os::unix::process::CommandExt;
use std::path::PathBuf;
use std::process::{Child, Command, Stdio};
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{Arc, Mutex};
use std::thread::JoinHandle;
use std::time::{Duration, Instant};
use tma_bus::Lcm;
use tma_lcmtypes::drake::LcmtIiwaCommand;
use tma_lcmtypes::Message;

/// A udpm URL no other test uses: a random group in 239.255.0.0/16 and port.
pub fn unique_url() -> String {
    let mut seed = [0u8; 8];
    let ok = std::fs::File::open("/dev/urandom")
        .and_then(|mut f| std::io::Read::read_exact(&mut f, &mut seed))
        .is_ok();
    let x = if ok {
        u64::from_le_bytes(seed)
    } else {
        std::process::id() as u64 ^ Instant::now().elapsed().as_nanos() as u64
    };
    let group = format!("239.255.{}.{}", (x >> 8) & 0xff, (x & 0xfe) | 1);
    let port = 20000 + (x >> 16) % 30000;
    format!("udpm://{group}:{port}?ttl=0")
}

/// Children of one test; killed on drop.
pub struct Procs {
    pub url: String,
    pub logs: PathBuf,
    children: Vec<(String, Child)>,
}

impl Procs {
    pub fn new(test: &str) -> Procs {
        let url = unique_url();
        let logs = std::env::temp_dir().join(format!("tma-hw-{test}-{}", std::process::id()));
        std::fs::create_dir_all(&logs).expect("temp dir");
        Procs {
            url,
            logs,
            children: Vec::new(),
        }
    }

    /// Starts `exe args… --lcm-url URL` (unless `lcm` is false), output in `label.{out,err}`.
    pub fn spawn(&mut self, label: &str, exe: &str, args: &[&str], lcm: bool) -> &mut Child {
        let out = std::fs::File::create(self.logs.join(format!("{label}.out"))).expect("log");
        let err = std::fs::File::create(self.logs.join(format!("{label}.err"))).expect("log");
        let mut cmd = Command::new(exe);
        cmd.args(args);
        if lcm {
            cmd.arg("--lcm-url").arg(&self.url);
        }
        cmd.stdin(Stdio::null()).stdout(out).stderr(err);
        // SAFETY: prctl is async-signal-safe; it asks the kernel to end the child with us.
        unsafe {
            cmd.pre_exec(|| {
                libc::prctl(libc::PR_SET_PDEATHSIG, libc::SIGTERM);
                Ok(())
            });
        }
        let child = cmd
            .spawn()
            .unwrap_or_else(|e| panic!("cannot start {exe}: {e}"));
        self.children.push((label.to_string(), child));
        &mut self.children.last_mut().expect("pushed").1
    }

    pub fn child(&mut self, label: &str) -> &mut Child {
        &mut self
            .children
            .iter_mut()
            .find(|(l, _)| l == label)
            .expect("spawned")
            .1
    }

    pub fn running(&mut self, label: &str) -> bool {
        matches!(self.child(label).try_wait(), Ok(None))
    }

    pub fn stderr(&self, label: &str) -> String {
        std::fs::read_to_string(self.logs.join(format!("{label}.err"))).unwrap_or_default()
    }

    pub fn stdout(&self, label: &str) -> String {
        std::fs::read_to_string(self.logs.join(format!("{label}.out"))).unwrap_or_default()
    }

    /// Sends `sig` to the child (SIGSTOP / SIGCONT to pause a driver).
    pub fn signal(&mut self, label: &str, sig: i32) {
        let pid = self.child(label).id() as i32;
        // SAFETY: kill(2) on our own child.
        unsafe { libc::kill(pid, sig) };
    }
}

impl Drop for Procs {
    fn drop(&mut self) {
        for (_, c) in &mut self.children {
            // SAFETY: kill(2) on our own children; SIGCONT first in case one is stopped.
            unsafe {
                libc::kill(c.id() as i32, libc::SIGCONT);
                libc::kill(c.id() as i32, libc::SIGTERM);
            }
        }
        let end = Instant::now() + Duration::from_secs(3);
        for (_, c) in &mut self.children {
            while Instant::now() < end && matches!(c.try_wait(), Ok(None)) {
                std::thread::sleep(Duration::from_millis(20));
            }
            let _ = c.kill();
            let _ = c.wait();
        }
        if std::thread::panicking() {
            eprintln!("logs of the failed test: {}", self.logs.display());
        }
    }
}

/// One recorded message.
#[derive(Clone)]
pub struct Rec {
    pub channel: String,
    pub data: Vec<u8>,
}

/// Records every message on a URL in a background thread.
pub struct Recorder {
    msgs: Arc<Mutex<Vec<Rec>>>,
    stop: Arc<AtomicBool>,
    thread: Option<JoinHandle<()>>,
}

impl Recorder {
    pub fn start(url: &str) -> Recorder {
        let msgs = Arc::new(Mutex::new(Vec::new()));
        let stop = Arc::new(AtomicBool::new(false));
        let (m, s, u) = (msgs.clone(), stop.clone(), url.to_string());
        let (ready_tx, ready_rx) = std::sync::mpsc::channel();
        let thread = std::thread::spawn(move || {
            let mut lcm = Lcm::new(&u).expect("open LCM");
            lcm.subscribe_raw(".*", move |ch, data, _| {
                m.lock().unwrap().push(Rec {
                    channel: ch.to_string(),
                    data: data.to_vec(),
                });
            })
            .expect("subscribe");
            let _ = ready_tx.send(());
            while !s.load(Ordering::Relaxed) {
                let _ = lcm.handle_timeout(Duration::from_millis(50));
            }
        });
        ready_rx
            .recv_timeout(Duration::from_secs(10))
            .expect("recorder up");
        Recorder {
            msgs,
            stop,
            thread: Some(thread),
        }
    }

    /// Every message of type `M` on `channel` so far.
    pub fn all<M: Message>(&self, channel: &str) -> Vec<M> {
        let msgs = self.msgs.lock().unwrap();
        msgs.iter()
            .filter(|r| r.channel == channel)
            .filter_map(|r| M::decode(&r.data).ok())
            .collect()
    }

    /// Waits up to `timeout` for a message on `channel` that `pred` accepts
    /// (looking at everything recorded from index `from` of that channel).
    pub fn wait<M: Message>(
        &self,
        channel: &str,
        timeout: Duration,
        pred: impl Fn(&M) -> bool,
    ) -> Option<M> {
        let end = Instant::now() + timeout;
        let mut seen = 0;
        loop {
            // Copy out what is new, so `pred` may look at the recorder itself.
            let fresh: Vec<Vec<u8>> = {
                let msgs = self.msgs.lock().unwrap();
                let on: Vec<&Rec> = msgs.iter().filter(|r| r.channel == channel).collect();
                let new = on[seen.min(on.len())..]
                    .iter()
                    .map(|r| r.data.clone())
                    .collect();
                seen = on.len();
                new
            };
            for data in fresh {
                if let Ok(m) = M::decode(&data) {
                    if pred(&m) {
                        return Some(m);
                    }
                }
            }
            if Instant::now() >= end {
                return None;
            }
            std::thread::sleep(Duration::from_millis(10));
        }
    }

    /// How many messages arrived on `channel`.
    pub fn count(&self, channel: &str) -> usize {
        self.msgs
            .lock()
            .unwrap()
            .iter()
            .filter(|r| r.channel == channel)
            .count()
    }

    /// Forgets everything recorded (to look only at what comes next).
    pub fn clear(&self) {
        self.msgs.lock().unwrap().clear();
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

/// A publisher for the test itself.
pub fn bus(url: &str) -> Lcm {
    Lcm::new(url).expect("open LCM")
}

/// Asserts that no two consecutive commands move a joint more than the
/// bridge's default per-cycle bound (velocity limit × 7.5 ms), and that
/// their driver times increase.
pub fn assert_no_jumps(cmds: &[LcmtIiwaCommand]) {
    let step = tma_hw_bridge::limits::JointLimits::iiwa14()
        .velocity
        .map(|v| v * 0.0075);
    for w in cmds.windows(2) {
        for (j, (a, b)) in w[0]
            .joint_position
            .iter()
            .zip(&w[1].joint_position)
            .enumerate()
        {
            let d = (b - a).abs();
            assert!(
                d <= step[j % 7] + 1e-12,
                "joint {j} jumped {d} rad between commands"
            );
        }
        assert!(
            w[1].utime > w[0].utime,
            "one command per status, in driver time"
        );
    }
}

/// Starts `tma-robotiq-emu --bind 127.0.0.1:0 args…` as `label` and returns
/// the address it printed.
pub fn spawn_gripper_emu(p: &mut Procs, label: &str, args: &[&str]) -> String {
    let mut a = vec!["--bind", "127.0.0.1:0"];
    a.extend_from_slice(args);
    p.spawn(label, env!("CARGO_BIN_EXE_tma-robotiq-emu"), &a, false);
    let end = Instant::now() + Duration::from_secs(30);
    loop {
        let out = p.stdout(label);
        if let Some(addr) = out.lines().find_map(|l| l.strip_prefix("listening on ")) {
            return addr.to_string();
        }
        assert!(
            Instant::now() < end,
            "{label} did not start: {}",
            p.stderr(label)
        );
        std::thread::sleep(Duration::from_millis(20));
    }
}
