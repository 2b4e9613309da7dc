//! `tma launch`: starts every process of the cell from a launch file,
//! supervises them and stops them all cleanly — what roslaunch is to a ROS cell.
//!
//! A launch file (TOML) names the LCM URL, the bridge (`sim` | `hw`) and the
//! processes; a process with `bridge = "…"` starts only with that bridge, so
//! one file serves the simulated and the real cell. Each child gets the URL
//! as `--lcm-url` and `LCM_DEFAULT_URL`; its output lines are prefixed with its
//! name. A child that dies is reported and, with `restart = true`, restarted
//! (at most `max_restarts` times). A process with `ready = true` (a bridge)
//! counts as up only once its heartbeat says `ready`
//! ([`tma_wire::readiness`]): `tma run` waits for it before it sends a task,
//! `tma launch` prints when the cell is ready ([`crate::cell_ready`]).

use serde::Deserialize;
use std::io::{BufRead, BufReader};
use std::path::{Path, PathBuf};
use std::process::{Child, Command, Stdio};
use std::time::{Duration, Instant};

/// The launch file.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LaunchFile {
    /// LCM URL for every process.
    pub lcm_url: Option<String>,
    /// Which bridge to start: `sim` or `hw`.
    #[serde(default = "default_bridge")]
    pub bridge: String,
    /// The processes.
    #[serde(rename = "process", default)]
    pub processes: Vec<ProcessSpec>,
}

fn default_bridge() -> String {
    "sim".into()
}

/// One process of a launch file.
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ProcessSpec {
    /// Name in logs and reports (unique).
    pub name: String,
    /// Binary: a name looked up next to `tma`, then on PATH, or a path.
    pub bin: String,
    /// Arguments.
    #[serde(default)]
    pub args: Vec<String>,
    /// Start only with this bridge.
    pub bridge: Option<String>,
    /// Restart when it exits.
    #[serde(default)]
    pub restart: bool,
    /// At most this many restarts.
    #[serde(default = "default_max_restarts")]
    pub max_restarts: u32,
    /// Wait for its heartbeat to say `ready` (it takes trajectories) before
    /// the cell counts as ready: set on the bridges.
    #[serde(default)]
    pub ready: bool,
}

fn default_max_restarts() -> u32 {
    3
}

/// Why a launch could not start.
#[derive(Debug, thiserror::Error)]
pub enum LaunchError {
    /// The file could not be read.
    #[error("launch file {path}: {source}")]
    Read {
        /// The file.
        path: PathBuf,
        /// The I/O error.
        source: std::io::Error,
    },
    /// The file is not a valid launch file.
    #[error("launch file {path}: {message}")]
    Parse {
        /// The file.
        path: PathBuf,
        /// What the TOML parser said (with line and field).
        message: String,
    },
    /// A value is wrong.
    #[error("launch file {path}: field {field}: {message}")]
    Invalid {
        /// The file.
        path: PathBuf,
        /// The field.
        field: String,
        /// What was expected.
        message: String,
    },
    /// A binary could not be started.
    #[error("process {name}: cannot start {bin}: {source}")]
    Spawn {
        /// The process name.
        name: String,
        /// The binary.
        bin: String,
        /// The OS error.
        source: std::io::Error,
    },
}

impl LaunchFile {
    /// Reads and checks a launch file.
    pub fn load(path: &Path) -> Result<Self, LaunchError> {
        let text = std::fs::read_to_string(path).map_err(|source| LaunchError::Read {
            path: path.into(),
            source,
        })?;
        let file: LaunchFile = toml::from_str(&text).map_err(|e| LaunchError::Parse {
            path: path.into(),
            message: e.to_string(),
        })?;
        let invalid = |field: String, message: String| LaunchError::Invalid {
            path: path.into(),
            field,
            message,
        };
        check_bridge(&file.bridge).map_err(|m| invalid("bridge".into(), m))?;
        for (i, p) in file.processes.iter().enumerate() {
            if let Some(b) = &p.bridge {
                check_bridge(b).map_err(|m| invalid(format!("process[{i}].bridge"), m))?;
            }
            if file.processes[..i].iter().any(|q| q.name == p.name) {
                return Err(invalid(
                    format!("process[{i}].name"),
                    format!("{:?} is used twice", p.name),
                ));
            }
        }
        Ok(file)
    }

    /// The processes that start with `bridge`.
    pub fn selected(&self, bridge: &str) -> Vec<ProcessSpec> {
        self.processes
            .iter()
            .filter(|p| p.bridge.as_deref().is_none_or(|b| b == bridge))
            .cloned()
            .collect()
    }
}

/// The names of `specs` that must be seen alive, and of those that must also
/// say `ready` in their heartbeat (`ready = true`): what `tma run` waits for
/// and `tma launch` reports.
pub fn expected_names(specs: &[ProcessSpec]) -> (Vec<String>, Vec<String>) {
    let all = specs.iter().map(|p| p.name.clone()).collect();
    let ready = specs
        .iter()
        .filter(|p| p.ready)
        .map(|p| p.name.clone())
        .collect();
    (all, ready)
}

fn check_bridge(b: &str) -> Result<(), String> {
    match b {
        "sim" | "hw" => Ok(()),
        other => Err(format!("expected \"sim\" or \"hw\", got {other:?}")),
    }
}

/// Finds a binary: a path as given, else next to the running executable, else on PATH.
pub fn find_binary(bin: &str) -> PathBuf {
    let p = Path::new(bin);
    if p.components().count() > 1 {
        return p.to_path_buf();
    }
    if let Some(dir) = std::env::current_exe()
        .ok()
        .and_then(|e| e.parent().map(Path::to_path_buf))
    {
        let candidate = dir.join(bin);
        if candidate.exists() {
            return candidate;
        }
    }
    p.to_path_buf()
}

struct Running {
    spec: ProcessSpec,
    child: Option<Child>,
    restarts: u32,
}

/// A launched cell: its children and their supervision.
pub struct Launch {
    url: String,
    procs: Vec<Running>,
}

impl Launch {
    /// Starts every selected process on `url`.
    pub fn start(specs: Vec<ProcessSpec>, url: &str) -> Result<Self, LaunchError> {
        let mut launch = Launch {
            url: url.to_string(),
            procs: Vec::new(),
        };
        for spec in specs {
            let child = spawn(&spec, url)?;
            tracing::info!(process = %spec.name, pid = child.id(), "started");
            launch.procs.push(Running {
                spec,
                child: Some(child),
                restarts: 0,
            });
        }
        Ok(launch)
    }

    /// Names of the processes still running.
    pub fn running(&mut self) -> Vec<String> {
        let mut names = Vec::new();
        for r in self.procs.iter_mut() {
            if r.child
                .as_mut()
                .is_some_and(|c| matches!(c.try_wait(), Ok(None)))
            {
                names.push(r.spec.name.clone());
            }
        }
        names
    }

    /// Reports children that exited and restarts those that should be; returns
    /// the names of processes that died for good in this call.
    pub fn supervise(&mut self) -> Vec<String> {
        let mut dead = Vec::new();
        for r in self.procs.iter_mut() {
            let Some(child) = r.child.as_mut() else {
                continue;
            };
            let Ok(Some(status)) = child.try_wait() else {
                continue;
            };
            r.child = None;
            if r.spec.restart && r.restarts < r.spec.max_restarts {
                r.restarts += 1;
                tracing::warn!(process = %r.spec.name, %status, restart = r.restarts, "exited; restarting");
                match spawn(&r.spec, &self.url) {
                    Ok(c) => r.child = Some(c),
                    Err(e) => {
                        tracing::error!(error = %e, "restart failed");
                        dead.push(r.spec.name.clone());
                    }
                }
            } else {
                tracing::error!(process = %r.spec.name, %status, "exited");
                dead.push(r.spec.name.clone());
            }
        }
        dead
    }

    /// SIGTERM to every child, then SIGKILL to those still there after `grace`.
    pub fn stop(&mut self, grace: Duration) {
        for r in self.procs.iter_mut() {
            if let Some(c) = r.child.as_mut() {
                // SAFETY: kill(2) on our own child's pid.
                unsafe { libc::kill(c.id() as i32, libc::SIGTERM) };
            }
        }
        let end = Instant::now() + grace;
        for r in self.procs.iter_mut() {
            let Some(c) = r.child.as_mut() else { continue };
            while Instant::now() < end {
                if let Ok(Some(_)) = c.try_wait() {
                    break;
                }
                std::thread::sleep(Duration::from_millis(20));
            }
            if let Ok(None) = c.try_wait() {
                tracing::warn!(process = %r.spec.name, "did not stop in time; killed");
                let _ = c.kill();
            }
            let _ = c.wait();
            r.child = None;
        }
    }
}

impl Drop for Launch {
    fn drop(&mut self) {
        self.stop(Duration::from_secs(3));
    }
}

fn spawn(spec: &ProcessSpec, url: &str) -> Result<Child, LaunchError> {
    let bin = find_binary(&spec.bin);
    let mut cmd = Command::new(&bin);
    cmd.args(&spec.args)
        .arg("--lcm-url")
        .arg(url)
        .arg("--name")
        .arg(&spec.name)
        .env("LCM_DEFAULT_URL", url)
        .stdin(Stdio::null())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped());
    let mut child = cmd.spawn().map_err(|source| LaunchError::Spawn {
        name: spec.name.clone(),
        bin: bin.display().to_string(),
        source,
    })?;
    if let Some(out) = child.stdout.take() {
        forward(spec.name.clone(), out);
    }
    if let Some(err) = child.stderr.take() {
        forward(spec.name.clone(), err);
    }
    Ok(child)
}

/// Copies a child's output to our stderr, each line prefixed with its name.
fn forward(name: String, stream: impl std::io::Read + Send + 'static) {
    std::thread::spawn(move || {
        for line in BufReader::new(stream).lines().map_while(Result::ok) {
            eprintln!("[{name}] {line}");
        }
    });
}

#[cfg(test)]
mod tests {
    use super::*;

    fn write(text: &str) -> PathBuf {
        let p = std::env::temp_dir().join(format!(
            "tma-launch-{}-{}.toml",
            std::process::id(),
            text.len()
        ));
        std::fs::write(&p, text).unwrap();
        p
    }

    #[test]
    fn the_project_launch_file_swaps_only_the_bridge() {
        let f = LaunchFile::load(Path::new(concat!(
            env!("CARGO_MANIFEST_DIR"),
            "/../../launch/cell.toml"
        )))
        .unwrap();
        let sim: Vec<_> = f.selected("sim").into_iter().map(|p| p.name).collect();
        let hw: Vec<_> = f.selected("hw").into_iter().map(|p| p.name).collect();
        assert!(sim.contains(&"sim-bridge".to_string()) && !sim.contains(&"hw-bridge".to_string()));
        assert!(hw.contains(&"hw-bridge".to_string()) && !hw.contains(&"sim-bridge".to_string()));
        let planners = |v: &[String]| {
            v.iter()
                .filter(|n| !n.ends_with("bridge"))
                .cloned()
                .collect::<Vec<_>>()
        };
        assert_eq!(planners(&sim), planners(&hw));
        // Only the bridges are waited for until they say `ready`.
        let ready: Vec<_> = f
            .processes
            .iter()
            .filter(|p| p.ready)
            .map(|p| p.name.as_str())
            .collect();
        assert_eq!(ready, ["sim-bridge", "hw-bridge"]);
    }

    #[test]
    fn bad_files_name_the_field() {
        let e = LaunchFile::load(&write("bridge = \"moon\"\n"))
            .unwrap_err()
            .to_string();
        assert!(e.contains("field bridge") && e.contains("moon"), "{e}");
        let e = LaunchFile::load(&write(
            "[[process]]\nname = \"a\"\nbin = \"x\"\n[[process]]\nname = \"a\"\nbin = \"y\"\n",
        ))
        .unwrap_err()
        .to_string();
        assert!(e.contains("process[1].name"), "{e}");
        let e = LaunchFile::load(&write("[[process]]\nname = \"a\"\n"))
            .unwrap_err()
            .to_string();
        assert!(e.contains("bin"), "{e}");
    }

    #[test]
    fn a_dead_child_is_reported_and_restarted_up_to_its_limit() {
        let spec = ProcessSpec {
            name: "quitter".into(),
            bin: "/bin/sh".into(),
            args: vec!["-c".into(), "exit 3".into(), "sh".into()],
            bridge: None,
            restart: true,
            max_restarts: 2,
            ready: false,
        };
        let mut l = Launch::start(vec![spec], "memq://").unwrap();
        let mut dead = Vec::new();
        let end = Instant::now() + Duration::from_secs(10);
        while dead.is_empty() && Instant::now() < end {
            dead = l.supervise();
            std::thread::sleep(Duration::from_millis(20));
        }
        assert_eq!(dead, vec!["quitter".to_string()]);
        assert_eq!(l.procs[0].restarts, 2);
    }

    #[test]
    fn stop_ends_every_child() {
        // sh ignores the extra --lcm-url/--name arguments the launcher appends.
        let spec = ProcessSpec {
            name: "sleeper".into(),
            bin: "/bin/sh".into(),
            args: vec!["-c".into(), "sleep 30".into(), "sh".into()],
            bridge: None,
            restart: false,
            max_restarts: 0,
            ready: false,
        };
        let mut l = Launch::start(vec![spec], "memq://").unwrap();
        assert_eq!(l.running(), vec!["sleeper".to_string()]);
        let t = Instant::now();
        l.stop(Duration::from_secs(5));
        assert!(l.running().is_empty());
        assert!(t.elapsed() < Duration::from_secs(5));
    }
}
