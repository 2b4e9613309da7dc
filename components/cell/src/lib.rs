//! `tma-cell`: the two-arm cell of TMA-rs — model, kinematics, IK, collision,
//! trajectories, generated MJCF and scenarios.
//!
//! # Entry points
//! * [`Cell::load`]`("models")` reads `models/cell.toml` and the iiwa URDF it
//!   names; [`Cell::arm`]`("left")` gives an [`Arm`].
//! * Kinematics: [`Arm::fk`] (every link frame + TCP, world), [`Arm::fk_tcp`].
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
pub mod ik;
pub mod mjcf;
pub mod reach;
pub mod scenario;
pub mod simple_round;
mod toml_reader;
pub mod trajectory;
pub mod trajectory_pair;

pub use arm_model::{ArmModel, FrameId, JointVector, DOF};
pub use benches::benches;
pub use cell::{top_down, Arm, Cell};
pub use config::{CellConfig, PickArea, Slot};
pub use environment::Environment;
pub use error::{CellError, Result};
pub use fk::ArmFrames;
pub use frame::Frame;
pub use geometry::Capsule;
