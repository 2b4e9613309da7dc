//! [`BridgeReadiness`]: whether the bridges take trajectories now, from what
//! the GMP last heard (no I/O), so a task is refused at once with the
//! bridge's own reason instead of planned and then stalled.
//!
//! It keeps the latest `ARM_STATUS_<ARM>` of every cell arm with its receive
//! time, and the latest `TMA_HEARTBEAT` state of each process (at most
//! [`MAX_PROCESSES`] names, the longest silent forgotten first).
//! [`BridgeReadiness::check`] says why an arm's bridge is not ready: no
//! status within the bridge timeout, no joint positions yet (`num_joints =
//! 0`), or `STATE_HOLDING` (start-up, e-stop, lost planner, stale driver).
//! Heartbeats in the `waiting: …` / `holding: …` states of
//! [`tma_wire::readiness`] add their process's name and reason.

use std::collections::HashMap;
use std::time::{Duration, Instant};
use tma_lcmtypes::{channels, tma};
use tma_wire::readiness;

/// Heartbeat states kept at most (the longest silent is dropped first).
pub const MAX_PROCESSES: usize = 256;

/// What the GMP last heard from the bridges (see the module docs).
#[derive(Clone, Debug)]
pub struct BridgeReadiness {
    arms: Vec<String>,
    status: HashMap<String, (Instant, tma::ArmStatus)>,
    heartbeats: HashMap<String, (Instant, tma::Heartbeat)>,
    listening_since: Instant,
}

impl BridgeReadiness {
    /// Watches the bridges of `arms` (the cell's arm names), listening since `now`.
    pub fn new(arms: &[String], now: Instant) -> Self {
        Self {
            arms: arms.to_vec(),
            status: HashMap::with_capacity(arms.len()),
            heartbeats: HashMap::new(),
            listening_since: now,
        }
    }

    /// Keeps `st` as its arm's latest status (statuses of other arms are ignored).
    pub fn on_arm_status(&mut self, st: tma::ArmStatus, now: Instant) {
        if self.arms.contains(&st.arm) {
            self.status.insert(st.arm.clone(), (now, st));
        }
    }

    /// Keeps `hb`'s state as its process's latest.
    pub fn on_heartbeat(&mut self, hb: &tma::Heartbeat, now: Instant) {
        if let Some(e) = self.heartbeats.get_mut(&hb.name) {
            *e = (now, hb.clone());
            return;
        }
        if self.heartbeats.len() >= MAX_PROCESSES {
            if let Some(oldest) = self
                .heartbeats
                .iter()
                .min_by_key(|(_, (at, _))| *at)
                .map(|(n, _)| n.clone())
            {
                self.heartbeats.remove(&oldest);
            }
        }
        self.heartbeats.insert(hb.name.clone(), (now, hb.clone()));
    }

    /// The sessions of `peers` now (0 for one not heard), to tell later
    /// whether one was restarted.
    pub fn peer_sessions(&self, peers: &[String]) -> Vec<(String, i64)> {
        peers
            .iter()
            .map(|p| (p.clone(), self.session_of(p)))
            .collect()
    }

    /// The first of `peers` (with their sessions when watching began) that
    /// is now lost: its last heartbeat said `stopped`, it has been silent
    /// for longer than `timeout`, or it speaks with another session (it died
    /// and was started again); why, naming it. A peer never heard is not
    /// lost (a cell without it).
    pub fn lost_peer(
        &self,
        peers: &[(String, i64)],
        now: Instant,
        timeout: Duration,
    ) -> Option<String> {
        peers.iter().find_map(|(p, session)| {
            let (at, hb) = self.heartbeats.get(p)?;
            let silent = now.saturating_duration_since(*at);
            if hb.state == "stopped" {
                Some(format!("{p} stopped"))
            } else if *session != 0 && hb.session != *session {
                Some(format!("{p} died and was started again (a new session)"))
            } else if silent > timeout {
                Some(format!(
                    "lost {p}: no heartbeat for {:.2} s (timeout {:.2} s)",
                    silent.as_secs_f64(),
                    timeout.as_secs_f64()
                ))
            } else {
                None
            }
        })
    }

    /// The session of process `name` by its latest heartbeat (0: not heard),
    /// which a command to it must name.
    pub fn session_of(&self, name: &str) -> i64 {
        self.heartbeats.get(name).map_or(0, |(_, hb)| hb.session)
    }

    /// The session of `arm`'s bridge by its latest status (0: not heard).
    pub fn bridge_session(&self, arm: &str) -> i64 {
        self.status.get(arm).map_or(0, |(_, st)| st.session)
    }

    /// The latest status of `arm` and when it came.
    pub fn latest(&self, arm: &str) -> Option<&(Instant, tma::ArmStatus)> {
        self.status.get(arm)
    }

    /// Whether a status of every one of `arms` may still come before it
    /// would count as missing: one is absent and the GMP has listened less
    /// than `timeout`.
    pub fn may_still_hear(&self, arms: &[String], now: Instant, timeout: Duration) -> bool {
        now.duration_since(self.listening_since) < timeout
            && arms.iter().any(|a| !self.status.contains_key(a))
    }

    /// Processes tracked by heartbeat (at most [`MAX_PROCESSES`]).
    pub fn processes(&self) -> usize {
        self.heartbeats.len()
    }

    /// `Ok` when the bridge of every one of `arms` takes trajectories now;
    /// otherwise why not, for the task's error (see the module docs). A
    /// status or heartbeat older than `timeout` is not taken into account.
    pub fn check(&self, arms: &[String], now: Instant, timeout: Duration) -> Result<(), String> {
        let fresh = |at: &Instant| now.saturating_duration_since(*at) <= timeout;
        let mut why = None;
        for arm in arms {
            let channel = channels::arm_status(arm);
            match self.status.get(arm).filter(|(at, _)| fresh(at)) {
                None => {
                    why = Some(format!(
                        "no {channel} for {:.1} s: is a bridge running on this bus?",
                        timeout.as_secs_f64()
                    ))
                }
                Some((_, st)) => {
                    if let Some(reason) = status_not_ready(st) {
                        why = Some(format!(
                            "the bridge of arm {arm} ({channel}) is not ready: {reason}"
                        ));
                    }
                }
            }
            if why.is_some() {
                break;
            }
        }
        let Some(mut why) = why else {
            return Ok(());
        };
        let mut waiting: Vec<(&String, &String)> = self
            .heartbeats
            .iter()
            .filter(|(_, (at, hb))| fresh(at) && says_not_ready(&hb.state))
            .map(|(name, (_, hb))| (name, &hb.state))
            .collect();
        waiting.sort();
        for (name, state) in waiting {
            why.push_str(&format!("; {name}: {state}"));
        }
        Err(why)
    }
}

/// Why a bridge's `ARM_STATUS` says it does not take trajectories: no joint
/// positions yet, or a hold (its message says which); `None` for `IDLE`,
/// `EXECUTING` and `REFUSED`.
pub fn status_not_ready(st: &tma::ArmStatus) -> Option<String> {
    let message = || match st.message.trim() {
        "" => None,
        m => Some(m.to_string()),
    };
    if st.num_joints <= 0 || st.position.is_empty() {
        return Some(message().unwrap_or_else(|| "no joint positions yet".into()));
    }
    if st.state == tma::ArmStatus::STATE_HOLDING {
        return Some(message().unwrap_or_else(|| "holding (no reason given)".into()));
    }
    None
}

/// A heartbeat state of the readiness convention that says "not ready"
/// (`waiting: …`, `holding: …`); other processes' states (`running`,
/// `verifying`, …) say nothing about trajectories.
fn says_not_ready(state: &str) -> bool {
    readiness::not_ready_reason(state).is_some_and(|r| r != state)
}

#[cfg(test)]
mod tests {
    use super::*;

    const ARMS: [&str; 2] = ["left", "right"];
    const T: Duration = Duration::from_secs(2);

    fn arms() -> Vec<String> {
        ARMS.iter().map(|a| a.to_string()).collect()
    }

    fn status(arm: &str, state: i8, joints: usize, message: &str) -> tma::ArmStatus {
        tma::ArmStatus {
            arm: arm.into(),
            num_joints: joints as i32,
            position: vec![0.0; joints],
            velocity: vec![0.0; joints],
            commanded: vec![0.0; joints],
            torque: vec![0.0; joints],
            state,
            message: message.into(),
            ..Default::default()
        }
    }

    fn beat(name: &str, state: &str) -> tma::Heartbeat {
        tma::Heartbeat {
            name: name.into(),
            state: state.into(),
            ..Default::default()
        }
    }

    #[test]
    fn idle_executing_and_refused_arms_are_ready() {
        let t0 = Instant::now();
        let mut r = BridgeReadiness::new(&arms(), t0);
        r.on_arm_status(status("left", tma::ArmStatus::STATE_IDLE, 7, ""), t0);
        r.on_arm_status(
            status("right", tma::ArmStatus::STATE_REFUSED, 7, "too far ahead"),
            t0,
        );
        r.on_heartbeat(&beat("tma-global-motion-planner", "verifying"), t0);
        assert_eq!(r.check(&arms(), t0 + Duration::from_millis(100), T), Ok(()));
        r.on_arm_status(status("left", tma::ArmStatus::STATE_EXECUTING, 7, ""), t0);
        assert_eq!(r.check(&arms(), t0, T), Ok(()));
    }

    #[test]
    fn no_status_names_the_channel_and_the_timeout() {
        let t0 = Instant::now();
        let mut r = BridgeReadiness::new(&arms(), t0);
        let e = r.check(&arms(), t0 + T * 2, T).unwrap_err();
        assert_eq!(
            e,
            "no ARM_STATUS_LEFT for 2.0 s: is a bridge running on this bus?"
        );
        assert!(r.may_still_hear(&arms(), t0 + Duration::from_secs(1), T));
        assert!(!r.may_still_hear(&arms(), t0 + T, T));
        // A status older than the timeout is no status.
        r.on_arm_status(status("left", tma::ArmStatus::STATE_IDLE, 7, ""), t0);
        r.on_arm_status(status("right", tma::ArmStatus::STATE_IDLE, 7, ""), t0 + T);
        let e = r.check(&arms(), t0 + T + Duration::from_millis(1), T);
        assert!(e.unwrap_err().starts_with("no ARM_STATUS_LEFT for 2.0 s"));
        assert!(!r.may_still_hear(&arms(), t0, T));
    }

    #[test]
    fn a_bridge_without_driver_is_not_ready_with_its_heartbeat_reason() {
        let t0 = Instant::now();
        let mut r = BridgeReadiness::new(&arms(), t0);
        for a in ARMS {
            let s = status(
                a,
                tma::ArmStatus::STATE_HOLDING,
                0,
                "waiting for IIWA_STATUS",
            );
            r.on_arm_status(s, t0);
        }
        r.on_heartbeat(
            &beat("tma-hw-bridge", "waiting: no IIWA_STATUS on IIWA_STATUS"),
            t0,
        );
        r.on_heartbeat(&beat("tma-task-planner", "planning"), t0);
        r.on_heartbeat(&beat("old-bridge", "holding: e-stop"), t0 - T * 2);
        assert_eq!(
            r.check(&arms(), t0, T).unwrap_err(),
            "the bridge of arm left (ARM_STATUS_LEFT) is not ready: waiting for IIWA_STATUS; \
             tma-hw-bridge: waiting: no IIWA_STATUS on IIWA_STATUS"
        );
    }

    #[test]
    fn a_hold_is_not_ready_with_its_message() {
        let t0 = Instant::now();
        let mut r = BridgeReadiness::new(&arms(), t0);
        r.on_arm_status(status("left", tma::ArmStatus::STATE_IDLE, 7, ""), t0);
        let s = status("right", tma::ArmStatus::STATE_HOLDING, 7, "e-stop: button");
        r.on_arm_status(s, t0);
        r.on_heartbeat(&beat("hw-bridge", "holding: e-stop: button"), t0);
        assert_eq!(
            r.check(&arms(), t0, T).unwrap_err(),
            "the bridge of arm right (ARM_STATUS_RIGHT) is not ready: e-stop: button; \
             hw-bridge: holding: e-stop: button"
        );
        let s = status("right", tma::ArmStatus::STATE_HOLDING, 7, "");
        r.on_arm_status(s, t0);
        assert!(r
            .check(&arms(), t0, T)
            .unwrap_err()
            .contains("is not ready: holding (no reason given)"));
        // Only the arms asked about count; a stranger's status is ignored.
        assert_eq!(r.check(&arms()[..1], t0, T), Ok(()));
        r.on_arm_status(status("third", tma::ArmStatus::STATE_HOLDING, 0, ""), t0);
        assert!(r.latest("third").is_none());
    }

    #[test]
    fn a_peer_is_lost_when_it_stops_falls_silent_or_restarts_never_before_it_was_heard() {
        let t0 = Instant::now();
        let mut r = BridgeReadiness::new(&["left".to_string()], t0);
        let names = vec!["tp".to_string(), "mp".to_string()];
        let timeout = Duration::from_secs(1);
        assert_eq!(
            r.lost_peer(&r.peer_sessions(&names), t0, timeout),
            None,
            "never heard"
        );
        let hb = |name: &str, state: &str, session: i64| tma::Heartbeat {
            name: name.into(),
            state: state.into(),
            session,
            ..Default::default()
        };
        r.on_heartbeat(&hb("tp", "ready", 1), t0);
        r.on_heartbeat(&hb("mp", "ready", 2), t0);
        let peers = r.peer_sessions(&names);
        let at = |ms| t0 + Duration::from_millis(ms);
        assert_eq!(r.lost_peer(&peers, at(900), timeout), None);
        let lost = r.lost_peer(&peers, at(1100), timeout);
        assert!(
            lost.as_deref()
                .is_some_and(|l| l.starts_with("lost tp: no heartbeat for 1.10 s")),
            "{lost:?}"
        );
        r.on_heartbeat(&hb("tp", "ready", 1), at(1100));
        r.on_heartbeat(&hb("mp", "ready", 3), at(1100));
        assert_eq!(
            r.lost_peer(&peers, at(1200), timeout).as_deref(),
            Some("mp died and was started again (a new session)")
        );
        r.on_heartbeat(&hb("mp", "stopped", 2), at(1200));
        assert_eq!(
            r.lost_peer(&peers, at(1200), timeout).as_deref(),
            Some("mp stopped")
        );
    }

    #[test]
    fn heartbeats_are_bounded_and_the_longest_silent_goes_first() {
        let t0 = Instant::now();
        let mut r = BridgeReadiness::new(&arms(), t0);
        for i in 0..MAX_PROCESSES + 10 {
            let at = t0 + Duration::from_millis(i as u64);
            r.on_heartbeat(&beat(&format!("p{i}"), "running"), at);
        }
        assert_eq!(r.processes(), MAX_PROCESSES);
        assert!(!r.heartbeats.contains_key("p0"));
        assert!(r
            .heartbeats
            .contains_key(&format!("p{}", MAX_PROCESSES + 9)));
        // A known name updates in place.
        r.on_heartbeat(&beat("p100", "ready"), t0 + T);
        assert_eq!(r.processes(), MAX_PROCESSES);
        assert_eq!(r.heartbeats["p100"].1.state, "ready");
    }
}
