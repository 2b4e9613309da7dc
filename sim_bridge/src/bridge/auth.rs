//! [`CommandAuth`]: the sim bridge's check of the commands it gets. It takes
//! unsigned ones (said in the log) and refuses signed ones that are forged
//! or replayed, counting them in `ARM_STATUS`; the hardware bridge requires
//! authentication (`tma_auth`).

use tma_auth::{Policy, Sessions, Signed, Verifier, TASK_PLANNER_NAME};
use tma_lcmtypes::tma::{ArmStatus, Heartbeat, TaskRequest};

/// The verifier, this bridge's session, and the task planner's (whose
/// session a followed `TMA_TASK_REQUEST` must name).
#[derive(Debug)]
pub struct CommandAuth {
    verifier: Verifier,
    session: i64,
    task_planner: String,
    sessions: Sessions,
}

impl Default for CommandAuth {
    fn default() -> Self {
        Self::new(
            Verifier::new(None, Policy::AcceptUnsigned),
            0,
            TASK_PLANNER_NAME,
        )
    }
}

impl CommandAuth {
    /// Checks with `verifier` for this bridge's `session`; task requests
    /// for the session of the heartbeat named `task_planner`.
    pub fn new(verifier: Verifier, session: i64, task_planner: &str) -> Self {
        Self {
            verifier,
            session,
            task_planner: task_planner.to_string(),
            sessions: Sessions::default(),
        }
    }

    /// Learns sessions from heartbeats.
    pub fn on_heartbeat(&mut self, hb: &Heartbeat) {
        self.sessions.on_heartbeat(hb);
    }

    /// Whether `what` (a command to this bridge) may be obeyed; logs how it came.
    pub fn command<M: Signed>(&mut self, what: &str, msg: &M) -> bool {
        let session = self.session;
        self.judge(what, msg, session)
    }

    /// Whether a task request may be followed (its session is the task planner's).
    pub fn task(&mut self, msg: &TaskRequest) -> bool {
        let session = self.sessions.of(&self.task_planner);
        self.judge("task request", msg, session)
    }

    fn judge<M: Signed>(&mut self, what: &str, msg: &M, session: i64) -> bool {
        match self.verifier.check(msg, session) {
            Ok(a) => {
                tracing::info!("{what}: {a}");
                true
            }
            Err(e) => {
                tracing::warn!("{what} refused: {e}");
                false
            }
        }
    }

    /// This bridge's session and refusal counts into an `ARM_STATUS`.
    pub fn fill(&self, status: &mut ArmStatus) {
        let r = self.verifier.refused();
        status.session = self.session;
        status.refused_unsigned = r.unsigned;
        status.refused_forged = r.forged;
        status.refused_replayed = r.replayed;
    }
}
