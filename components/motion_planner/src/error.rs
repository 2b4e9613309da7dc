//! The crate's one error type, [`PlanError`].
//!
//! Errors from bus input ([`PlanError::InvalidInput`]) name the offending field
//! (`nodes[3].pose.quaternion`), so the error reply tells the sender what to fix.

use tma_cell::CellError;
use tma_wire::FieldError;

/// Everything that can go wrong while estimating or planning.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum PlanError {
    /// The cell could not be used (unknown arm, unreadable files).
    #[error("cell: {message}")]
    Cell {
        /// The cell crate's message.
        message: String,
    },
    /// A request field is malformed (NaN, wrong size, unknown kind, out of limits).
    #[error("field `{field}`: {reason}")]
    InvalidInput {
        /// Dotted path of the field in the request, e.g. `segments[1].target.position[2]`.
        field: String,
        /// What is wrong with it.
        reason: String,
    },
    /// The arm cannot take a pose (no IK solution, joint limits, or every solution collides).
    #[error("{target} is unreachable: {reason}")]
    Unreachable {
        /// What was asked, e.g. `pick node 3` or `segment 0 target`.
        target: String,
        /// Why (from IK or the collision check).
        reason: String,
    },
    /// The straight-line Cartesian motion (descend or lift) could not be followed.
    #[error("cartesian {what} stopped at {progress_m:.4} of {length_m:.4} m: {reason}")]
    Cartesian {
        /// `descend` or `lift`.
        what: &'static str,
        /// How far along the line the TCP got, m.
        progress_m: f64,
        /// Length of the line, m.
        length_m: f64,
        /// Why it stopped (deviation, QP status, collision).
        reason: String,
    },
    /// A configuration on a path collides with the environment or the arm itself.
    #[error("collision of {link_a} with {link_b} ({distance_m:.4} m)")]
    Collision {
        /// Arm link (URDF name).
        link_a: String,
        /// Obstacle or other link.
        link_b: String,
        /// Separation, m.
        distance_m: f64,
    },
    /// RRT-Connect found no collision-free joint path within its limits.
    #[error("no collision-free path found in {elapsed_s:.3} s (limit {time_limit_s:.3} s, {samples} samples)")]
    NoPath {
        /// Time spent, s.
        elapsed_s: f64,
        /// The time limit, s.
        time_limit_s: f64,
        /// Random samples drawn.
        samples: usize,
    },
    /// A segment of a plan request failed (the index in the request, and why).
    #[error("segment {index}: {error}")]
    Segment {
        /// Index of the segment in the request.
        index: usize,
        /// Why it failed.
        error: Box<PlanError>,
    },
    /// A trajectory could not be built (should not happen; reported rather than panicking).
    #[error("trajectory: {message}")]
    Trajectory {
        /// What went wrong.
        message: String,
    },
}

impl From<CellError> for PlanError {
    fn from(e: CellError) -> Self {
        match e {
            CellError::InvalidTrajectory { message } => PlanError::Trajectory { message },
            other => PlanError::Cell {
                message: other.to_string(),
            },
        }
    }
}

/// Shorthand for results of this crate.
pub type Result<T> = std::result::Result<T, PlanError>;

/// A request field that does not convert ([`tma_wire::convert`],
/// [`tma_wire::motion`]) is invalid input naming that field.
impl From<FieldError> for PlanError {
    fn from(e: FieldError) -> Self {
        PlanError::InvalidInput {
            field: e.field,
            reason: e.reason,
        }
    }
}
