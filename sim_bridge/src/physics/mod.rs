//! The two-arm cell in physics, as a library (no I/O).
//!
//! Entry point: [`CellSim`] — load the generated MJCF with an [`ArmSpec`] per
//! arm, then [`CellSim::execute`] joint trajectories ([`ArmTrajectory`]),
//! [`CellSim::brake`] a braking stop ([`Braking`]), [`CellSim::gripper`]
//! open/close (a grasp switches a weld on in place),
//! [`CellSim::run_until`] a simulated time, and read [`CellSim::arm_status`],
//! [`CellSim::piece_pose`] and [`CellSim::contacts`] (classified,
//! [`ContactKind`]). What the model must contain is in [`layout`].

pub mod braking;
pub mod cell_sim;
pub mod contacts;
pub mod culling;
pub mod error;
pub mod layout;
pub mod resting;
pub mod servo;
pub mod status;
pub mod trajectory;

pub use braking::Braking;
pub use cell_sim::{CellSim, SimOptions};
pub use contacts::{CellContact, ContactKind};
pub use error::PhysicsError;
pub use layout::{ArmSpec, BodyOwner, CellLayout};
pub use servo::ServoGains;
pub use status::{ArmStatus, GripperCommand, TrajectoryProgress};
pub use trajectory::{ArmTrajectory, Setpoint};
