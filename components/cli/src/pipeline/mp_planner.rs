//! [`MpPlanner`]: the real per-arm motion planners (`tma-motion-planner`) as
//! the GMP's [`ArmPlanner`], in process. Each goal is asked for as the GMP's
//! [`motion_for`] maps it, the same motion the GMP's bus planner sends as a
//! `motion_segment_t`.

use std::sync::{Arc, Mutex};
use tma_cell::table_pieces::Scene;
use tma_cell::trajectory::JointTrajectory;
use tma_cell::{Arm, Cell, JointVector};
use tma_global_motion_planner::{motion_for, ArmPlanner, GmpError, Goal, Result};
use tma_motion_planner::{MotionPlanner, PlannerConfig};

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
    fn plan(
        &self,
        arm: &Arm,
        from: &JointVector,
        goal: &Goal,
        scene: &Scene,
    ) -> Result<JointTrajectory> {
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
            .plan_one_in(from, &motion_for(&self.cell, goal), scene)
            .map_err(|e| fail(e.to_string()))
    }
}

#[cfg(test)]
#[path = "mp_planner_tests.rs"]
mod tests;
