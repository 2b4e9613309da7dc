//! The plan a strategy returns and what it is made of.
//!
//! * [`ExecutionPlan`] (here): both arms' [`timeline::ArmTimeline`]s, per
//!   round the collision simultaneous execution would have had and how it
//!   was resolved ([`Resolution`]), and the final check ([`PlanCheck`]).
//!   [`ExecutionPlan::verified`] joins each timeline into one trajectory,
//!   takes the carrying intervals from the gripper events, and runs the
//!   cell's pair check over the whole plan: every strategy calls it before
//!   returning.
//! * [`rounds`]: the motion of each arm in each round, as the motion
//!   planner plans it ([`rounds::plan_rounds`]) — what verification checks
//!   and the strategies start from.
//! * [`table`]: which pieces lie on the table during a motion.
//! * [`timeline`]: one arm's timed segments, gripper events and waits.
//! * [`motion`]: what a segment and a gripper do ([`motion::Motion`],
//!   [`motion::GripperAction`]).

pub mod motion;
pub mod rounds;
pub mod table;
pub mod timeline;

use crate::error::{GmpError, Result};
use crate::plan::timeline::ArmTimeline;
use crate::strategy::Strategy;
use crate::verify::PredictedCollision;
use serde::Serialize;
use tma_cell::trajectory_pair::ArmMotion;
use tma_cell::Cell;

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
    /// Asynchronous execution could not be kept (`why`): the task ran in
    /// rounds, as the coordinated strategy runs it.
    Rounds {
        /// What stopped it.
        why: String,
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
    /// Closest approach of an arm or carried piece to a piece lying on the
    /// table, m (`None`: no piece lay near enough to measure).
    pub piece_closest_m: Option<f64>,
}

/// A timed, verified plan of both arms.
#[derive(Clone, Debug)]
pub struct ExecutionPlan {
    /// The strategy that made it.
    pub strategy: Strategy,
    /// The two timelines, in sequence order.
    pub arms: [ArmTimeline; 2],
    /// Per round, the collision simultaneous execution would have had.
    pub predicted: Vec<Option<PredictedCollision>>,
    /// Per round, how it was executed (`None`: simply together).
    pub resolutions: Vec<Option<Resolution>>,
    /// The final check.
    pub check: PlanCheck,
}

impl std::fmt::Display for Resolution {
    /// One line for people, e.g. "right waits 21.40 s at 0.00 s".
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Resolution::Sequential => write!(f, "one arm after the other"),
            Resolution::SafePoint { at_s, first, .. } => {
                write!(
                    f,
                    "both to the safe point at {at_s:.2} s, then {first} first"
                )
            }
            Resolution::MasterSlave { steps } => {
                write!(f, "master and slave: {}", steps.join(", "))
            }
            Resolution::Alone { first, parked } if parked.is_empty() => {
                write!(f, "{first} alone first")
            }
            Resolution::Alone { first, parked } => {
                write!(f, "{first} alone first, {} parked", parked.join(", "))
            }
            Resolution::Rounds { why } => write!(f, "in rounds ({why})"),
            Resolution::Delay { arm, at_s, delay_s } => {
                write!(f, "{arm} waits {delay_s:.2} s at {at_s:.2} s")
            }
        }
    }
}

impl ExecutionPlan {
    /// When the last arm finishes, s.
    pub fn makespan_s(&self) -> f64 {
        self.arms[0].end_s().max(self.arms[1].end_s())
    }

    /// Builds and verifies a plan: the pair check over the joined timelines,
    /// then both arms against the pieces lying on the table ([`crate::verify::pieces`]).
    pub fn verified(
        cell: &Cell,
        strategy: Strategy,
        arms: [ArmTimeline; 2],
        predicted: Vec<Option<PredictedCollision>>,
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
        let pieces = crate::verify::pieces::check_pieces(cell, &arms).map_err(|(arm, c)| {
            GmpError::PlanHitsPiece {
                strategy: strategy.name(),
                arm,
                link: c.link,
                piece: c.piece,
                time_s: c.time,
                distance_m: c.distance,
            }
        })?;
        let check = PlanCheck {
            closest_m: rep.closest.distance,
            guarantee_m: rep.guarantee,
            steps: rep.steps,
            piece_closest_m: pieces.map(|c| c.distance),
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

#[cfg(test)]
mod tests {
    use super::Resolution;

    #[test]
    fn resolutions_read_as_one_line() {
        let delay = Resolution::Delay {
            arm: "right".into(),
            at_s: 0.0,
            delay_s: 21.4,
        };
        assert_eq!(delay.to_string(), "right waits 21.40 s at 0.00 s");
        let rounds = Resolution::Rounds {
            why: "no delay clears a conflict".into(),
        };
        assert_eq!(rounds.to_string(), "in rounds (no delay clears a conflict)");
        let alone = Resolution::Alone {
            first: "left".into(),
            parked: vec!["right".into()],
        };
        assert_eq!(alone.to_string(), "left alone first, right parked");
    }
}
