//! [`Dispatch`]: what the GMP sends the bridges for one [`ExecutionPlan`],
//! and when, on the bridge clock (no I/O).
//!
//! The bridges replace a running trajectory with a new one and refuse one
//! that does not start where the arm is, so the exact timing of the two arms
//! comes from sending each arm ONE trajectory for its whole timeline
//! ([`crate::plan::timeline::ArmTimeline::trajectory`]: segments joined, waits as holds),
//! both with the same `start_utime` (bridge clock, µs) = bridge time + a
//! lead. Gripper commands are sent when the bridge clock reaches them: a
//! close belongs to the end of a to-pick, which ends with the motion
//! planner's grasp dwell, so it goes at event − grasp dwell / 2, while the
//! arm stands at the grasp; an open likewise inside the release dwell.

use crate::plan::motion::GripperAction;
use crate::plan::ExecutionPlan;
use crate::task::PieceId;
use tma_bus::runtime::now_utime;
use tma_cell::trajectory::JointTrajectory;
use tma_cell::Cell;
use tma_lcmtypes::{channels, tma};
use tma_wire::convert::trajectory_to_msg;

/// The dwells the motion planners end a to-pick and a to-place with, s: the
/// cell file's `[motion] grasp_dwell_s` and `release_dwell_s`, which the
/// motion planners read too.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Dwells {
    /// At a pick, s.
    pub grasp_s: f64,
    /// At a place, s.
    pub release_s: f64,
}

impl Dwells {
    /// The dwells of `cell`'s file.
    pub fn from_cell(cell: &Cell) -> Self {
        Self {
            grasp_s: cell.config.grasp_dwell_s,
            release_s: cell.config.release_dwell_s,
        }
    }
}

/// One gripper command of the plan.
#[derive(Clone, Debug, PartialEq)]
pub struct GripperStep {
    /// The arm.
    pub arm: String,
    /// When it is sent, s of plan time.
    pub at_s: f64,
    /// Open or close.
    pub action: GripperAction,
    /// The piece.
    pub piece: PieceId,
    /// The id its status echoes.
    pub command_id: i64,
}

/// The whole-timeline trajectories and the gripper schedule of a plan.
#[derive(Clone, Debug)]
pub struct Dispatch {
    /// Bridge time of plan time 0, s.
    pub start_s: f64,
    /// Per plan arm: name, trajectory id, the timeline as one trajectory from t = 0.
    pub arms: Vec<(String, i64, JointTrajectory)>,
    /// Gripper commands by time.
    pub gripper: Vec<GripperStep>,
    sent: usize,
}

impl Dispatch {
    /// The dispatch of `plan` starting at bridge time `start_s`; ids count up from `first_id`.
    pub fn new(plan: &ExecutionPlan, start_s: f64, dwells: Dwells, first_id: i64) -> Self {
        let mut id = first_id;
        let mut next = || {
            id += 1;
            id
        };
        let arms = plan
            .arms
            .iter()
            .map(|a| (a.arm.clone(), next(), a.trajectory()))
            .collect();
        let mut gripper: Vec<GripperStep> = plan
            .arms
            .iter()
            .flat_map(|a| a.gripper.iter().map(move |e| (a, e)))
            .map(|(a, e)| GripperStep {
                arm: a.arm.clone(),
                at_s: match e.action {
                    GripperAction::Close => e.time_s - 0.5 * dwells.grasp_s,
                    GripperAction::Open => e.time_s - 0.5 * dwells.release_s,
                }
                .max(0.0),
                action: e.action,
                piece: e.piece,
                command_id: 0,
            })
            .collect();
        gripper.sort_by(|a, b| a.at_s.total_cmp(&b.at_s));
        for g in &mut gripper {
            g.command_id = next();
        }
        Self {
            start_s,
            arms,
            gripper,
            sent: 0,
        }
    }

    /// The trajectory messages, one per arm, on `ARM_TRAJECTORY_<ARM>`.
    pub fn trajectories(&self) -> Vec<(String, tma::JointTrajectory)> {
        let start_utime = (self.start_s * 1e6).round() as i64;
        self.arms
            .iter()
            .map(|(arm, id, t)| {
                let mut m = trajectory_to_msg(t, arm);
                m.trajectory_id = *id;
                m.start_utime = start_utime;
                (channels::arm_trajectory(arm), m)
            })
            .collect()
    }

    /// The gripper commands that came due by bridge time `bridge_s` and were
    /// not returned before, with their channels.
    pub fn due(&mut self, bridge_s: f64) -> Vec<(String, tma::GripperCommand)> {
        let mut out = Vec::new();
        while let Some(g) = self.gripper.get(self.sent) {
            if self.start_s + g.at_s > bridge_s {
                break;
            }
            out.push((
                channels::gripper_command(&g.arm),
                tma::GripperCommand {
                    utime: now_utime(),
                    command_id: g.command_id,
                    arm: g.arm.clone(),
                    action: match g.action {
                        GripperAction::Close => tma::GripperCommand::ACTION_CLOSE,
                        GripperAction::Open => tma::GripperCommand::ACTION_OPEN,
                    },
                    position: 0.0,
                    speed: 1.0,
                    force: 1.0,
                    ..Default::default()
                },
            ));
            self.sent += 1;
        }
        out
    }

    /// The ids of the plan's gripper commands (only the opens with `opens_only`),
    /// which a [`crate::execution::monitor::Monitor`] watches for.
    pub fn command_ids(&self, opens_only: bool) -> Vec<i64> {
        self.gripper
            .iter()
            .filter(|g| !opens_only || g.action == GripperAction::Open)
            .map(|g| g.command_id)
            .collect()
    }

    /// Whether every gripper command has been returned by [`Dispatch::due`].
    pub fn all_sent(&self) -> bool {
        self.sent == self.gripper.len()
    }
}

/// A trajectory holding `q` (the arm's measured position): what stops an arm.
pub fn hold(arm: &str, id: i64, q: &[f64]) -> tma::JointTrajectory {
    let row = q.to_vec();
    tma::JointTrajectory {
        utime: now_utime(),
        trajectory_id: id,
        arm: arm.to_string(),
        start_utime: 0,
        num_points: 2,
        num_joints: q.len() as i32,
        time_s: vec![0.0, 0.1],
        position: vec![row.clone(), row],
        velocity: vec![vec![0.0; q.len()]; 2],
        ..Default::default()
    }
}

#[cfg(test)]
#[path = "dispatch_tests.rs"]
mod tests;
