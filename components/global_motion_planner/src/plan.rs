//! [`ExecutionPlan`]: the timed plan of both arms a strategy returns — per
//! arm, trajectory segments with start times, gripper events with piece
//! ids, explicit waits — and its final verification.
//!
//! A timeline starts at t = 0 at the arm's home and is contiguous: each
//! segment starts when and where the previous one ended ([`ArmTimeline::push`]
//! and [`ArmTimeline::wait_until`] are the only ways to extend it).
//! [`ExecutionPlan::verify`] joins each timeline into one trajectory, takes
//! the carrying intervals from the gripper events, and runs the cell's pair
//! check over the whole plan: every strategy calls it before returning.

use crate::error::{GmpError, Result};
use crate::rounds::{Motion, PlannedSegment};
use crate::task::PieceId;
use serde::Serialize;
use tma_cell::trajectory::JointTrajectory;
use tma_cell::trajectory_pair::ArmMotion;
use tma_cell::{Arm, Cell, JointVector};

/// Open or close.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum GripperAction {
    /// Close on the piece (it is carried from now).
    Close,
    /// Open (the piece is released).
    Open,
}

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
}

impl ArmTimeline {
    /// An empty timeline at the arm's home.
    pub fn new(arm: &Arm) -> Self {
        Self {
            arm: arm.name.clone(),
            index: arm.index,
            start: arm.home,
            segments: Vec::new(),
            gripper: Vec::new(),
        }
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
            .map(|(close, p)| {
                (
                    d,
                    if close {
                        GripperAction::Close
                    } else {
                        GripperAction::Open
                    },
                    p,
                )
            })
            .into_iter()
            .collect();
        self.push(s.motion.clone(), s.trajectory.clone(), &ev);
    }

    /// Appends every segment of a round motion.
    pub fn push_round(&mut self, m: &crate::rounds::RoundMotion) {
        for s in &m.segments {
            self.push_planned(s);
        }
    }

    /// Appends a re-timed part `[from_s, to_s]` of a round motion: `trajectory`
    /// follows the round's trajectory under `warp` (plan time from the segment
    /// start → round time); the round's gripper events in the part are mapped
    /// through the warp. An event exactly at `from_s` belongs to the part
    /// before (pass `from_s < 0` to include it).
    pub fn push_part(
        &mut self,
        m: &crate::rounds::RoundMotion,
        round: usize,
        (from_s, to_s): (f64, f64),
        trajectory: JointTrajectory,
        warp: &crate::retime::Warp,
    ) {
        if trajectory.duration() <= 1e-9 {
            return;
        }
        let ev: Vec<_> = m
            .events()
            .into_iter()
            .filter(|(t, _, _)| *t > from_s && *t <= to_s + 1e-9)
            .map(|(t, a, p)| (warp.inverse(t).clamp(0.0, trajectory.duration()), a, p))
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

/// The strategies.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Strategy {
    /// One arm does all its pieces, then the other.
    Sequential,
    /// Rounds together; on a collision, both to the safe point, then one after the other.
    Hybrid,
    /// Rounds together; on a collision, master straight, slave beside it, then swap.
    Parallel,
    /// Rounds together; on a collision, the cheapest delay of one arm.
    Coordinated,
}

impl Strategy {
    /// Every strategy.
    pub const ALL: [Strategy; 4] = [
        Strategy::Sequential,
        Strategy::Hybrid,
        Strategy::Parallel,
        Strategy::Coordinated,
    ];

    /// The name used on the command line and in JSON.
    pub fn name(self) -> &'static str {
        match self {
            Strategy::Sequential => "sequential",
            Strategy::Hybrid => "hybrid",
            Strategy::Parallel => "parallel",
            Strategy::Coordinated => "coordinated",
        }
    }
}

impl std::str::FromStr for Strategy {
    type Err = String;
    fn from_str(s: &str) -> std::result::Result<Self, String> {
        Strategy::ALL
            .into_iter()
            .find(|x| x.name() == s)
            .ok_or_else(|| {
                format!(
                    "unknown strategy `{s}` (expected sequential, hybrid, parallel or coordinated)"
                )
            })
    }
}

/// How a predicted collision was resolved.
#[derive(Clone, Debug, PartialEq, Serialize)]
#[serde(tag = "how", rename_all = "snake_case")]
pub enum Resolution {
    /// Sequential execution: never simultaneous.
    Sequential,
    /// Both to the safe point (time into the round), then `first`, then the other.
    SafePoint {
        /// Safe point, s into the round's planned trajectories.
        at_s: f64,
        /// The arm that finished first.
        first: String,
        /// Candidates the search evaluated.
        evaluations: usize,
    },
    /// The slave waited beside (or away from) the master.
    MasterSlave {
        /// Each hand-over: master, and where the slave waited.
        steps: Vec<String>,
    },
    /// The round could not be shared: one arm after the other, the waiting
    /// arm parked out of the way where it blocked.
    Alone {
        /// The arm that went first.
        first: String,
        /// The arms that parked.
        parked: Vec<String>,
    },
    /// One arm delayed.
    Delay {
        /// The delayed arm.
        arm: String,
        /// Where in its round trajectory it paused, s (0: at the start).
        at_s: f64,
        /// How long, s.
        delay_s: f64,
    },
}

/// The final check of a plan.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct PlanCheck {
    /// Closest approach of the arms over the plan, m.
    pub closest_m: f64,
    /// Between the check's samples the distance stays above this, m.
    pub guarantee_m: f64,
    /// States evaluated.
    pub steps: usize,
}

/// A timed, verified plan of both arms.
#[derive(Clone, Debug)]
pub struct ExecutionPlan {
    /// The strategy that made it.
    pub strategy: Strategy,
    /// The two timelines, in sequence order.
    pub arms: [ArmTimeline; 2],
    /// Per round, the collision simultaneous execution would have had.
    pub predicted: Vec<Option<crate::verify::PredictedCollision>>,
    /// Per round, how it was executed (`None`: simply together).
    pub resolutions: Vec<Option<Resolution>>,
    /// The final check.
    pub check: PlanCheck,
}

impl ExecutionPlan {
    /// When the last arm finishes, s.
    pub fn makespan_s(&self) -> f64 {
        self.arms[0].end_s().max(self.arms[1].end_s())
    }

    /// Builds and verifies a plan (the pair check over the joined timelines).
    pub fn verified(
        cell: &Cell,
        strategy: Strategy,
        arms: [ArmTimeline; 2],
        predicted: Vec<Option<crate::verify::PredictedCollision>>,
        resolutions: Vec<Option<Resolution>>,
    ) -> Result<Self> {
        for a in &arms {
            let mut at = a.start;
            for s in &a.segments {
                let gap = s
                    .trajectory
                    .start()
                    .iter()
                    .zip(&at)
                    .map(|(x, y)| (x - y).abs())
                    .fold(0.0, f64::max);
                if gap > 1e-6 {
                    return Err(GmpError::Discontinuous {
                        strategy: strategy.name(),
                        arm: a.arm.clone(),
                        time_s: s.start_s,
                        gap_rad: gap,
                    });
                }
                at = s.trajectory.end();
            }
        }
        let (ta, tb) = (arms[0].trajectory(), arms[1].trajectory());
        let (ca, cb) = (arms[0].carrying(), arms[1].carrying());
        let piece = cell.carried_piece();
        let a = ArmMotion {
            arm: &cell.arms[arms[0].index],
            trajectory: &ta,
            carrying: &ca,
            piece,
        };
        let b = ArmMotion {
            arm: &cell.arms[arms[1].index],
            trajectory: &tb,
            carrying: &cb,
            piece,
        };
        let rep = cell.check_trajectory_pair(&a, &b, &cell.pair_check_options());
        if let Some(c) = rep.collision {
            return Err(GmpError::PlanCollides {
                strategy: strategy.name(),
                time_s: c.time,
                link_a: c.link_a,
                link_b: c.link_b,
                distance_m: c.distance,
            });
        }
        let check = PlanCheck {
            closest_m: rep.closest.distance,
            guarantee_m: rep.guarantee,
            steps: rep.steps,
        };
        Ok(Self {
            strategy,
            arms,
            predicted,
            resolutions,
            check,
        })
    }
}
