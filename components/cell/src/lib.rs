//! `tma-cell`: the two-arm cell of TMA-rs — model, kinematics, IK, collision,
//! trajectories, generated MJCF and scenarios. See `docs/cell.md` for the
//! geometry and calibration.
//!
//! # Entry points
//! * Loading: [`Cell::load`]`("models")` reads `models/cell.toml` and the iiwa
//!   URDF it names ([`Cell::from_files`] with explicit paths); [`Cell::arm`]`("left")`
//!   gives an [`Arm`]. Bad input is a [`CellError`] naming file, field, expectation.
//! * Kinematics: [`Arm::fk`] (all link frames + palm + TCP, world),
//!   [`Arm::fk_tcp`]; [`ArmModel::ik_nearest`], [`ArmModel::ik_all`],
//!   [`ArmModel::ik_at`] (base frame, analytic over the arm angle).
//! * Motion planner: [`Cell::grasp_pose`] / [`Cell::approach_pose`],
//!   [`Cell::reach`] (IK nearest a seed, clear of environment and self),
//!   [`Cell::reach_piece`] (over the piece's symmetric grasp yaws),
//!   [`Cell::check_static`], [`Cell::environment_distance`], [`Cell::self_distance`],
//!   [`Arm::point_to_point`], [`Cell::simple_round`], [`ArmModel::motion_radii`].
//! * Global motion planner: [`trajectory::JointTrajectory`] (the shared
//!   trajectory type), [`Cell::check_trajectory_pair`] with
//!   [`trajectory_pair::ArmMotion`] (which links, what time, what distance),
//!   [`Cell::arm_arm_distance`] (with carried pieces), and the allocation-free
//!   [`Arm::shapes`] + [`collision::arm_arm_distance`] / [`collision::arm_arm_clear`].
//! * Task planner / CLI: [`scenario::Scenario`] (`random`, `load`, `check` →
//!   which arms can handle each piece).
//! * Pieces as obstacles: [`TablePiece`], [`table_pieces::Scene`] (what a
//!   motion keeps clear of), [`Cell::check_trajectory_pieces`] (a plan against
//!   the pieces lying on the table, with windows of time).
//! * Simulation bridge: [`mjcf::generate`] (the model of a cell and a task) and its naming table.
//! * Benchmarks: [`benches`] (`fk`, `ik`, `arm_arm_distance`,
//!   `arm_arm_distance_shapes`, `trajectory_pair_check`).
//!
//! Frames: the world is the cell file's frame (origin at the table-top centre,
//! z up); link frame `k` of an arm is the frame at the origin of joint `k`
//! ([`FrameId`]), exactly the body frame `<arm>_link<k>` of the generated MJCF.
#![warn(missing_docs)]

pub mod arm_model;
pub mod arm_shapes;
mod benches;
pub mod cell;
pub mod collision;
pub mod config;
pub mod distance_capsule_capsule;
pub mod environment;
pub mod error;
pub mod fk;
pub mod frame;
pub mod geometry;
pub mod hermite;
pub mod ik;
pub mod mjcf;
pub mod reach;
pub mod scenario;
pub mod simple_round;
pub mod table_pieces;
mod toml_reader;
pub mod trajectory;
pub mod trajectory_pair;
pub mod trajectory_pieces;

pub use arm_model::{ArmModel, FrameId, JointVector, DOF};
pub use benches::benches;
pub use cell::{top_down, Arm, Cell};
pub use config::{CellConfig, PickArea, PlaceArea, Slot};
pub use environment::Environment;
pub use error::{CellError, ProblemKind, Result, TaskProblem};
pub use fk::ArmFrames;
pub use frame::Frame;
pub use geometry::Capsule;
pub use table_pieces::TablePiece;
