//! [`GmpError`]: everything that can stop the global motion planner.

use thiserror::Error;

/// Why the GMP could not verify or plan a sequence.
#[derive(Debug, Error, Clone, PartialEq)]
pub enum GmpError {
    /// The strategies coordinate exactly two arms.
    #[error("the global motion planner coordinates two arms; the sequence has {found}")]
    ArmCount {
        /// Arms in the sequence.
        found: usize,
    },
    /// A sequence names an arm index the cell does not have.
    #[error("arm index {index} is not in the cell (it has {arms} arms)")]
    UnknownArm {
        /// The index.
        index: usize,
        /// Arms in the cell.
        arms: usize,
    },
    /// A sequence names an arm the cell does not have.
    #[error("the sequence names arm `{name}`, which the cell does not have")]
    UnknownArmName {
        /// The name.
        name: String,
    },
    /// The per-arm planner could not plan a motion.
    #[error("arm `{arm}`: cannot plan {motion}: {reason}")]
    Planning {
        /// The arm's name.
        arm: String,
        /// The motion (`to pick of piece 3`, …).
        motion: String,
        /// The planner's explanation.
        reason: String,
    },
    /// A round's collision could not be resolved by the strategy.
    #[error("round {round}: {strategy} cannot resolve the collision at {time_s:.3} s: {reason}")]
    Unresolved {
        /// The strategy's name.
        strategy: &'static str,
        /// The round (0-based).
        round: usize,
        /// Time of the collision into the round, s.
        time_s: f64,
        /// What was tried.
        reason: String,
    },
    /// An arm cannot move alone: the other arm is in its way even parked.
    #[error("`{holder}` is in the way of `{mover}` even at its park pose")]
    Blocked {
        /// The arm that should move.
        mover: String,
        /// The arm in the way.
        holder: String,
    },
    /// A timeline jumps: a segment does not start where the previous ended (a bug).
    #[error("{strategy}: `{arm}` jumps by {gap_rad:.2e} rad at {time_s:.3} s")]
    Discontinuous {
        /// The strategy's name.
        strategy: &'static str,
        /// The arm.
        arm: String,
        /// Plan time of the jump, s.
        time_s: f64,
        /// Largest joint jump, rad.
        gap_rad: f64,
    },
    /// The finished plan failed its own final verification (a bug, reported
    /// rather than executed).
    #[error("{strategy}: the merged plan collides at {time_s:.3} s ({link_a} / {link_b}, {distance_m:.4} m)")]
    PlanCollides {
        /// The strategy's name.
        strategy: &'static str,
        /// Time into the plan, s.
        time_s: f64,
        /// Link of the first arm.
        link_a: String,
        /// Link of the second arm.
        link_b: String,
        /// Distance, m.
        distance_m: f64,
    },
    /// The verified plan brings an arm (or the piece it carries) within the
    /// environment margin of a piece lying on the table.
    #[error("{strategy}: the merged plan brings arm {arm}'s {link} to piece {piece} at {time_s:.3} s ({distance_m:.4} m)")]
    PlanHitsPiece {
        /// The strategy's name.
        strategy: &'static str,
        /// The arm.
        arm: String,
        /// Its link (URDF name or `carried_piece`).
        link: String,
        /// The piece's id.
        piece: i32,
        /// Time into the plan, s.
        time_s: f64,
        /// Distance, m.
        distance_m: f64,
    },
}

/// Result alias of the crate.
pub type Result<T> = std::result::Result<T, GmpError>;
