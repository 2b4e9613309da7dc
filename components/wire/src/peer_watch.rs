//! [`PeerWatch`]: is the global motion planner still alive? Fed every
//! `TMA_HEARTBEAT`, asked on every tick. A peer never seen is not "lost": the
//! bridge then runs without the check (a planner-less bench, `tma` driving the
//! bridge by hand) until the first heartbeat of that name arrives; from then
//! on silence longer than the timeout, or a heartbeat saying `stopped`,
//! makes the bridge hold.

use tma_lcmtypes::tma::Heartbeat;

/// Watches the heartbeats of one process name.
#[derive(Clone, Debug, PartialEq)]
pub struct PeerWatch {
    name: String,
    timeout_us: i64,
    last_seen: Option<i64>,
    stopped: bool,
}

impl PeerWatch {
    /// Watches `name`, lost after `timeout_s` of silence.
    pub fn new(name: &str, timeout_s: f64) -> PeerWatch {
        PeerWatch {
            name: name.to_string(),
            timeout_us: (timeout_s * 1e6) as i64,
            last_seen: None,
            stopped: false,
        }
    }

    /// The process watched.
    pub fn name(&self) -> &str {
        &self.name
    }

    /// Takes one heartbeat received at `now_utime` (µs); others' are ignored.
    pub fn on_heartbeat(&mut self, hb: &Heartbeat, now_utime: i64) {
        if hb.name == self.name {
            self.last_seen = Some(now_utime);
            self.stopped = hb.state == "stopped";
        }
    }

    /// Whether a heartbeat of the peer has ever arrived.
    pub fn seen(&self) -> bool {
        self.last_seen.is_some()
    }

    /// True when the peer was seen and has since gone silent or stopped.
    pub fn lost(&self, now_utime: i64) -> bool {
        match self.last_seen {
            None => false,
            Some(t) => self.stopped || now_utime - t > self.timeout_us,
        }
    }

    /// Why the peer counts as lost (for the hold message).
    pub fn reason(&self, now_utime: i64) -> String {
        match self.last_seen {
            Some(_) if self.stopped => format!("{} reported stopped", self.name),
            Some(t) => format!(
                "lost heartbeat of {}: none for {:.2} s (timeout {:.2} s)",
                self.name,
                (now_utime - t) as f64 * 1e-6,
                self.timeout_us as f64 * 1e-6
            ),
            None => format!("{} not seen yet", self.name),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn hb(name: &str, state: &str) -> Heartbeat {
        Heartbeat {
            utime: 0,
            name: name.into(),
            state: state.into(),
            pid: 1,
            uptime_s: 0.0,
            ..Default::default()
        }
    }

    #[test]
    fn never_seen_is_not_lost_then_silence_and_stop_are() {
        let mut w = PeerWatch::new("tma-global-motion-planner", 1.0);
        assert!(!w.lost(1_000_000_000));
        w.on_heartbeat(&hb("tma-task-planner", "running"), 0);
        assert!(!w.seen());
        w.on_heartbeat(&hb("tma-global-motion-planner", "running"), 0);
        assert!(!w.lost(900_000));
        assert!(w.lost(1_100_000));
        assert!(w
            .reason(1_100_000)
            .contains("lost heartbeat of tma-global-motion-planner"));
        w.on_heartbeat(&hb("tma-global-motion-planner", "running"), 1_200_000);
        assert!(!w.lost(1_300_000));
        w.on_heartbeat(&hb("tma-global-motion-planner", "stopped"), 1_400_000);
        assert!(w.lost(1_400_000));
        assert!(w.reason(1_400_000).contains("stopped"));
    }
}
