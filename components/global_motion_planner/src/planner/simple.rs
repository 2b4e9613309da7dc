//! [`SimplePlanner`]: a reference [`ArmPlanner`] on `tma-cell` alone — IK
//! waypoints joined by rest-to-rest joint cubics, as in
//! [`tma_cell::simple_round`] — on which the strategies are tested.

use crate::error::{GmpError, Result};
use crate::planner::{ArmPlanner, Goal};
use tma_cell::table_pieces::Scene;
use tma_cell::trajectory::JointTrajectory;
use tma_cell::{Arm, Cell, JointVector};

/// Steps of a straight descend or lift.
const VERTICAL_STEPS: usize = 4;

/// Reference planner: IK waypoints (lift straight up from a grasp, above the
/// target, straight down to the target) joined by the cell's rest-to-rest cubics at the cell's
/// velocity and acceleration scalings. Checks no obstacles between waypoints
/// and ignores the scene's pieces (the real motion planner does not).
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

    /// The waypoints straight above `from` up to the approach height when
    /// `from` is lower (at a grasp), so the arm lifts straight up before travelling.
    fn lift(&self, arm: &Arm, from: &JointVector, goal: &Goal) -> Result<Vec<JointVector>> {
        let c = self.cell;
        let tcp = arm.fk_tcp(from);
        let above = c.table_top() + c.config.approach_height + 0.5 * c.piece_size().z;
        if tcp.p.z >= above - 1e-3 {
            return Ok(Vec::new());
        }
        let mut up = tcp;
        up.p.z = above;
        self.vertical(arm, &tcp, &up, from, goal)
    }

    /// IK waypoints from `from` (reached at `seed`) to `to` along the straight
    /// line, [`VERTICAL_STEPS`] of them, `to` last: joint cubics between
    /// them keep the fingers within a millimetre of the line, as the motion
    /// planner's Cartesian descend does, so they clear the piece they go around.
    fn vertical(
        &self,
        arm: &Arm,
        from: &tma_cell::Frame,
        to: &tma_cell::Frame,
        seed: &JointVector,
        goal: &Goal,
    ) -> Result<Vec<JointVector>> {
        let mut q = *seed;
        let mut out = Vec::with_capacity(VERTICAL_STEPS);
        for k in 1..=VERTICAL_STEPS {
            let mut f = *to;
            f.p = from.p + (to.p - from.p) * (k as f64 / VERTICAL_STEPS as f64);
            q = self
                .cell
                .reach(arm, &f, &q)
                .map_err(|e| Self::fail(arm, goal, e))?
                .q;
            out.push(q);
        }
        Ok(out)
    }

    /// Approach and grasp configurations for a piece lying at `pose`.
    fn grasp(
        &self,
        arm: &Arm,
        pose: &tma_cell::simple_round::PlanarPose,
        seed: &JointVector,
        goal: &Goal,
    ) -> Result<Vec<JointVector>> {
        let c = self.cell;
        let (grasp, yaw) = c
            .reach_piece(arm, pose, seed)
            .map_err(|e| Self::fail(arm, goal, e))?;
        let top = c.approach_pose(pose.x, pose.y, yaw);
        let above = c
            .reach(arm, &top, &grasp.q)
            .map_err(|e| Self::fail(arm, goal, e))?;
        let mut way = vec![above.q];
        way.extend(self.vertical(
            arm,
            &top,
            &c.grasp_pose(pose.x, pose.y, yaw),
            &above.q,
            goal,
        )?);
        Ok(way)
    }
}

impl ArmPlanner for SimplePlanner<'_> {
    fn plan(
        &self,
        arm: &Arm,
        from: &JointVector,
        goal: &Goal,
        _scene: &Scene,
    ) -> Result<JointTrajectory> {
        let c = self.cell;
        let mut way = vec![*from];
        way.extend(self.lift(arm, from, goal)?);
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
