//! The tests' cell key and the signing of the commands a test publishes, as
//! `tma run` and the GMP sign theirs (`tma_auth`): every child the harness
//! starts reads the same key file (`TMA_KEY_FILE`).

use crate::Recorder;
use std::path::{Path, PathBuf};
use std::sync::OnceLock;
use std::time::{Duration, Instant};
use tma_auth::{Key, Signed, Signer};
use tma_lcmtypes::tma::{ArmStatus, Estop, GripperCommand, Heartbeat, JointTrajectory, TaskRequest};
use tma_lcmtypes::{channels, Message};

/// How long a command waits for its addressee's session to be heard.
pub const SESSION_WAIT: Duration = Duration::from_secs(5);

/// The key file of this test process (made once, mode 600).
pub fn key_file() -> &'static Path {
    static PATH: OnceLock<PathBuf> = OnceLock::new();
    PATH.get_or_init(|| {
        let p = std::env::temp_dir()
            .join(format!("tma-test-key-{}", std::process::id()))
            .join("cell.key");
        Key::write_new(&p, true).unwrap_or_else(|e| panic!("test key: {e}"));
        p
    })
}

/// The test key.
pub fn key() -> Key {
    Key::load(key_file()).unwrap_or_else(|e| panic!("test key: {e}"))
}

/// The harness's signer (sender `test-harness`).
pub fn signer() -> &'static Signer {
    static S: OnceLock<Signer> = OnceLock::new();
    S.get_or_init(|| Signer::new(key(), "test-harness"))
}

/// The latest session of `arm`'s bridge in its `ARM_STATUS_<ARM>`.
pub fn bridge_session(bus: &Recorder, arm: &str) -> Option<i64> {
    let ch = channels::arm_status(arm);
    bus.latest(|r| {
        (r.channel == ch)
            .then(|| ArmStatus::decode(&r.data).ok())
            .flatten()
            .map(|s| s.session)
    })
}

/// The latest sessions of every bridge heard (one per distinct `ARM_STATUS` session).
fn bridge_sessions(bus: &Recorder) -> Vec<i64> {
    let mut out: Vec<i64> = channels::ARMS
        .iter()
        .filter_map(|a| bridge_session(bus, a))
        .filter(|s| *s != 0)
        .collect();
    out.sort();
    out.dedup();
    out
}

/// The latest session of a process whose name contains `part`.
pub fn process_session(bus: &Recorder, part: &str) -> Option<i64> {
    bus.latest(|r| {
        (r.channel == channels::HEARTBEAT)
            .then(|| Heartbeat::decode(&r.data).ok())
            .flatten()
            .filter(|h| h.name.contains(part) && h.session != 0)
            .map(|h| h.session)
    })
}

/// Waits up to [`SESSION_WAIT`] for `find` to say something.
fn wait_for<T>(mut find: impl FnMut() -> Option<T>) -> Option<T> {
    let end = Instant::now() + SESSION_WAIT;
    loop {
        if let Some(x) = find() {
            return Some(x);
        }
        if Instant::now() >= end {
            return None;
        }
        std::thread::sleep(Duration::from_millis(20));
    }
}

fn sign<M: Signed>(bytes: &[u8], session: i64) -> Option<Vec<u8>> {
    let mut m = M::decode(bytes).ok()?;
    if m.auth().mac != [0; tma_auth::MAC_LEN] {
        return None; // signed already: as the test made it
    }
    signer().sign(&mut m, session).ok()?;
    m.encode().ok()
}

/// `bytes` on `channel` as the cell's senders would send them: a command
/// signed for its addressee's session (each bridge's for an e-stop, so one
/// message per bridge), anything else (or a command already signed, or one
/// that does not decode) as it is.
pub fn signed(bus: &Recorder, channel: &str, bytes: Vec<u8>) -> Vec<Vec<u8>> {
    let arm_session = |prefix: &str| {
        let arm = channel[prefix.len()..].to_lowercase();
        wait_for(|| bridge_session(bus, &arm).filter(|s| *s != 0)).unwrap_or(0)
    };
    let out = if channel.starts_with("ARM_TRAJECTORY_") {
        sign::<JointTrajectory>(&bytes, arm_session("ARM_TRAJECTORY_")).map(|b| vec![b])
    } else if channel.starts_with("GRIPPER_COMMAND_") {
        sign::<GripperCommand>(&bytes, arm_session("GRIPPER_COMMAND_")).map(|b| vec![b])
    } else if channel == channels::ESTOP {
        let sessions = wait_for(|| Some(bridge_sessions(bus)).filter(|s| !s.is_empty()));
        let sessions = sessions.unwrap_or_else(|| vec![0]);
        sessions
            .into_iter()
            .map(|s| sign::<Estop>(&bytes, s))
            .collect::<Option<Vec<_>>>()
    } else if channel == channels::TASK_REQUEST {
        let s = wait_for(|| process_session(bus, "task-planner")).unwrap_or(0);
        sign::<TaskRequest>(&bytes, s).map(|b| vec![b])
    } else {
        None
    };
    out.unwrap_or_else(|| vec![bytes])
}
