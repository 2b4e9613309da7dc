//! The physics layer's error type.

use crate::mujoco::MjError;

/// What can go wrong in the simulated cell.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum PhysicsError {
    /// MuJoCo failed (loading, a name lookup, a step).
    #[error(transparent)]
    MuJoCo(#[from] MjError),
    /// The model does not have the structure the cell needs (e.g. an arm actuator is not a torque motor).
    #[error("the model does not fit the cell: {reason}")]
    Structure {
        /// What is missing or wrong.
        reason: String,
    },
    /// No arm of that name.
    #[error("no arm named {name:?}")]
    UnknownArm {
        /// The name given.
        name: String,
    },
    /// No piece with that index.
    #[error("no piece #{index}")]
    UnknownPiece {
        /// The index given.
        index: usize,
    },
    /// A trajectory is not well formed (empty, ragged, not finite, times not increasing).
    #[error("malformed trajectory: {reason}")]
    Malformed {
        /// What is wrong.
        reason: String,
    },
    /// A trajectory has a different number of joints than the arm.
    #[error("trajectory for {arm} has {got} joints, the arm has {expected}")]
    WrongJointCount {
        /// The arm.
        arm: String,
        /// Joints in the trajectory.
        got: usize,
        /// Joints of the arm.
        expected: usize,
    },
    /// A trajectory sample is outside a joint's limits.
    #[error(
        "trajectory for {arm}: joint {joint} = {value} rad at t = {time} s, outside [{min}, {max}]"
    )]
    OutOfLimit {
        /// The arm.
        arm: String,
        /// Index of the joint in the arm.
        joint: usize,
        /// Sample time, s.
        time: f64,
        /// The sample value, rad.
        value: f64,
        /// Lower limit, rad.
        min: f64,
        /// Upper limit, rad.
        max: f64,
    },
    /// A trajectory starts away from where the arm is.
    #[error("trajectory for {arm} starts {distance} rad from the measured position at joint {joint} (tolerance {tolerance})")]
    StartsAway {
        /// The arm.
        arm: String,
        /// Index of the joint with the largest gap.
        joint: usize,
        /// That gap, rad.
        distance: f64,
        /// The allowed gap, rad.
        tolerance: f64,
    },
    /// An acceleration limit for a braking stop is not positive and finite.
    #[error(
        "acceleration limit {value} of joint {joint}: expected a positive, finite value (rad/s²)"
    )]
    BadLimit {
        /// Index of the joint.
        joint: usize,
        /// The limit given.
        value: f64,
    },
}
