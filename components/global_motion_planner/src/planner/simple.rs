//! [`SimplePlanner`]: a reference [`ArmPlanner`] on `tma-cell` alone — IK
//! waypoints joined by rest-to-rest joint cubics, as in
//! [`tma_cell::simple_round`] — on which the strategies are tested.

use crate::error::{GmpError, Result};
use crate::planner::{ArmPlanner, Goal};
use tma_cell::trajectory::JointTrajectory;
use tma_cell::{Arm, Cell, JointVector};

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
