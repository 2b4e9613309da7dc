//! [`Processes`]: the children of one test on its LCM URL, each with its
//! output in a log folder, all killed when the test ends (passed or failed).

use crate::binaries::{bin, log_dir};
use std::os::unix::process::CommandExt;
use std::path::{Path, PathBuf};
use std::process::{Child, Command, Stdio};
use std::time::{Duration, Instant};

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
            .env("TMA_KEY_FILE", crate::signing::key_file())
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
        ask_to_end(child);
        end_by(child, Instant::now() + timeout)
    }

    /// Sends `signal` to the child under `label`: `SIGSTOP`/`SIGCONT` pause
    /// and resume it (a driver falling silent), `SIGKILL` crashes it.
    pub fn signal(&mut self, label: &str, signal: i32) {
        let child = self
            .child(label)
            .unwrap_or_else(|| panic!("no child labelled {label}"));
        // SAFETY: plain kill(2) on our own child's pid.
        unsafe { libc::kill(child.id() as i32, signal) };
    }
}

/// SIGTERM to a running child, after a SIGCONT in case it is stopped.
fn ask_to_end(child: &mut Child) {
    if let Ok(None) = child.try_wait() {
        // SAFETY: plain kill(2) on our own child's pid.
        unsafe {
            libc::kill(child.id() as i32, libc::SIGCONT);
            libc::kill(child.id() as i32, libc::SIGTERM);
        }
    }
}

/// Waits until `end` for `child` to exit, then kills it; returns its exit code.
fn end_by(child: &mut Child, end: Instant) -> Option<i32> {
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
    /// Every child is asked to end at once and given 2 s together, then killed.
    fn drop(&mut self) {
        for (_, c) in self.children.iter_mut() {
            ask_to_end(c);
        }
        let end = Instant::now() + Duration::from_secs(2);
        for (_, c) in self.children.iter_mut() {
            end_by(c, end);
        }
        if std::thread::panicking() {
            eprintln!("logs of the failed test: {}", self.logs.display());
        }
    }
}
