//! [`PlannerConfig`]: the motion planner's parameters, made for a cell by
//! [`PlannerConfig::from_cell`]: the dwells from the cell file (which the
//! global motion planner reads too), the rest the planner's own (everything
//! else — limits, scalings, approach height, margins — the planner takes
//! from the cell itself).

use tma_cell::Cell;

/// Parameters of a [`crate::MotionPlanner`]. Every field carries its unit.
#[derive(Clone, Debug, PartialEq)]
pub struct PlannerConfig {
    /// Time the arm stands still at a pick while the gripper closes, s (the
    /// cell file's `[motion] grasp_dwell_s`).
    pub grasp_dwell_s: f64,
    /// Time the arm stands still at a place while the gripper opens, s (the
    /// cell file's `[motion] release_dwell_s`).
    pub release_dwell_s: f64,
    /// Spacing of the differential-IK waypoints along a Cartesian line, m.
    pub cartesian_step_m: f64,
    /// Largest allowed TCP deviation from the Cartesian line at a waypoint, m.
    pub cartesian_tolerance_m: f64,
    /// Joint-space time step the differential-IK QP assumes per waypoint, s:
    /// its joint velocity bound is `|Δq_j| ≤ v_j · cartesian_dt_s`.
    pub cartesian_dt_s: f64,
    /// Distance kept from the joint position limits by the differential IK, rad.
    pub joint_limit_margin_rad: f64,
    /// Wall-clock limit of one RRT-Connect search, s.
    pub rrt_time_limit_s: f64,
    /// Joint-space step of RRT-Connect's extend, rad (Euclidean norm).
    pub rrt_step_rad: f64,
    /// Shortcutting attempts after RRT-Connect found a path.
    pub rrt_shortcut_attempts: usize,
    /// Seed of the RRT's random generator (mixed with the two end configurations,
    /// so a given pair always gets the same path).
    pub rrt_seed: u64,
}

impl PlannerConfig {
    /// The configuration for `cell`: its file's dwells and the planner's own
    /// defaults for the rest.
    pub fn from_cell(cell: &Cell) -> Self {
        Self {
            grasp_dwell_s: cell.config.grasp_dwell_s,
            release_dwell_s: cell.config.release_dwell_s,
            cartesian_step_m: 0.01,
            cartesian_tolerance_m: 1e-3,
            cartesian_dt_s: 0.05,
            joint_limit_margin_rad: 1e-3,
            rrt_time_limit_s: 1.0,
            rrt_step_rad: 0.1,
            rrt_shortcut_attempts: 60,
            rrt_seed: 0x7d3a_2b19,
        }
    }
}
