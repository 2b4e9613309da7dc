//! [`MpPlanner`]: the real per-arm motion planners (`tma-motion-planner`) as
//! the GMP's [`ArmPlanner`], in process; and [`motion_for`], the one mapping
//! from a GMP [`Goal`] to a motion-planner [`Motion`] (the bus planner sends
//! the same motions as `motion_segment_t`).

use crate::error::{GmpError, Result};
use crate::planner::{ArmPlanner, Goal};
use std::sync::{Arc, Mutex};
use tma_cell::trajectory::JointTrajectory;
use tma_cell::{Arm, Cell, JointVector};
use tma_motion_planner::{Motion, MotionPlanner, PlannerConfig};

/// The motion planner's motion for `goal`: a piece's pick or place is the
/// top-down grasp pose over its planar pose (the planner may turn it by π).
pub fn motion_for(cell: &Cell, goal: &Goal) -> Motion {
    match goal {
        Goal::Pick(p) => Motion::ToPick(cell.grasp_pose(p.pick.x, p.pick.y, p.pick.yaw)),
        Goal::Place(p) => Motion::ToPlace(cell.grasp_pose(p.place.x, p.place.y, p.place.yaw)),
        Goal::Home => Motion::ToHome,
        Goal::Joints(q) => Motion::ToJoints(*q),
    }
}

/// One [`MotionPlanner`] per cell arm behind a lock each (the planners cache
/// what they computed, so planning needs `&mut`).
pub struct MpPlanner {
    cell: Arc<Cell>,
    arms: Vec<Mutex<MotionPlanner>>,
}

impl MpPlanner {
    /// A planner for every arm of `cell` with `config`.
    pub fn new(cell: Arc<Cell>, config: PlannerConfig) -> Result<Self> {
        let arms = cell
            .arms
            .iter()
            .map(|a| {
                MotionPlanner::new(cell.clone(), &a.name, config.clone())
                    .map(Mutex::new)
                    .map_err(|e| GmpError::Planning {
                        arm: a.name.clone(),
                        motion: "the motion planner's set-up".into(),
                        reason: e.to_string(),
                    })
            })
            .collect::<Result<_>>()?;
        Ok(Self { cell, arms })
    }

    /// The planner of cell arm `index`, to ask for estimates.
    pub fn arm(&self, index: usize) -> Option<&Mutex<MotionPlanner>> {
        self.arms.get(index)
    }
}

impl ArmPlanner for MpPlanner {
    fn plan(&self, arm: &Arm, from: &JointVector, goal: &Goal) -> Result<JointTrajectory> {
        let fail = |reason: String| GmpError::Planning {
            arm: arm.name.clone(),
            motion: goal.describe(),
            reason,
        };
        let planner = self
            .arms
            .get(arm.index)
            .ok_or_else(|| fail(format!("the cell has no arm {}", arm.index)))?;
        let mut planner = planner
            .lock()
            .map_err(|_| fail("the planner's lock is poisoned".into()))?;
        planner
            .plan_one(from, &motion_for(&self.cell, goal))
            .map_err(|e| fail(e.to_string()))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::rounds::plan_rounds;
    use crate::scenario::random_sequence;

    #[test]
    fn real_planner_plans_every_round_of_a_random_task_from_rest_to_rest() {
        let cell =
            Arc::new(Cell::load(concat!(env!("CARGO_MANIFEST_DIR"), "/../../models")).unwrap());
        let planner = MpPlanner::new(cell.clone(), PlannerConfig::default()).unwrap();
        let task = random_sequence(&cell, 4, 7).expect("a reachable random task");
        let rounds = plan_rounds(&cell, &task, &planner).unwrap();
        assert_eq!(rounds.rounds.len(), task.rounds());
        for arm in &cell.arms {
            let q = arm.home;
            let t = planner.plan(arm, &q, &Goal::Home).unwrap();
            let near = |a: JointVector, b: JointVector| {
                a.iter().zip(&b).all(|(x, y)| (x - y).abs() < 1e-9)
            };
            assert!(near(t.start(), q) && near(t.end(), q));
        }
    }
}
