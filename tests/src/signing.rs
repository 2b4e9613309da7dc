//! The tests' cell key and the signing of the commands a test publishes, as
//! `tma run` and the GMP sign theirs (`tma_auth`): every child the harness
//! starts reads the same key file (`TMA_KEY_FILE`).

use std::path::{Path, PathBuf};
use std::sync::OnceLock;
use std::time::{Duration, Instant};
use tma_auth::{Key, Signed, Signer};
use tma_lcmtypes::channels;
use tma_lcmtypes::tma::{Estop, GripperCommand, JointTrajectory, TaskRequest};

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
fn key() -> Key {
    Key::load(key_file()).unwrap_or_else(|e| panic!("test key: {e}"))
}

/// The harness's signer (sender `test-harness`).
pub fn signer() -> &'static Signer {
    static S: OnceLock<Signer> = OnceLock::new();
    S.get_or_init(|| Signer::new(key(), "test-harness"))
}

/// Whom a command is for, to look its session up.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum Addressee {
    /// The bridge of this arm (trajectories, gripper commands).
    Arm(String),
    /// Every bridge (an e-stop): one message per session.
    Bridges,
    /// The task planner (a task request).
    TaskPlanner,
}

/// Waits up to [`SESSION_WAIT`] for `find` to say something.
pub fn wait_for<T>(mut find: impl FnMut() -> Option<T>) -> Option<T> {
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
/// signed for the sessions `sessions` gives its addressee (each bridge's for
/// an e-stop, so one message per bridge), anything else (or a command
/// already signed, or one that does not decode) as it is.
pub fn signed(
    channel: &str,
    bytes: Vec<u8>,
    sessions: impl Fn(&Addressee) -> Vec<i64>,
) -> Vec<Vec<u8>> {
    let arm = |prefix: &str| Addressee::Arm(channel[prefix.len()..].to_lowercase());
    let first = |a: &Addressee| sessions(a).first().copied().unwrap_or(0);
    let out = if channel.starts_with("ARM_TRAJECTORY_") {
        sign::<JointTrajectory>(&bytes, first(&arm("ARM_TRAJECTORY_"))).map(|b| vec![b])
    } else if channel.starts_with("GRIPPER_COMMAND_") {
        sign::<GripperCommand>(&bytes, first(&arm("GRIPPER_COMMAND_"))).map(|b| vec![b])
    } else if channel == channels::ESTOP {
        let mut all = sessions(&Addressee::Bridges);
        if all.is_empty() {
            all.push(0);
        }
        all.into_iter()
            .map(|s| sign::<Estop>(&bytes, s))
            .collect::<Option<Vec<_>>>()
    } else if channel == channels::TASK_REQUEST {
        sign::<TaskRequest>(&bytes, first(&Addressee::TaskPlanner)).map(|b| vec![b])
    } else {
        None
    };
    out.unwrap_or_else(|| vec![bytes])
}
