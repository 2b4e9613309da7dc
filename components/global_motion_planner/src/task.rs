//! The GMP's input: per arm the ordered pieces, each with its pick and place pose.
//!
//! This is the task planner's sequence with the geometry filled in (the TP
//! names pieces by id; the GMP needs where they are). Round `r` is the r-th
//! piece of every arm, executed together, exactly as in `tma-task-planner`.

use serde::{Deserialize, Serialize};
use tma_cell::simple_round::PlanarPose;

/// A piece's id, as carried by the task request (same type as the TP's).
pub type PieceId = u32;

/// One piece to move: where it lies and where it goes.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct PieceTask {
    /// The piece's id.
    pub id: PieceId,
    /// Where it is picked.
    pub pick: PlanarPose,
    /// Where it is placed.
    pub place: PlanarPose,
}

/// A sequence with geometry: `per_arm[k]` are the pieces of cell arm `k`, in order.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, Default)]
pub struct TaskSequence {
    /// Per cell arm (index into `Cell::arms`), the ordered pieces.
    pub per_arm: Vec<Vec<PieceTask>>,
}

impl TaskSequence {
    /// Number of rounds: the most pieces any arm has.
    pub fn rounds(&self) -> usize {
        self.per_arm.iter().map(Vec::len).max().unwrap_or(0)
    }

    /// Total number of pieces.
    pub fn pieces(&self) -> usize {
        self.per_arm.iter().map(Vec::len).sum()
    }
}
