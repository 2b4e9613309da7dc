//! [`ArmTimeline`]: one arm's part of a plan — trajectory segments with
//! start times ([`PlanSegment`]), gripper events with piece ids
//! ([`GripperEvent`]), explicit waits.
//!
//! A timeline starts at t = 0 at the arm's home and is contiguous: each
//! segment starts when and where the previous one ended ([`ArmTimeline::push`]
//! and [`ArmTimeline::wait_until`] are the only ways to extend it).

use crate::plan::motion::{GripperAction, Motion};
use crate::plan::rounds::{PlannedSegment, RoundMotion, RoundPlan};
use crate::plan::table::{TablePlan, Where};
use crate::task::PieceId;
use serde::Serialize;
use std::sync::Arc;
use tma_cell::table_pieces::Scene;
use tma_cell::trajectory::JointTrajectory;
use tma_cell::{Arm, Cell, JointVector};

/// A gripper command at a plan time.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct GripperEvent {
    /// Plan time, s.
    pub time_s: f64,
    /// What the gripper does.
    pub action: GripperAction,
    /// The piece.
    pub piece: PieceId,
}

/// One segment of a timeline.
#[derive(Clone, Debug)]
pub struct PlanSegment {
    /// Plan time at which it starts, s.
    pub start_s: f64,
    /// What it does.
    pub motion: Motion,
    /// Its trajectory, from t = 0 (add `start_s` for plan time).
    pub trajectory: JointTrajectory,
}

impl PlanSegment {
    /// Plan time at which it ends, s.
    pub fn end_s(&self) -> f64 {
        self.start_s + self.trajectory.duration()
    }
}

/// One arm's part of the plan.
#[derive(Clone, Debug)]
pub struct ArmTimeline {
    /// The arm's name.
    pub arm: String,
    /// Its index in the cell.
    pub index: usize,
    /// Where it starts (home), rad.
    pub start: JointVector,
    /// The segments, contiguous from t = 0.
    pub segments: Vec<PlanSegment>,
    /// Gripper events in time order.
    pub gripper: Vec<GripperEvent>,
    /// Where the task's pieces lie ([`ArmTimeline::scene`]).
    pub table: Arc<TablePlan>,
}

impl ArmTimeline {
    /// An empty timeline at the arm's home, in a task whose pieces lie as `table` says.
    pub fn new(arm: &Arm, table: &Arc<TablePlan>) -> Self {
        Self {
            arm: arm.name.clone(),
            index: arm.index,
            start: arm.home,
            segments: Vec::new(),
            gripper: Vec::new(),
            table: table.clone(),
        }
    }

    /// Empty timelines of both arms of `rounds`, in sequence order, on its table.
    pub fn pair(cell: &Cell, rounds: &RoundPlan) -> [ArmTimeline; 2] {
        rounds
            .arms
            .map(|i| ArmTimeline::new(&cell.arms[i], &rounds.table))
    }

    /// The scene of a motion added at the end: this arm's pieces placed and
    /// held so far (from its gripper events); the other arm's (timeline
    /// `other`) placed by now at their place, not picked by now at their pick,
    /// the rest left out.
    pub fn scene(&self, other: &ArmTimeline) -> Scene {
        let now = self.end_s();
        let count = |a: GripperAction| self.gripper.iter().filter(|e| e.action == a).count();
        let (closed, opened) = (count(GripperAction::Close), count(GripperAction::Open));
        let theirs = self
            .table
            .per_arm
            .get(other.index)
            .cloned()
            .unwrap_or_default();
        let when = |i: usize, action: GripperAction| {
            let id = theirs.get(i).map(|p| p.id);
            other
                .gripper
                .iter()
                .find(|e| Some(e.piece) == id && e.action == action)
                .map_or(f64::INFINITY, |e| e.time_s)
        };
        self.table.scene(self.index, opened, closed > opened, |i| {
            if when(i, GripperAction::Open) <= now {
                Where::Place
            } else if when(i, GripperAction::Close) > now {
                Where::Pick
            } else {
                Where::Unsure
            }
        })
    }

    /// When the last segment ends, s.
    pub fn end_s(&self) -> f64 {
        self.segments.last().map_or(0.0, PlanSegment::end_s)
    }

    /// Where the arm is at the end.
    pub fn position(&self) -> JointVector {
        self.segments
            .last()
            .map_or(self.start, |s| s.trajectory.end())
    }

    /// Appends `trajectory` (from t = 0) doing `motion`, with gripper events at
    /// the given times into the segment.
    pub fn push(
        &mut self,
        motion: Motion,
        trajectory: JointTrajectory,
        events: &[(f64, GripperAction, PieceId)],
    ) {
        let start_s = self.end_s();
        for &(t, action, piece) in events {
            self.gripper.push(GripperEvent {
                time_s: start_s + t,
                action,
                piece,
            });
        }
        let trajectory = trajectory.shifted(-trajectory.start_time());
        self.segments.push(PlanSegment {
            start_s,
            motion,
            trajectory,
        });
    }

    /// Appends a planned segment; the gripper closes at the end of a to-pick,
    /// opens at the end of a to-place.
    pub fn push_planned(&mut self, s: &PlannedSegment) {
        let d = s.trajectory.duration();
        let ev: Vec<_> = s
            .motion
            .gripper_at_end()
            .map(|(action, p)| (d, action, p))
            .into_iter()
            .collect();
        self.push(s.motion.clone(), s.trajectory.clone(), &ev);
    }

    /// Appends every segment of a round motion.
    pub fn push_round(&mut self, m: &RoundMotion) {
        for s in &m.segments {
            self.push_planned(s);
        }
    }

    /// Appends a re-timed part `[from_s, to_s]` of a round motion: `trajectory`
    /// follows the round's trajectory under a time warp (plan time from the
    /// segment start → round time), and `part_time` is its inverse (round time
    /// → time into `trajectory`, e.g. `strategy::retime::Warp::inverse`); the
    /// round's gripper events in the part are mapped through it. An event
    /// exactly at `from_s` belongs to the part before (pass `from_s < 0` to
    /// include it).
    pub fn push_part(
        &mut self,
        m: &RoundMotion,
        round: usize,
        (from_s, to_s): (f64, f64),
        trajectory: JointTrajectory,
        part_time: impl Fn(f64) -> f64,
    ) {
        if trajectory.duration() <= 1e-9 {
            return;
        }
        let ev: Vec<_> = m
            .events()
            .into_iter()
            .filter(|(t, _, _)| *t > from_s && *t <= to_s + 1e-9)
            .map(|(t, a, p)| (part_time(t).clamp(0.0, trajectory.duration()), a, p))
            .collect();
        let motion = Motion::Partial {
            round,
            from_s: from_s.max(0.0),
            to_s,
        };
        self.push(motion, trajectory, &ev);
    }

    /// Waits where the arm is until plan time `t` (nothing if already there).
    pub fn wait_until(&mut self, t: f64, reason: &str) {
        let d = t - self.end_s();
        if d > 1e-9 {
            self.push(
                Motion::Wait {
                    reason: reason.into(),
                },
                JointTrajectory::hold(self.position(), d),
                &[],
            );
        }
    }

    /// The whole timeline as one trajectory from t = 0.
    pub fn trajectory(&self) -> JointTrajectory {
        let mut t = JointTrajectory::hold(self.start, 0.0);
        for s in &self.segments {
            t = t.then(&s.trajectory);
        }
        t
    }

    /// Intervals during which a piece is held, from the gripper events.
    pub fn carrying(&self) -> Vec<(f64, f64)> {
        let mut out = Vec::new();
        let mut closed: Option<f64> = None;
        for e in &self.gripper {
            match e.action {
                GripperAction::Close => closed = closed.or(Some(e.time_s)),
                GripperAction::Open => {
                    if let Some(c) = closed.take() {
                        out.push((c, e.time_s));
                    }
                }
            }
        }
        if let Some(c) = closed {
            out.push((c, f64::INFINITY));
        }
        out
    }
}
