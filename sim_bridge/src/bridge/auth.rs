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
    /// A signed task request that came before the task planner's first heartbeat.
    waiting: Option<Vec<u8>>,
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
            waiting: None,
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

    /// Whether a task request may be followed (its session is the task
    /// planner's); `None` while the task planner has not been heard (just
    /// started): the caller keeps the request for [`CommandAuth::take_waiting`].
    pub fn task(&mut self, msg: &TaskRequest, bytes: &[u8]) -> Option<bool> {
        let session = self.sessions.of(&self.task_planner);
        if session == 0 && msg.auth.session != 0 && self.waiting.is_none() {
            self.waiting = Some(bytes.to_vec());
            return None;
        }
        Some(self.judge("task request", msg, session))
    }

    /// A task request kept while the task planner was not heard, once it is.
    pub fn take_waiting(&mut self) -> Option<Vec<u8>> {
        if self.sessions.of(&self.task_planner) == 0 {
            return None;
        }
        self.waiting.take()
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

#[cfg(test)]
mod tests {
    use super::*;
    use tma_auth::{Key, Signer};
    use tma_lcmtypes::Message;

    #[test]
    fn a_signed_task_request_before_the_task_planner_is_heard_waits_for_it() {
        let key = Key::from_hex(&"ab".repeat(32)).unwrap();
        let mut auth = CommandAuth::new(Verifier::new(Some(key.clone()), Policy::Require), 9, "tp");
        let mut req = TaskRequest::default();
        Signer::new(key, "tma-run").sign(&mut req, 42).unwrap();
        let bytes = req.encode().unwrap();
        assert_eq!(
            auth.task(&req, &bytes),
            None,
            "kept until the task planner is heard"
        );
        assert_eq!(auth.take_waiting(), None);
        auth.on_heartbeat(&Heartbeat {
            name: "tp".into(),
            session: 42,
            ..Default::default()
        });
        let waited = auth.take_waiting().expect("the kept request");
        assert_eq!(waited, bytes);
        assert_eq!(auth.task(&req, &waited), Some(true));
        // The same request again is not newer: refused, not kept.
        assert_eq!(auth.task(&req, &waited), Some(false));
    }
}
