//! Helpers of the multi-process tests: a bridge process on a udpm URL of its own, and a bus client.
#![allow(dead_code)]

use std::path::PathBuf;
use std::process::{Child, Command, Stdio};
use std::sync::atomic::{AtomicU32, Ordering};
use std::sync::mpsc::Receiver;
use std::time::{Duration, Instant};

use tma_bus::{Lcm, Received};
use tma_lcmtypes::tma::JointTrajectory;
use tma_lcmtypes::Message;

/// The workspace's `models/`.
pub fn models() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../models")
}

/// A udpm URL no other test uses: group and port from the pid, the time and a counter.
pub fn unique_url() -> String {
    static N: AtomicU32 = AtomicU32::new(0);
    let n = N.fetch_add(1, Ordering::Relaxed);
    let nanos = std::time::SystemTime::now()
        .duration_since(std::time::UNIX_EPOCH)
        .map(|d| d.subsec_nanos())
        .unwrap_or(0);
    let seed = std::process::id()
        .wrapping_mul(2654435761)
        .wrapping_add(nanos)
        .wrapping_add(n.wrapping_mul(7919));
    let (x, y) = (1 + (seed >> 8) % 250, 1 + (seed >> 16) % 250);
    let port = 20000 + (seed % 20000);
    format!("udpm://239.255.{x}.{y}:{port}?ttl=0")
}

/// A `tma-sim-bridge` process, killed when dropped.
pub struct BridgeProcess {
    child: Child,
}

impl BridgeProcess {
    /// Starts the bridge on `url` with the workspace's models and `extra` flags.
    pub fn spawn(url: &str, extra: &[&str]) -> Self {
        let child = Command::new(env!("CARGO_BIN_EXE_tma-sim-bridge"))
            .arg("--lcm-url")
            .arg(url)
            .arg("--models")
            .arg(models())
            .args(extra)
            .stdout(Stdio::null())
            .stderr(Stdio::inherit())
            .spawn()
            .expect("spawn tma-sim-bridge");
        BridgeProcess { child }
    }
}

impl Drop for BridgeProcess {
    fn drop(&mut self) {
        let _ = self.child.kill();
        let _ = self.child.wait();
    }
}

/// Generous: the test machine has two loaded cores.
pub const TIMEOUT: Duration = Duration::from_secs(120);

/// Handles traffic until a message on `rx` satisfies `pred` (returned) or `timeout` passes.
pub fn wait_for<M>(
    lcm: &mut Lcm,
    rx: &Receiver<Received<M>>,
    timeout: Duration,
    mut pred: impl FnMut(&M) -> bool,
) -> Option<M> {
    let end = Instant::now() + timeout;
    while Instant::now() < end {
        lcm.handle_timeout(Duration::from_millis(20))
            .expect("handle");
        while let Ok(r) = rx.try_recv() {
            if pred(&r.msg) {
                return Some(r.msg);
            }
        }
    }
    None
}

/// Drops every queued message.
pub fn drain<M>(lcm: &mut Lcm, rx: &Receiver<Received<M>>) {
    while lcm.handle_timeout(Duration::ZERO).unwrap_or(false) {}
    while rx.try_recv().is_ok() {}
}

/// A trajectory message from rows (`start_utime` 0 = now).
pub fn trajectory_msg(
    arm: &str,
    id: i64,
    times: &[f64],
    q: &[Vec<f64>],
    qd: &[Vec<f64>],
) -> JointTrajectory {
    JointTrajectory {
        utime: 0,
        trajectory_id: id,
        arm: arm.into(),
        start_utime: 0,
        num_points: times.len() as i32,
        num_joints: q.first().map_or(0, |r| r.len()) as i32,
        time_s: times.to_vec(),
        position: q.to_vec(),
        velocity: qd.to_vec(),
    }
}

/// The message form of a `tma-cell` trajectory.
pub fn from_cell(arm: &str, id: i64, t: &tma_cell::trajectory::JointTrajectory) -> JointTrajectory {
    let s = t.samples();
    let times: Vec<f64> = s.iter().map(|x| x.t).collect();
    let q: Vec<Vec<f64>> = s.iter().map(|x| x.q.to_vec()).collect();
    let qd: Vec<Vec<f64>> = s.iter().map(|x| x.qd.to_vec()).collect();
    trajectory_msg(arm, id, &times, &q, &qd)
}

/// A smooth rest-to-rest move (cubic) from `a` to `b` in `duration` s, `n` points.
pub fn smooth(
    arm: &str,
    id: i64,
    a: &[f64],
    b: &[f64],
    duration: f64,
    n: usize,
) -> JointTrajectory {
    let (mut times, mut q, mut qd) = (vec![], vec![], vec![]);
    for i in 0..n {
        let s = i as f64 / (n - 1) as f64;
        let (h, dh) = (
            3.0 * s * s - 2.0 * s.powi(3),
            (6.0 * s - 6.0 * s * s) / duration,
        );
        times.push(s * duration);
        q.push(a.iter().zip(b).map(|(x, y)| x + (y - x) * h).collect());
        qd.push(a.iter().zip(b).map(|(x, y)| (y - x) * dh).collect());
    }
    trajectory_msg(arm, id, &times, &q, &qd)
}

/// Publishes `msg` on `channel`.
pub fn send<M: Message>(lcm: &Lcm, channel: &str, msg: &M) {
    lcm.publish(channel, msg).expect("publish");
}

/// Largest absolute difference.
pub fn max_abs_diff(a: &[f64], b: &[f64]) -> f64 {
    a.iter()
        .zip(b)
        .map(|(x, y)| (x - y).abs())
        .fold(0.0, f64::max)
}
