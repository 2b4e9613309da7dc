//! Readiness in `TMA_HEARTBEAT.state`: how a bridge says whether it takes
//! trajectories now, without a new message type.
//!
//! A bridge's heartbeat state is [`READY`] when every arm's position is known
//! and nothing holds it; otherwise `waiting: <reason>` (it has not started
//! yet: no `IIWA_STATUS`, the driver's start-up window) or
//! `holding: <reason>` (a hold: e-stop, lost planner, stale status). `tma
//! run` waits for `ready` before it sends a task; `tma launch` prints it.

/// The heartbeat state of a bridge that takes trajectories now.
pub const READY: &str = "ready";

/// The heartbeat state of a bridge that has not come up yet, and why.
pub fn waiting(reason: &str) -> String {
    format!("waiting: {reason}")
}

/// The heartbeat state of a bridge inside a hold, and why.
pub fn holding(reason: &str) -> String {
    format!("holding: {reason}")
}

/// Whether a heartbeat state says the process takes trajectories.
pub fn is_ready(state: &str) -> bool {
    state == READY
}

/// Why a bridge whose heartbeat says `state` is not ready: the reason of a
/// `waiting:` / `holding:` state, the whole state otherwise (`starting`, …);
/// `None` when it is ready.
pub fn not_ready_reason(state: &str) -> Option<&str> {
    if is_ready(state) {
        return None;
    }
    Some(
        state
            .strip_prefix("waiting: ")
            .or_else(|| state.strip_prefix("holding: "))
            .unwrap_or(state),
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn states_round_trip() {
        assert!(is_ready(READY));
        assert_eq!(not_ready_reason(READY), None);
        let w = waiting("no IIWA_STATUS on IIWA_STATUS");
        assert_eq!(w, "waiting: no IIWA_STATUS on IIWA_STATUS");
        assert_eq!(not_ready_reason(&w), Some("no IIWA_STATUS on IIWA_STATUS"));
        assert_eq!(not_ready_reason(&holding("e-stop")), Some("e-stop"));
        assert_eq!(not_ready_reason("starting"), Some("starting"));
        assert!(!is_ready("running"));
    }
}
