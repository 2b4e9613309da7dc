//! The feasible assignment space shared by the MILPs and the enumeration:
//! which arm may take which piece, and the balance cap.
//!
//! Keeping it in one place is what makes BSEQ equal the R-BILP optimum: both
//! search exactly the sequences this space admits.

use crate::error::{PlanError, UnreachableSide};
use crate::problem::Problem;
use serde::Serialize;

/// How the balance constraint Σ_i y_ki ≤ cap is chosen.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum BalanceRule {
    /// The paper's rule: cap = ⌈p/K⌉, dropped entirely when reachability
    /// makes it infeasible (pieces only one arm reaches).
    #[default]
    Auto,
    /// The smallest cap ≥ ⌈p/K⌉ that reachability admits (never dropped).
    Tightest,
    /// No balance constraint.
    Off,
    /// cap = ⌈p/K⌉, and a task reachability makes infeasible under it is an error.
    Strict,
}

/// Which arm may take which piece, and at most how many pieces per arm.
#[derive(Clone, Debug, PartialEq, Eq, Serialize)]
pub struct Space {
    /// `allowed[k][i]`: arm k may handle piece index i.
    pub allowed: Vec<Vec<bool>>,
    /// The balance cap in force, `None` when there is none.
    pub cap: Option<usize>,
}

impl Space {
    /// The space of a validated problem. With `use_reach`, arm k may take
    /// piece i only when it reaches both the pick and the place; then a piece
    /// no arm can take is an error naming the piece and what is not reached.
    pub fn new(problem: &Problem, use_reach: bool, rule: BalanceRule) -> Result<Self, PlanError> {
        let p = problem.num_pieces();
        let k = problem.num_arms();
        let allowed: Vec<Vec<bool>> = problem
            .arms
            .iter()
            .map(|a| (0..p).map(|i| !use_reach || a.reach.piece(i)).collect())
            .collect();
        for (i, &id) in problem.pieces.iter().enumerate() {
            if allowed.iter().any(|a| a[i]) {
                continue;
            }
            let side = if !problem.arms.iter().any(|a| a.reach.pick[i]) {
                UnreachableSide::Pick
            } else if !problem.arms.iter().any(|a| a.reach.place[i]) {
                UnreachableSide::Place
            } else {
                UnreachableSide::PickAndPlaceBySameArm
            };
            return Err(PlanError::Unreachable { piece: id, side });
        }
        let base = p.div_ceil(k);
        let cap = match rule {
            BalanceRule::Off => None,
            BalanceRule::Auto => Some(base).filter(|&c| assignable(&allowed, c)),
            BalanceRule::Tightest => (base..=p).find(|&c| assignable(&allowed, c)),
            BalanceRule::Strict if assignable(&allowed, base) => Some(base),
            BalanceRule::Strict => return Err(PlanError::BalanceInfeasible { cap: base }),
        };
        Ok(Self { allowed, cap })
    }

    /// Number of arms.
    pub fn num_arms(&self) -> usize {
        self.allowed.len()
    }

    /// Number of pieces.
    pub fn num_pieces(&self) -> usize {
        self.allowed.first().map_or(0, Vec::len)
    }

    /// Most pieces arm `k` can get: its cap, or every piece it may take.
    pub fn max_load(&self, k: usize) -> usize {
        let n = self.allowed[k].iter().filter(|&&a| a).count();
        self.cap.map_or(n, |c| c.min(n))
    }

    /// The longest route any arm can get: the number of rounds at most.
    pub fn longest_route(&self) -> usize {
        (0..self.num_arms())
            .map(|k| self.max_load(k))
            .max()
            .unwrap_or(0)
    }

    /// Whether per-arm orders (piece indices) lie in this space: every piece
    /// exactly once, on an allowed arm, within the cap.
    pub fn admits(&self, orders: &[Vec<usize>]) -> bool {
        let mut seen = vec![false; self.num_pieces()];
        orders.len() == self.num_arms()
            && orders.iter().enumerate().all(|(k, o)| {
                !matches!(self.cap, Some(c) if o.len() > c)
                    && o.iter().all(|&i| {
                        i < seen.len()
                            && self.allowed[k][i]
                            && !std::mem::replace(&mut seen[i], true)
                    })
            })
            && seen.iter().all(|&s| s)
    }
}

/// Whether every piece can go to an allowed arm with at most `cap` pieces per
/// arm: a bipartite b-matching, decided by augmenting paths (p is small).
fn assignable(allowed: &[Vec<bool>], cap: usize) -> bool {
    let k = allowed.len();
    let p = allowed.first().map_or(0, Vec::len);
    let mut owner: Vec<Option<usize>> = vec![None; p];
    let mut load = vec![0usize; k];
    // Augment from each piece: find an arm with spare capacity, possibly by
    // moving other pieces along an alternating path.
    fn augment(
        i: usize,
        allowed: &[Vec<bool>],
        cap: usize,
        owner: &mut [Option<usize>],
        load: &mut [usize],
        visited: &mut [bool],
    ) -> bool {
        for a in 0..allowed.len() {
            if !allowed[a][i] || visited[a] {
                continue;
            }
            visited[a] = true;
            if load[a] < cap {
                load[a] += 1;
                owner[i] = Some(a);
                return true;
            }
            // Arm full: try to move one of its pieces elsewhere.
            for j in 0..owner.len() {
                if owner[j] == Some(a) && augment(j, allowed, cap, owner, load, visited) {
                    // j moved (its new arm's load grew); a keeps its load with i instead of j.
                    owner[i] = Some(a);
                    return true;
                }
            }
        }
        false
    }
    (0..p).all(|i| {
        let mut visited = vec![false; k];
        augment(i, allowed, cap, &mut owner, &mut load, &mut visited)
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn matching_moves_pieces_to_make_room() {
        // Piece 0 may go anywhere, pieces 1 and 2 only to arm 0 and 1 respectively... with cap 1
        // piece 0 first lands on arm 0 and must be pushed to arm 2.
        let allowed = vec![
            vec![true, true, false],
            vec![true, false, true],
            vec![true, false, false],
        ];
        assert!(assignable(&allowed, 1));
        let allowed = vec![vec![true, true, true], vec![false, false, false]];
        assert!(!assignable(&allowed, 2));
        assert!(assignable(&allowed, 3));
    }

    #[test]
    fn admits_checks_cover_reach_and_cap() {
        let s = Space {
            allowed: vec![vec![true, true, false], vec![true, true, true]],
            cap: Some(2),
        };
        assert!(s.admits(&[vec![1, 0], vec![2]]));
        assert!(
            !s.admits(&[vec![2], vec![0, 1]]),
            "arm 0 cannot take piece 2"
        );
        assert!(!s.admits(&[vec![], vec![0, 1, 2]]), "cap");
        assert!(!s.admits(&[vec![0], vec![0, 2]]), "piece twice");
        assert!(!s.admits(&[vec![0], vec![2]]), "piece 1 missing");
    }
}
