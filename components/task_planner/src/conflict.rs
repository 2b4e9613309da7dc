//! A reported collision as CR-BILP cuts it: [`Conflict`], the oracle's key
//! ([`crate::oracle::RoundMotionKey`], [`crate::oracle::PieceCondition`]) in
//! piece and arm indices, and which sequences contain it ([`Conflict::holds`]).
//!
//! A sequence contains a conflict when, in some round r, every keyed arm
//! makes the same whole round motion (same node it comes from, same piece,
//! same return home or not; or it stands still at home) and every condition
//! holds (the piece was placed before round r, or is picked after it).
//! Those motions are then planned the same — a motion depends on where it
//! starts, its goal and the pieces on the table, and the conditions pin
//! every piece that could change it — and they start together, so the
//! collision recurs. The round it was found in does not matter: a motion
//! from home happens in round 0 only, one from a place in any later round.
//! The cut on a conflict removes exactly these sequences (`makespan.rs`
//! writes it as one row of the position-indexed MILP per round).

use crate::oracle::Collision;
use crate::problem::Problem;

/// One arm's round motion, in indices.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub(crate) struct ArmMotion {
    /// The arm's index in the problem.
    pub arm: usize,
    /// The piece index it comes from; `None`: from home.
    pub from: Option<usize>,
    /// The piece index it handles; `None`: it stands still (no r-th piece).
    pub piece: Option<usize>,
    /// It goes home at the end of the round.
    pub home: bool,
}

/// A collision's key in indices: what a conflict cut excludes.
#[derive(Clone, Debug, PartialEq, Eq, Hash)]
pub(crate) struct Conflict {
    /// The round (0-based).
    pub round: usize,
    /// The keyed arms' motions.
    pub motions: Vec<ArmMotion>,
    /// (piece index, placed in an earlier round) conditions.
    pub context: Vec<(usize, bool)>,
}

/// Why a collision's key cannot be read against a problem.
#[derive(Clone, Debug, PartialEq, Eq)]
pub(crate) enum KeyError {
    /// The oracle gave no key.
    Missing,
    /// It names an arm or piece the problem does not have.
    Unknown(String),
}

impl Conflict {
    /// The key of `c` in `problem`'s indices.
    pub fn from_collision(problem: &Problem, c: &Collision) -> Result<Self, KeyError> {
        if c.motions.is_empty() {
            return Err(KeyError::Missing);
        }
        let piece = |id: u32| {
            problem
                .pieces
                .iter()
                .position(|&p| p == id)
                .ok_or_else(|| KeyError::Unknown(format!("piece {id}")))
        };
        let motions = c
            .motions
            .iter()
            .map(|m| {
                let arm = problem
                    .arms
                    .iter()
                    .position(|a| a.name == m.arm)
                    .ok_or_else(|| KeyError::Unknown(format!("arm {:?}", m.arm)))?;
                Ok(ArmMotion {
                    arm,
                    from: m.from.map(piece).transpose()?,
                    piece: m.piece.map(piece).transpose()?,
                    home: m.home,
                })
            })
            .collect::<Result<_, KeyError>>()?;
        let context = c
            .context
            .iter()
            .map(|x| Ok((piece(x.piece)?, x.placed)))
            .collect::<Result<_, KeyError>>()?;
        Ok(Self {
            round: c.round,
            motions,
            context,
        })
    }

    /// The rounds below `rounds` in which the conflict can happen: round 0
    /// when the moving arms come from home, every later round when they
    /// come from a place, every round when no keyed arm moves.
    pub fn rounds(&self, rounds: usize) -> std::ops::Range<usize> {
        let moving: Vec<&ArmMotion> = self.motions.iter().filter(|m| m.piece.is_some()).collect();
        if moving.is_empty() {
            0..rounds
        } else if moving.iter().all(|m| m.from.is_none()) {
            0..rounds.min(1)
        } else {
            1.min(rounds)..rounds
        }
    }

    /// Whether per-arm `orders` (piece indices) contain this conflict in some round.
    pub fn holds(&self, orders: &[Vec<usize>]) -> bool {
        let longest = orders.iter().map(Vec::len).max().unwrap_or(0);
        self.rounds(longest + 1).any(|r| self.holds_at(orders, r))
    }

    /// Whether `orders` contain this conflict in round `r`.
    pub fn holds_at(&self, orders: &[Vec<usize>], r: usize) -> bool {
        let moves = self.motions.iter().all(|m| {
            let Some(o) = orders.get(m.arm) else {
                return false;
            };
            match m.piece {
                None => o.len() <= r,
                Some(i) => {
                    o.get(r) == Some(&i)
                        && (r == 0 && m.from.is_none()
                            || r > 0 && m.from.is_some() && o.get(r - 1) == m.from.as_ref())
                        && (o.len() == r + 1) == m.home
                }
            }
        });
        moves
            && self.context.iter().all(|&(q, placed)| {
                let at = orders.iter().find_map(|o| o.iter().position(|&x| x == q));
                match at {
                    Some(pos) if placed => pos < r,
                    Some(pos) => pos > r,
                    None => false,
                }
            })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn conflict() -> Conflict {
        Conflict {
            round: 1,
            motions: vec![
                ArmMotion {
                    arm: 0,
                    from: Some(0),
                    piece: Some(1),
                    home: false,
                },
                ArmMotion {
                    arm: 1,
                    from: Some(2),
                    piece: Some(3),
                    home: true,
                },
            ],
            context: vec![(4, false)],
        }
    }

    #[test]
    fn holds_on_the_same_round_motions_and_conditions_only() {
        let c = conflict();
        assert!(c.holds(&[vec![0, 1, 4], vec![2, 3]]));
        assert!(c.holds(&[vec![0, 1, 5, 4], vec![2, 3]]));
        // Piece 4 placed earlier: the condition fails.
        assert!(!c.holds(&[vec![4, 0, 1], vec![2, 3]]));
        // Arm 1 does not go home after piece 3.
        assert!(!c.holds(&[vec![0, 1, 4], vec![2, 3, 5]]));
        // Arm 0 comes from elsewhere.
        assert!(!c.holds(&[vec![5, 1, 4], vec![2, 3, 0]]));
        // The same motions one round later, piece 4 still to come.
        assert!(c.holds(&[vec![5, 0, 1, 4], vec![6, 2, 3]]));
        assert!(!c.holds_at(&[vec![5, 0, 1, 4], vec![6, 2, 3]], 1));
        // ... and with piece 4 already placed.
        assert!(!c.holds(&[vec![4, 0, 1], vec![6, 2, 3]]));
        // Not in different rounds of the two arms.
        assert!(!c.holds(&[vec![0, 1, 4], vec![6, 2, 3]]));
        // From home only in round 0.
        let mut home = c.clone();
        for m in &mut home.motions {
            m.from = None;
        }
        assert_eq!(home.rounds(4), 0..1);
        assert!(home.holds(&[vec![1, 4], vec![3]]));
        assert!(!home.holds(&[vec![0, 1, 4], vec![2, 3]]));
        // Arm 0 from piece 1 to piece 2 while arm 1 stands at home.
        let idle = Conflict {
            round: 2,
            motions: vec![
                ArmMotion {
                    arm: 0,
                    from: Some(1),
                    piece: Some(2),
                    home: true,
                },
                ArmMotion {
                    arm: 1,
                    from: Some(4),
                    piece: None,
                    home: false,
                },
            ],
            context: Vec::new(),
        };
        assert!(idle.holds(&[vec![0, 1, 2], vec![3, 4]]));
        assert!(idle.holds(&[vec![1, 2], vec![3]]));
        assert!(!idle.holds(&[vec![0, 1, 2], vec![3, 4, 5]]));
    }
}
