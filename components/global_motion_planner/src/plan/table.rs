//! Which pieces lie on the table during a motion ([`TablePlan::scene`]):
//! what the motion planner plans each motion clear of.
//!
//! An arm's own pieces are exact: those it has placed lie at their place,
//! the one it holds is carried, the rest lie at their pick. The other arm's
//! pieces are where they certainly are during the motion ([`Where`]): in
//! round `r` of the simultaneous strategies its pieces of earlier rounds are
//! placed and those of later rounds not yet picked, while its round-`r`
//! piece may be picked or placed at any moment of the round and is left out;
//! the sequential strategy knows them all. The final check of the plan
//! ([`crate::verify::pieces`]) uses the plan's exact times for every piece.

use crate::task::{PieceId, PieceTask, TaskSequence};
use std::sync::Arc;
use tma_cell::table_pieces::Scene;
use tma_cell::{Cell, TablePiece};

/// Where one of the other arm's pieces is during a motion.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Where {
    /// At its pick, throughout.
    Pick,
    /// At its place, throughout.
    Place,
    /// Held, or picked or placed meanwhile: not in the motion's scene.
    Unsure,
}

/// One piece at its two poses.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PieceAtBothEnds {
    /// The piece's id.
    pub id: PieceId,
    /// Lying at its pick pose.
    pub pick: TablePiece,
    /// Lying at its place pose.
    pub place: TablePiece,
}

/// Every arm's pieces in sequence order, at their pick and place poses.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct TablePlan {
    /// `per_arm[k]`: the pieces of cell arm `k`, in order.
    pub per_arm: Vec<Vec<PieceAtBothEnds>>,
}

impl TablePlan {
    /// The table of `seq` in `cell`.
    pub fn new(cell: &Cell, seq: &TaskSequence) -> Arc<TablePlan> {
        let both = |p: &PieceTask| PieceAtBothEnds {
            id: p.id,
            pick: TablePiece {
                id: p.id as i32,
                frame: cell.piece_frame(p.pick.x, p.pick.y, p.pick.yaw),
            },
            place: TablePiece {
                id: p.id as i32,
                frame: cell.piece_frame(p.place.x, p.place.y, p.place.yaw),
            },
        };
        Arc::new(TablePlan {
            per_arm: seq
                .per_arm
                .iter()
                .map(|pieces| pieces.iter().map(both).collect())
                .collect(),
        })
    }

    /// A table without pieces (motions checked against the cell only).
    pub fn none() -> Arc<TablePlan> {
        Arc::new(TablePlan::default())
    }

    /// The scene of a motion of cell arm `arm` once it has placed its first
    /// `placed` pieces, holding the next one if `holding`; `other(i)` says
    /// where the other arm's `i`-th piece is meanwhile.
    pub fn scene(
        &self,
        arm: usize,
        placed: usize,
        holding: bool,
        other: impl Fn(usize) -> Where,
    ) -> Scene {
        let mut pieces = Vec::new();
        for (k, own) in self.per_arm.iter().enumerate() {
            for (i, p) in own.iter().enumerate() {
                let at = if k != arm {
                    other(i)
                } else if i < placed {
                    Where::Place
                } else if i > placed || !holding {
                    Where::Pick
                } else {
                    Where::Unsure
                };
                match at {
                    Where::Pick => pieces.push(p.pick),
                    Where::Place => pieces.push(p.place),
                    Where::Unsure => {}
                }
            }
        }
        Scene {
            pieces,
            carrying: holding,
        }
    }

    /// [`TablePlan::scene`] in round `round` of the simultaneous strategies.
    pub fn round_scene(&self, arm: usize, round: usize, placed: usize, holding: bool) -> Scene {
        self.scene(arm, placed, holding, |i| match i.cmp(&round) {
            std::cmp::Ordering::Less => Where::Place,
            std::cmp::Ordering::Greater => Where::Pick,
            std::cmp::Ordering::Equal => Where::Unsure,
        })
    }

    /// How many pieces cell arm `arm` has.
    pub fn pieces_of(&self, arm: usize) -> usize {
        self.per_arm.get(arm).map_or(0, Vec::len)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use tma_cell::simple_round::PlanarPose;

    fn piece(id: PieceId, x: f64) -> PieceTask {
        PieceTask {
            id,
            pick: PlanarPose {
                x,
                y: 0.0,
                yaw: 0.0,
            },
            place: PlanarPose {
                x,
                y: 0.4,
                yaw: 0.0,
            },
        }
    }

    #[test]
    fn own_pieces_are_exact_and_the_others_where_they_surely_are() {
        let cell = &Cell::load(concat!(env!("CARGO_MANIFEST_DIR"), "/../../models"))
            .expect("the committed cell");
        let seq = TaskSequence {
            per_arm: vec![
                vec![piece(1, -0.2), piece(2, -0.1)],
                vec![piece(3, 0.2), piece(4, 0.1)],
            ],
        };
        let t = TablePlan::new(cell, &seq);
        let at = |s: &Scene| -> Vec<(i32, f64)> {
            s.pieces.iter().map(|p| (p.id, p.frame.p.y)).collect()
        };
        // Left, round 0 before its pick: its own at their picks, right's
        // round-0 piece unsure, its round-1 piece at its pick.
        let s = t.round_scene(0, 0, 0, false);
        assert_eq!(at(&s), vec![(1, 0.0), (2, 0.0), (4, 0.0)]);
        assert!(!s.carrying);
        // Left carrying piece 1: not on the table.
        let s = t.round_scene(0, 0, 0, true);
        assert_eq!(at(&s), vec![(2, 0.0), (4, 0.0)]);
        assert!(s.carrying);
        // Left in round 1, carrying piece 2: piece 1 placed, piece 3 placed.
        assert_eq!(at(&t.round_scene(0, 1, 1, true)), vec![(1, 0.4), (3, 0.4)]);
        // Right alone after left (sequential): left's all placed.
        assert_eq!(
            at(&t.scene(1, 2, false, |_| Where::Place)),
            vec![(1, 0.4), (2, 0.4), (3, 0.4), (4, 0.4)]
        );
        assert_eq!(
            TablePlan::none().round_scene(0, 0, 0, false),
            Scene::default()
        );
    }
}
