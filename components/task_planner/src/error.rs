//! The crate's one error type: every way a task can be refused or a solve can fail.

use crate::problem::{Node, PieceId};
use serde::Serialize;
use std::fmt;

/// Which side of a piece's pick-and-place no arm reaches.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum UnreachableSide {
    /// No arm reaches the pick pose.
    Pick,
    /// No arm reaches the place pose.
    Place,
    /// Some arm reaches the pick and some other arm the place, but no single
    /// arm reaches both (there are no hand-overs in this model).
    PickAndPlaceBySameArm,
}

impl fmt::Display for UnreachableSide {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            Self::Pick => "no arm reaches its pick pose",
            Self::Place => "no arm reaches its place pose",
            Self::PickAndPlaceBySameArm => "no single arm reaches both its pick and its place pose",
        })
    }
}

/// Everything that can go wrong while validating a task or planning it.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum PlanError {
    /// The task has no pieces.
    #[error("empty task: `pieces` is empty")]
    EmptyTask,
    /// Fewer than two arms were given.
    #[error("`arms` has {count} entries; at least 2 are needed")]
    TooFewArms {
        /// How many arms were given.
        count: usize,
    },
    /// Two pieces share one id.
    #[error("duplicate piece id {id} in `pieces`")]
    DuplicatePiece {
        /// The repeated id.
        id: PieceId,
    },
    /// Two arms share one name.
    #[error("duplicate arm name {name:?} in `arms`")]
    DuplicateArm {
        /// The repeated name.
        name: String,
    },
    /// A per-piece vector of an arm does not have one entry per piece.
    #[error("arm {arm:?}: `{field}` has {found} entries, expected {expected} (one per piece)")]
    WrongLength {
        /// The arm's name.
        arm: String,
        /// The field, e.g. `time.place_to_pick[2]` or `reach.pick`.
        field: String,
        /// Entries expected.
        expected: usize,
        /// Entries found.
        found: usize,
    },
    /// A cost that is used by the model is NaN, infinite or negative.
    #[error("arm {arm:?}: `{table}.{field}` cost from {from} to {to} is {value} (must be finite and >= 0)")]
    BadCost {
        /// The arm's name.
        arm: String,
        /// `time` or `distance`.
        table: &'static str,
        /// The field of [`crate::CostTable`], e.g. `home_to_pick`.
        field: &'static str,
        /// Start node of the arc.
        from: Node,
        /// End node of the arc.
        to: Node,
        /// The offending value.
        value: f64,
    },
    /// BILP minimises distance, but an arm has no distance table.
    #[error("arm {arm:?}: `distance` is missing; BILP needs distance costs for every arm")]
    MissingDistance {
        /// The arm's name.
        arm: String,
    },
    /// Under reachability (R-BILP, CR-BILP, baselines) a piece no arm can handle.
    #[error("piece {piece} cannot be handled: {side}")]
    Unreachable {
        /// The piece's id.
        piece: PieceId,
        /// What no arm reaches.
        side: UnreachableSide,
    },
    /// `BalanceRule::Strict` and reachability leave no assignment
    /// with at most `cap` pieces per arm.
    #[error(
        "no assignment respects reachability with at most {cap} pieces per arm (balance is strict)"
    )]
    BalanceInfeasible {
        /// The balance cap ⌈p/K⌉.
        cap: usize,
    },
    /// CR-BILP was asked for without a collision oracle.
    #[error("CR-BILP needs a collision oracle")]
    MissingOracle,
    /// The collision oracle could not give a verdict (e.g. the GMP timed out).
    #[error("collision check of iteration {iteration} failed: {reason}")]
    Oracle {
        /// The CR-BILP iteration (1-based) whose check failed.
        iteration: usize,
        /// The oracle's explanation.
        reason: String,
    },
    /// HiGHS did not prove an optimum (time limit, numerical trouble, ...).
    #[error("MILP solver stopped without a proven optimum: {status}")]
    Solver {
        /// HiGHS's model status, as text.
        status: String,
    },
    /// The MILP is infeasible although the feasible space was checked; a bug.
    #[error("the MILP is infeasible although the assignment space is not empty")]
    Infeasible,
    /// Enumeration was asked for a task with more sequences than the limit.
    #[error("more than {limit} feasible sequences; enumeration refused")]
    TooManySequences {
        /// The enumeration limit that was exceeded.
        limit: u64,
    },
}
