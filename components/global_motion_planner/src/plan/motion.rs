//! The vocabulary of plans: what a segment does ([`Motion`]) and what a
//! gripper does ([`GripperAction`]), shared by the planned rounds
//! ([`crate::plan::rounds`]) and the timed timelines ([`crate::plan::timeline`]).

use crate::task::PieceId;
use serde::Serialize;

/// Open or close.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum GripperAction {
    /// Close on the piece (it is carried from now).
    Close,
    /// Open (the piece is released).
    Open,
}

/// What a motion segment does (as named in plans and summaries).
#[derive(Clone, Debug, PartialEq, Serialize)]
#[serde(tag = "kind", rename_all = "snake_case")]
pub enum Motion {
    /// To the pick of a piece (the gripper closes at its end).
    ToPick {
        /// The piece.
        piece: PieceId,
    },
    /// To the place of a piece, carrying it (the gripper opens at its end).
    ToPlace {
        /// The piece.
        piece: PieceId,
    },
    /// Back to the home configuration.
    ToHome,
    /// Part of a round's planned motion, from one time of it to another (the
    /// hybrid strategy's move to and from the safe point, re-timed to stop and
    /// start at rest).
    Partial {
        /// The round (0-based).
        round: usize,
        /// Start, s into the round's planned trajectory.
        from_s: f64,
        /// End, s into it.
        to_s: f64,
    },
    /// The parallel strategy's slave move beside the master, or a retreat.
    Aside {
        /// Why and where (e.g. `beside left at 0.30 m along x`).
        note: String,
    },
    /// Standing still.
    Wait {
        /// Why.
        reason: String,
    },
}

impl Motion {
    /// The gripper action at the end of the motion, if any: a to-pick closes
    /// on its piece, a to-place opens.
    pub fn gripper_at_end(&self) -> Option<(GripperAction, PieceId)> {
        match self {
            Motion::ToPick { piece } => Some((GripperAction::Close, *piece)),
            Motion::ToPlace { piece } => Some((GripperAction::Open, *piece)),
            _ => None,
        }
    }
}
