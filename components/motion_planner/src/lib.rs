//! `tma-motion-planner`: the per-arm motion planner MP_k of TMA — reachability,
//! time estimates and pick-and-place trajectories for one iiwa of the cell.
//!
//! # Entry points
//! * [`MotionPlanner::new`]`(cell, "left", PlannerConfig::from_cell(&cell))` — one per arm.
//! * [`MotionPlanner::estimate`]`(&[NodeSpec])` → [`Estimates`]: per-node
//!   reachability (with the reason) and the time / TCP-distance matrices the
//!   task planner optimises over. What an arc covers: [`estimate`].
//! * [`MotionPlanner::plan`]`(&start_q, &[Motion])` → one
//!   [`tma_cell::trajectory::JointTrajectory`] per motion. The estimate of an
//!   arc equals the planned duration of the same motion exactly.
//! * [`service::Service`]: LCM messages ↔ the library, used by the
//!   `tma-motion-planner --arm left|right` binary.
//!
//! # How a motion is made
//! Joint-space transfer between approach poses ([`path`], RRT-Connect
//! [`rrt`] when the straight joint line collides, [`clearance`]),
//! straight-line Cartesian descend / lift by a differential-IK QP
//! ([`diff_ik`], clarabel), time-optimal parameterisation under the scaled
//! joint velocity and acceleration limits ([`time_param`]).
#![warn(missing_docs)]

pub mod benches;
pub mod clearance;
pub mod config;
pub mod diff_ik;
pub mod error;
pub mod estimate;
pub mod path;
pub mod planner;
pub mod rrt;
pub mod service;
pub mod time_param;

#[cfg(test)]
mod scene_tests;
#[cfg(test)]
mod test_cell;
#[cfg(test)]
mod tests;

pub use benches::benches;
pub use config::PlannerConfig;
pub use error::{PlanError, Result};
pub use estimate::{ArcEstimate, Estimates};
pub use planner::{Motion, MotionPlanner, NodeKind, NodeMotion, NodeSpec};
