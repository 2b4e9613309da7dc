//! The gripper commands a published plan says are coming ([`Awaited`]):
//! what keeps `--speed max` from outrunning the global motion planner.
//!
//! The planner sends each gripper command when the bridge clock reaches it
//! (half a dwell before the arm leaves the piece), as on the cell, where the
//! arm stands still for that half dwell (0.25 s) of wall time. Racing at
//! 100× real time that margin is 2.5 ms, less than a loaded machine's
//! scheduling delay, and a late close misses its piece. So from
//! `BridgeOptions::command_lead_s` (`core.rs`) before each
//! gripper event of the last executed `TMA_EXECUTION_PLAN` until its arm's
//! next command has come (or the event has passed), the bridge is not busy
//! and the clock keeps real time: the cell's margins, at a few milliseconds
//! of wall time per event. A plan of someone else, or none, changes nothing.

use tma_lcmtypes::tma::{ExecutionPlan, ExecutionStep};

/// One gripper event still to be commanded: arm index and bridge time, s.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Event {
    arm: usize,
    at_s: f64,
}

/// The gripper events of the last executed plan not commanded yet.
#[derive(Debug, Clone, Default)]
pub struct Awaited {
    events: Vec<Event>,
}

impl Awaited {
    /// Awaits the gripper events of `plan` (replacing any before) on arms
    /// named as `names`; a plan not executed (`start_utime` 0) awaits none.
    /// Steps of arms this bridge does not have are skipped.
    pub fn on_plan(&mut self, plan: &ExecutionPlan, names: &[String]) {
        self.events.clear();
        if plan.start_utime <= 0 {
            return;
        }
        let start_s = plan.start_utime as f64 * 1e-6;
        let gripper = [
            ExecutionStep::KIND_GRIPPER_CLOSE,
            ExecutionStep::KIND_GRIPPER_OPEN,
        ];
        for s in plan.steps.iter().filter(|s| gripper.contains(&s.kind)) {
            if let Some(arm) = names.iter().position(|n| *n == s.arm) {
                if s.start_s.is_finite() {
                    self.events.push(Event {
                        arm,
                        at_s: start_s + s.start_s,
                    });
                }
            }
        }
        self.events.sort_by(|a, b| a.at_s.total_cmp(&b.at_s));
    }

    /// A gripper command came for `arm`: its earliest awaited event is done.
    pub fn on_command(&mut self, arm: usize) {
        if let Some(i) = self.events.iter().position(|e| e.arm == arm) {
            self.events.remove(i);
        }
    }

    /// Forgets the events that have passed by bridge time `now_s`, and says
    /// whether one is awaited now: within `lead_s` before its time.
    pub fn waiting(&mut self, now_s: f64, lead_s: f64) -> bool {
        self.events.retain(|e| e.at_s >= now_s);
        self.events.iter().any(|e| e.at_s - lead_s <= now_s)
    }

    /// How many events are still awaited.
    pub fn len(&self) -> usize {
        self.events.len()
    }

    /// Whether none is.
    pub fn is_empty(&self) -> bool {
        self.events.is_empty()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use tma_lcmtypes::tma::JointTrajectory;

    fn step(arm: &str, kind: i8, start_s: f64) -> ExecutionStep {
        ExecutionStep {
            arm: arm.into(),
            kind,
            start_s,
            duration_s: 0.0,
            piece_id: 1,
            round: 0,
            trajectory: JointTrajectory::default(),
        }
    }

    fn plan(start_utime: i64, steps: Vec<ExecutionStep>) -> ExecutionPlan {
        ExecutionPlan {
            start_utime,
            num_steps: steps.len() as i32,
            steps,
            ..Default::default()
        }
    }

    fn names() -> Vec<String> {
        vec!["left".into(), "right".into()]
    }

    #[test]
    fn an_event_is_awaited_from_its_lead_until_its_arm_commands() {
        let mut a = Awaited::default();
        let p = plan(
            10_000_000,
            vec![
                step("left", ExecutionStep::KIND_TRAJECTORY, 0.0),
                step("left", ExecutionStep::KIND_GRIPPER_CLOSE, 4.0),
                step("right", ExecutionStep::KIND_GRIPPER_CLOSE, 5.0),
                step("left", ExecutionStep::KIND_GRIPPER_OPEN, 9.0),
            ],
        );
        a.on_plan(&p, &names());
        assert_eq!(a.len(), 3, "trajectories are not awaited");
        assert!(
            !a.waiting(13.0, 0.3),
            "bridge time 13 s is before 14 − 0.3 s"
        );
        assert!(a.waiting(13.8, 0.3));
        // The right arm's command does not end the left arm's wait …
        a.on_command(1);
        assert!(a.waiting(13.8, 0.3));
        // … the left arm's does, and the next left event is its open at 19 s.
        a.on_command(0);
        assert!(!a.waiting(13.8, 0.3));
        assert!(a.waiting(18.9, 0.3));
    }

    #[test]
    fn passed_events_stop_being_awaited_and_a_new_plan_replaces_the_old() {
        let mut a = Awaited::default();
        let p = plan(
            1_000_000,
            vec![step("left", ExecutionStep::KIND_GRIPPER_CLOSE, 1.0)],
        );
        a.on_plan(&p, &names());
        assert!(a.waiting(1.9, 0.3));
        assert!(
            !a.waiting(2.01, 0.3),
            "a missed event is not awaited for ever"
        );
        assert!(a.is_empty());
        a.on_plan(&p, &names());
        a.on_plan(&plan(0, p.steps.clone()), &names());
        assert!(a.is_empty(), "a plan only planned awaits nothing");
    }

    #[test]
    fn steps_of_unknown_arms_or_without_a_time_are_skipped() {
        let mut a = Awaited::default();
        let p = plan(
            1_000_000,
            vec![
                step("third", ExecutionStep::KIND_GRIPPER_CLOSE, 1.0),
                step("left", ExecutionStep::KIND_GRIPPER_OPEN, f64::NAN),
            ],
        );
        a.on_plan(&p, &names());
        assert!(a.is_empty());
    }
}
