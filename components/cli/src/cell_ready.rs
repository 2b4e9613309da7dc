//! Whether a cell is ready for a task, from its processes' `TMA_HEARTBEAT`s
//! (no I/O): every process alive, and every process of the launch file with
//! `ready = true` (the bridges) saying [`tma_wire::readiness::READY`].
//!
//! [`blockers`] names what is missing, for `tma run`'s `not_ready` error
//! and its wait; [`CellReadiness`] turns successive answers into the lines
//! `tma launch` prints: once when the cell is ready, and again when it stops
//! being ready (which process and why) and when it is ready again.

use std::collections::HashMap;
use std::time::{Duration, Instant};
use tma_wire::readiness;

/// A process whose last heartbeat is older than this is taken for dead.
pub const HEARTBEAT_SILENCE: Duration = Duration::from_secs(5);

/// During a task, a process silent this long is lost (as the bridges judge
/// the GMP and the GMP its planners): five missed heartbeats.
pub const LOST_DURING_TASK: Duration = Duration::from_secs(1);

/// The latest heartbeat of each process: when it came and its state.
pub type Beats = HashMap<String, (Instant, String)>;

/// A heartbeat state of a process that works.
pub fn alive(state: &str) -> bool {
    !matches!(state, "starting" | "stopping" | "stopped")
}

/// What keeps the cell from being ready at `now`, one entry per process in
/// `expect` order: `name (no heartbeat)`, `name (silent for 6 s)`, `name
/// (still "starting")`, or, for a name in `ready`, `name (<its state>)` until
/// it says `ready`, e.g. `hw-bridge (waiting: no IIWA_STATUS on
/// IIWA_STATUS)`. Empty when the cell is ready.
pub fn blockers(expect: &[String], ready: &[String], beats: &Beats, now: Instant) -> Vec<String> {
    let mut out = Vec::new();
    for n in expect
        .iter()
        .chain(ready.iter().filter(|r| !expect.contains(r)))
    {
        match beats.get(n) {
            None => out.push(format!("{n} (no heartbeat)")),
            Some((at, _)) if now.saturating_duration_since(*at) > HEARTBEAT_SILENCE => {
                out.push(format!(
                    "{n} (silent for {:.0} s)",
                    now.saturating_duration_since(*at).as_secs_f64()
                ))
            }
            Some((_, s)) if !alive(s) => out.push(format!("{n} (still {s:?})")),
            Some((_, s)) if ready.contains(n) && !readiness::is_ready(s) => {
                out.push(format!("{n} ({s})"))
            }
            Some(_) => {}
        }
    }
    out
}

/// Follows a cell's readiness and says when it changes (see the module docs).
#[derive(Clone, Debug, Default)]
pub struct CellReadiness {
    ready: bool,
    ever_ready: bool,
}

impl CellReadiness {
    /// A cell not ready yet.
    pub fn new() -> Self {
        Self::default()
    }

    /// Whether the cell was ready at the last [`CellReadiness::update`].
    pub fn is_ready(&self) -> bool {
        self.ready
    }

    /// Takes the cell's [`blockers`] now; returns the line to print when
    /// readiness changed: the first ready, a ready cell that stopped being
    /// ready (with `blockers`), and ready again. `bridges` names the `ready
    /// = true` processes for the ready line.
    pub fn update(&mut self, blockers: &[String], bridges: &[String]) -> Option<String> {
        let now_ready = blockers.is_empty();
        let line = match (self.ready, now_ready) {
            (false, true) => {
                let what = if bridges.is_empty() {
                    "every process is alive".to_string()
                } else {
                    format!(
                        "every process is alive and every bridge is ready ({})",
                        bridges.join(", ")
                    )
                };
                let again = if self.ever_ready { " again" } else { "" };
                Some(format!("cell ready{again}: {what}"))
            }
            (true, false) => Some(format!("cell not ready: {}", blockers.join(", "))),
            _ => None,
        };
        self.ready = now_ready;
        self.ever_ready |= now_ready;
        line
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn names(v: &[&str]) -> Vec<String> {
        v.iter().map(|s| s.to_string()).collect()
    }

    #[test]
    fn only_ready_processes_must_say_ready() {
        let now = Instant::now();
        let expect = names(&["gmp", "hw-bridge", "tp"]);
        let ready = names(&["hw-bridge"]);
        let mut beats: Beats = HashMap::new();
        beats.insert("gmp".into(), (now, "verifying".into()));
        beats.insert(
            "hw-bridge".into(),
            (now, "waiting: no IIWA_STATUS on IIWA_STATUS".into()),
        );
        assert_eq!(
            blockers(&expect, &ready, &beats, now),
            [
                "hw-bridge (waiting: no IIWA_STATUS on IIWA_STATUS)",
                "tp (no heartbeat)"
            ]
        );
        beats.insert("tp".into(), (now, "starting".into()));
        beats.insert("hw-bridge".into(), (now, readiness::READY.into()));
        assert_eq!(
            blockers(&expect, &ready, &beats, now),
            ["tp (still \"starting\")"]
        );
        beats.insert("tp".into(), (now, "running".into()));
        assert!(blockers(&expect, &ready, &beats, now).is_empty());
        let later = now + Duration::from_secs(6);
        assert_eq!(
            blockers(&expect, &ready, &beats, later)[0],
            "gmp (silent for 6 s)"
        );
    }

    #[test]
    fn readiness_lines_come_on_changes_only() {
        let bridges = names(&["sim-bridge"]);
        let mut r = CellReadiness::new();
        let down = names(&["sim-bridge (holding: e-stop)"]);
        assert_eq!(r.update(&down, &bridges), None);
        assert_eq!(
            r.update(&[], &bridges).as_deref(),
            Some("cell ready: every process is alive and every bridge is ready (sim-bridge)")
        );
        assert!(r.is_ready());
        assert_eq!(r.update(&[], &bridges), None);
        assert_eq!(
            r.update(&down, &bridges).as_deref(),
            Some("cell not ready: sim-bridge (holding: e-stop)")
        );
        assert_eq!(r.update(&down, &bridges), None);
        assert_eq!(
            r.update(&[], &[]).as_deref(),
            Some("cell ready again: every process is alive")
        );
    }
}
