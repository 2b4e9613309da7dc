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
/// and ignores the scene's pieces (the real motion planner does not), so it
/// keeps the scene contract of [`ArmPlanner`] trivially. A target's grasp is
/// solved from home, as the motion planner's, so a motion depends on its
/// start and goal only, never on the motions before it.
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
        match goal {
            Goal::Pick(p) => way.extend(self.grasp(arm, &p.pick, &arm.home, goal)?),
            Goal::Place(p) => way.extend(self.grasp(arm, &p.place, &arm.home, goal)?),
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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scenario::{sequence, Sharing};

    #[test]
    fn a_motion_to_a_piece_ends_where_its_goal_says_from_anywhere() {
        let cell = match Cell::load(concat!(env!("CARGO_MANIFEST_DIR"), "/../../models")) {
            Ok(c) => c,
            Err(e) => panic!("{e}"),
        };
        let planner = SimplePlanner::new(&cell);
        let Some(seq) = sequence(&cell, 6, 3, Sharing::Nearest) else {
            panic!("no task")
        };
        let (arm, pieces) = (&cell.arms[0], &seq.per_arm[0]);
        let plan = |from: &JointVector, goal: Goal| match planner.plan(
            arm,
            from,
            &goal,
            &Scene::default(),
        ) {
            Ok(t) => t,
            Err(e) => panic!("{e}"),
        };
        let target = &pieces[0];
        let direct = plan(&arm.home, Goal::Pick(target));
        assert_eq!(direct.start(), arm.home);
        for other in &pieces[1..] {
            let at_pick = plan(&arm.home, Goal::Pick(other)).end();
            let at_place = plan(&at_pick, Goal::Place(other)).end();
            for from in [at_pick, at_place] {
                let t = plan(&from, Goal::Pick(target));
                assert_eq!((t.start(), t.end()), (from, direct.end()));
            }
        }
    }
}
