//! [`ArmPlanner`]: what the GMP needs from a per-arm motion planner, and
//! [`SimplePlanner`], a reference implementation on `tma-cell` alone (IK
//! waypoints joined by rest-to-rest joint cubics, as in
//! [`tma_cell::simple_round`]).
//!
//! The GMP plans nothing itself: it asks for one motion at a time (to a
//! piece's pick, to its place, home, or to a joint target such as the
//! parallel strategy's aside pose) and coordinates the answers in time. The
//! trait keeps the GMP independent of how the motion planner works, so the
//! strategies are tested on [`SimplePlanner`] and run on `tma-motion-planner`.

use crate::error::{GmpError, Result};
use crate::task::PieceTask;
use tma_cell::trajectory::JointTrajectory;
use tma_cell::{Arm, Cell, JointVector};

/// Where a motion should end.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Goal<'a> {
    /// The grasp pose of a piece at its pick pose (gripper open, then closes).
    Pick(&'a PieceTask),
    /// The grasp pose of a piece at its place slot (carrying it, then opens).
    Place(&'a PieceTask),
    /// The arm's home configuration.
    Home,
    /// A joint configuration (the parallel strategy's aside or retreat pose).
    Joints(JointVector),
}

impl Goal<'_> {
    /// A short human name for errors and logs.
    pub fn describe(&self) -> String {
        match self {
            Goal::Pick(p) => format!("the motion to the pick of piece {}", p.id),
            Goal::Place(p) => format!("the motion to the place of piece {}", p.id),
            Goal::Home => "the motion home".into(),
            Goal::Joints(_) => "the motion to a joint target".into(),
        }
    }
}

/// A per-arm motion planner as the GMP uses it.
pub trait ArmPlanner {
    /// A trajectory of `arm` from rest at `from` to rest at `goal`, starting
    /// at t = 0. It must start exactly at `from` and end exactly at the goal.
    fn plan(&self, arm: &Arm, from: &JointVector, goal: &Goal) -> Result<JointTrajectory>;
}

/// Reference planner: IK waypoints (lift from a grasp, above the target,
/// the target) joined by the cell's rest-to-rest cubics at the cell's
/// velocity and acceleration scalings. Checks no obstacles between waypoints
/// (the real motion planner does).
#[derive(Clone, Copy, Debug)]
pub struct SimplePlanner<'c> {
    /// The cell.
    pub cell: &'c Cell,
}

impl<'c> SimplePlanner<'c> {
    /// A planner on `cell`.
    pub fn new(cell: &'c Cell) -> Self {
        Self { cell }
    }

    fn fail(arm: &Arm, goal: &Goal, reason: impl std::fmt::Display) -> GmpError {
        GmpError::Planning {
            arm: arm.name.clone(),
            motion: goal.describe(),
            reason: reason.to_string(),
        }
    }

    /// The waypoint above `from` when `from` is lower than the approach height
    /// (at a grasp), so the arm lifts straight up before travelling.
    fn lift(&self, arm: &Arm, from: &JointVector, goal: &Goal) -> Result<Option<JointVector>> {
        let c = self.cell;
        let tcp = arm.fk_tcp(from);
        let above = c.table_top() + c.config.approach_height + 0.5 * c.piece_size().z;
        if tcp.p.z >= above - 1e-3 {
            return Ok(None);
        }
        let mut up = tcp;
        up.p.z = above;
        c.reach(arm, &up, from)
            .map(|s| Some(s.q))
            .map_err(|e| Self::fail(arm, goal, e))
    }

    /// Approach and grasp configurations for a piece lying at `pose`.
    fn grasp(
        &self,
        arm: &Arm,
        pose: &tma_cell::simple_round::PlanarPose,
        seed: &JointVector,
        goal: &Goal,
    ) -> Result<[JointVector; 2]> {
        let c = self.cell;
        let (grasp, yaw) = c
            .reach_piece(arm, pose, seed)
            .map_err(|e| Self::fail(arm, goal, e))?;
        let above = c
            .reach(arm, &c.approach_pose(pose.x, pose.y, yaw), &grasp.q)
            .map_err(|e| Self::fail(arm, goal, e))?;
        Ok([above.q, grasp.q])
    }
}

impl ArmPlanner for SimplePlanner<'_> {
    fn plan(&self, arm: &Arm, from: &JointVector, goal: &Goal) -> Result<JointTrajectory> {
        let c = self.cell;
        let mut way = vec![*from];
        if let Some(up) = self.lift(arm, from, goal)? {
            way.push(up);
        }
        let seed = way[way.len() - 1];
        match goal {
            Goal::Pick(p) => way.extend(self.grasp(arm, &p.pick, &seed, goal)?),
            Goal::Place(p) => way.extend(self.grasp(arm, &p.place, &seed, goal)?),
            Goal::Home => way.push(arm.home),
            Goal::Joints(q) => way.push(*q),
        }
        let (vs, acc) = (c.config.velocity_scaling, c.config.acceleration_scaling);
        let mut traj = JointTrajectory::hold(*from, 0.0);
        for w in way.windows(2) {
            traj = traj.then(&arm.point_to_point(&w[0], &w[1], vs, acc));
        }
        Ok(traj)
    }
}
