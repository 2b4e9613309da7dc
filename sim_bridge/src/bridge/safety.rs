//! [`Holds`]: why the bridge holds, as `tma-hw-bridge` decides it (its
//! `Bridge::update_holds`), most important first: `TMA_ESTOP` engaged, then
//! the global motion planner's heartbeat lost ([`PeerWatch`], judged on the
//! wall clock: a planner never seen is not lost, so in-process users that
//! send no heartbeats are never held).
//!
//! Pure: messages and wall times in, the change of cause out; the bridge core
//! brakes the arms and writes `ARM_STATUS` from it.

use tma_lcmtypes::tma::{Estop, Heartbeat};
use tma_wire::PeerWatch;

/// Why the bridge holds.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum HoldCause {
    /// `TMA_ESTOP` is engaged.
    Estop,
    /// The global motion planner's heartbeat is gone.
    PlannerLost,
}

/// A change of the hold, for the bridge to act on.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum HoldChange {
    /// A hold began, or its cause changed: brake every arm, report `reason`.
    Hold(HoldCause),
    /// The hold that had this cause ended: the arms go `IDLE`.
    Released(HoldCause),
}

impl HoldChange {
    /// The `ARM_STATUS.message` of a released hold (the words of `tma-hw-bridge`).
    pub fn release_message(cause: HoldCause) -> &'static str {
        match cause {
            HoldCause::Estop => "e-stop released; waiting for a trajectory",
            HoldCause::PlannerLost => "global motion planner back; waiting for a trajectory",
        }
    }
}

/// The holds' state (see the module doc).
#[derive(Clone, Debug)]
pub struct Holds {
    gmp: PeerWatch,
    estop: Option<String>,
    cause: Option<HoldCause>,
    /// Why, without a prefix: "e-stop engaged by …", "lost heartbeat of …".
    reason: String,
    /// What `ARM_STATUS.message` says during the hold.
    message: String,
}

impl Holds {
    /// Watches the heartbeat of `gmp_name`, lost after `gmp_timeout_s` s of wall time.
    pub fn new(gmp_name: &str, gmp_timeout_s: f64) -> Holds {
        Holds {
            gmp: PeerWatch::new(gmp_name, gmp_timeout_s),
            estop: None,
            cause: None,
            reason: String::with_capacity(256),
            message: String::with_capacity(256),
        }
    }

    /// A `TMA_HEARTBEAT` received at wall time `utime` (µs).
    pub fn on_heartbeat(&mut self, hb: &Heartbeat, utime: i64) {
        self.gmp.on_heartbeat(hb, utime);
    }

    /// A `TMA_ESTOP`: engaged with its reason, or released. A second engage
    /// with another reason renews the hold with the new words.
    pub fn on_estop(&mut self, e: &Estop) {
        let now = e
            .engaged
            .then(|| format!("e-stop engaged by {:?}: {}", e.source, e.reason));
        if self.cause == Some(HoldCause::Estop) && now.is_some() && now != self.estop {
            // Re-evaluated as new by the next `update`.
            self.cause = None;
        }
        self.estop = now;
    }

    /// Re-evaluates the cause at wall time `utime` (µs); what changed, if
    /// anything. Allocates only when the cause changes.
    pub fn update(&mut self, utime: i64) -> Option<HoldChange> {
        let cause = if self.estop.is_some() {
            Some(HoldCause::Estop)
        } else if self.gmp.lost(utime) {
            Some(HoldCause::PlannerLost)
        } else {
            None
        };
        if cause == self.cause {
            return None;
        }
        let previous = std::mem::replace(&mut self.cause, cause);
        self.reason.clear();
        self.message.clear();
        match cause {
            Some(HoldCause::Estop) => {
                self.reason
                    .push_str(self.estop.as_deref().unwrap_or("e-stop"));
                self.message.push_str(&self.reason);
            }
            Some(HoldCause::PlannerLost) => {
                self.reason.push_str(&self.gmp.reason(utime));
                self.message.push_str("holding: ");
                self.message.push_str(&self.reason);
            }
            None => {}
        }
        match (cause, previous) {
            (Some(c), _) => Some(HoldChange::Hold(c)),
            (None, Some(p)) => Some(HoldChange::Released(p)),
            (None, None) => None,
        }
    }

    /// The current hold, if any.
    pub fn cause(&self) -> Option<HoldCause> {
        self.cause
    }

    /// Why the bridge holds (empty when it does not): "e-stop engaged by …",
    /// "lost heartbeat of tma-global-motion-planner: none for 1.02 s (timeout 1.00 s)".
    pub fn reason(&self) -> &str {
        &self.reason
    }

    /// What `ARM_STATUS.message` says during the hold: the e-stop's reason, or
    /// "holding: lost heartbeat of …".
    pub fn message(&self) -> &str {
        &self.message
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const GMP: &str = "tma-global-motion-planner";

    fn hb(state: &str) -> Heartbeat {
        Heartbeat {
            utime: 0,
            name: GMP.into(),
            state: state.into(),
            pid: 1,
            uptime_s: 0.0,
            ..Default::default()
        }
    }

    fn estop(engaged: bool, reason: &str) -> Estop {
        Estop {
            utime: 0,
            engaged,
            source: "test".into(),
            reason: reason.into(),
            ..Default::default()
        }
    }

    #[test]
    fn a_planner_never_seen_is_never_lost() {
        let mut h = Holds::new(GMP, 1.0);
        assert_eq!(h.update(0), None);
        assert_eq!(h.update(1_000_000_000_000), None);
        assert_eq!(h.cause(), None);
    }

    #[test]
    fn silence_holds_a_heartbeat_releases_and_the_e_stop_outranks_it() {
        let mut h = Holds::new(GMP, 1.0);
        h.on_heartbeat(&hb("ready"), 10_000_000);
        assert_eq!(h.update(10_900_000), None);
        assert_eq!(
            h.update(11_020_000),
            Some(HoldChange::Hold(HoldCause::PlannerLost))
        );
        assert_eq!(
            h.message(),
            "holding: lost heartbeat of tma-global-motion-planner: none for 1.02 s (timeout 1.00 s)"
        );
        assert_eq!(h.update(11_500_000), None, "one change per hold");
        h.on_estop(&estop(true, "door open"));
        assert_eq!(
            h.update(11_600_000),
            Some(HoldChange::Hold(HoldCause::Estop))
        );
        assert_eq!(h.message(), "e-stop engaged by \"test\": door open");
        h.on_heartbeat(&hb("ready"), 11_700_000);
        assert_eq!(h.update(11_700_000), None, "the e-stop still holds");
        h.on_estop(&estop(true, "still open"));
        assert_eq!(
            h.update(11_800_000),
            Some(HoldChange::Hold(HoldCause::Estop))
        );
        assert!(h.reason().ends_with("still open"), "{}", h.reason());
        h.on_estop(&estop(false, ""));
        assert_eq!(
            h.update(11_900_000),
            Some(HoldChange::Released(HoldCause::Estop))
        );
        assert_eq!((h.cause(), h.reason()), (None, ""));
        h.on_heartbeat(&hb("stopped"), 12_000_000);
        assert_eq!(
            h.update(12_000_000),
            Some(HoldChange::Hold(HoldCause::PlannerLost))
        );
        assert!(h.reason().contains("stopped"), "{}", h.reason());
        h.on_heartbeat(&hb("ready"), 12_100_000);
        assert_eq!(
            h.update(12_100_000),
            Some(HoldChange::Released(HoldCause::PlannerLost))
        );
    }
}
