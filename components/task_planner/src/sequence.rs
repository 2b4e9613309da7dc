//! The planner's result: per arm the ordered pieces, the rounds, every move's
//! estimated time and the totals.
//!
//! **Rounds.** Round r (0-based) is the r-th piece of every arm, executed
//! together. For arm k with pieces i_0..i_{n−1}, its part of round r is the
//! move from its previous location (home for r = 0, else D_{i_{r−1}}) to
//! P_{i_r}, then P_{i_r} → D_{i_r}; in the arm's own last round (r = n − 1)
//! the return D_{i_{n−1}} → H is counted too. An arm with fewer pieces than
//! another sits at home in the later rounds (time 0); an idle arm has no
//! rounds.
//!
//! **Totals.** `estimated_total_s` = Σ over every move = the R-BILP
//! objective; `makespan_s` = Σ_r max_k (time of arm k in round r), what a
//! round-synchronised simultaneous execution takes when no round collides.

use crate::problem::{Arc, Metric, Node, NodeIx, Objective, PieceId, Problem};
use serde::Serialize;

/// One motion of one arm and its estimated time.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Move {
    /// Where the motion starts.
    pub from: Node,
    /// Where it ends.
    pub to: Node,
    /// Estimated time, seconds (NaN when the motion planner had no estimate:
    /// only in an invalid BILP sequence, on an arc the arm cannot reach).
    pub time_s: f64,
}

/// One arm's part of the sequence.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct ArmPlan {
    /// The arm's name.
    pub arm: String,
    /// The ordered piece ids.
    pub pieces: Vec<PieceId>,
    /// Every move in order, home to home (empty when idle).
    pub moves: Vec<Move>,
    /// Σ of the moves' times, seconds.
    pub time_s: f64,
}

/// One arm's task within a round.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct RoundTask {
    /// The arm's name.
    pub arm: String,
    /// The piece it handles in this round.
    pub piece: PieceId,
    /// Its time in this round (see the module doc), seconds.
    pub time_s: f64,
}

/// Round r: the r-th piece of each arm, executed together.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Round {
    /// The arms' tasks (arms without an r-th piece are absent).
    pub tasks: Vec<RoundTask>,
    /// max over the tasks' times, seconds.
    pub time_s: f64,
}

/// A complete task sequence.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Sequence {
    /// Per arm, in the order of [`Problem::arms`].
    pub arms: Vec<ArmPlan>,
    /// The rounds, in execution order.
    pub rounds: Vec<Round>,
    /// Σ of every move's estimated time, seconds (R-BILP's objective).
    pub estimated_total_s: f64,
    /// Σ_r max_k (time of arm k in round r), seconds.
    pub makespan_s: f64,
    /// False when some arm was given a piece it cannot reach (possible only
    /// under BILP, which ignores reachability).
    pub valid: bool,
    /// The (arm, piece id) pairs that make the sequence invalid.
    pub unreachable: Vec<(String, PieceId)>,
    /// Per arm the ordered piece *indices*: the canonical form used for
    /// comparisons and no-good cuts.
    #[serde(skip)]
    pub orders: Vec<Vec<usize>>,
}

/// The moves of one arm's order, as arcs: per round, the arcs counted in it.
pub(crate) fn round_arcs(order: &[usize]) -> Vec<Vec<Arc>> {
    let n = order.len();
    (0..n)
        .map(|r| {
            let i = order[r];
            let mut arcs = vec![if r == 0 {
                Arc::HomeToPick(i)
            } else {
                Arc::PlaceToPick(order[r - 1], i)
            }];
            arcs.push(Arc::PickToPlace(i));
            if r + 1 == n {
                arcs.push(Arc::PlaceToHome(i));
            }
            arcs
        })
        .collect()
}

/// Per arm, per round, the arm's time in that round under `metric`.
pub(crate) fn round_costs(
    problem: &Problem,
    metric: Metric,
    orders: &[Vec<usize>],
) -> Vec<Vec<f64>> {
    orders
        .iter()
        .enumerate()
        .map(|(k, o)| {
            let t = problem.table(k, metric);
            round_arcs(o)
                .iter()
                .map(|arcs| arcs.iter().map(|&a| t.cost(a)).sum())
                .collect()
        })
        .collect()
}

/// The total and the round-synchronised makespan of per-arm round costs.
pub(crate) fn total_and_makespan(rounds: &[Vec<f64>]) -> (f64, f64) {
    let total = rounds.iter().flatten().sum();
    let n = rounds.iter().map(Vec::len).max().unwrap_or(0);
    let makespan = (0..n)
        .map(|r| {
            rounds
                .iter()
                .filter_map(|a| a.get(r).copied())
                .fold(0.0, f64::max)
        })
        .sum();
    (total, makespan)
}

/// max over arms of the arm's own total: the asynchronous makespan without interference.
pub(crate) fn longest_arm(rounds: &[Vec<f64>]) -> f64 {
    rounds
        .iter()
        .map(|a| a.iter().sum::<f64>())
        .fold(0.0, f64::max)
}

fn arc_nodes(arc: Arc) -> (NodeIx, NodeIx) {
    match arc {
        Arc::HomeToPick(i) => (NodeIx::Home, NodeIx::Pick(i)),
        Arc::PickToPlace(i) => (NodeIx::Pick(i), NodeIx::Place(i)),
        Arc::PlaceToPick(i, j) => (NodeIx::Place(i), NodeIx::Pick(j)),
        Arc::PlaceToHome(i) => (NodeIx::Place(i), NodeIx::Home),
        Arc::Idle => (NodeIx::Home, NodeIx::Home),
    }
}

impl Sequence {
    /// Builds the sequence of per-arm orders (piece indices), with times from
    /// the problem's time tables. Orders must name valid piece indices.
    pub fn from_orders(problem: &Problem, orders: Vec<Vec<usize>>) -> Self {
        let per_round = round_costs(problem, Metric::Time, &orders);
        let (estimated_total_s, makespan_s) = total_and_makespan(&per_round);
        let mut unreachable = Vec::new();
        let arms: Vec<ArmPlan> = orders
            .iter()
            .enumerate()
            .map(|(k, o)| {
                let arm = &problem.arms[k];
                for &i in o.iter().filter(|&&i| !arm.reach.piece(i)) {
                    unreachable.push((arm.name.clone(), problem.pieces[i]));
                }
                let moves: Vec<Move> = round_arcs(o)
                    .into_iter()
                    .flatten()
                    .map(|a| {
                        let (f, t) = arc_nodes(a);
                        Move {
                            from: problem.node(f),
                            to: problem.node(t),
                            time_s: arm.time.cost(a),
                        }
                    })
                    .collect();
                ArmPlan {
                    arm: arm.name.clone(),
                    pieces: o.iter().map(|&i| problem.pieces[i]).collect(),
                    time_s: per_round[k].iter().sum(),
                    moves,
                }
            })
            .collect();
        let n_rounds = orders.iter().map(Vec::len).max().unwrap_or(0);
        let rounds = (0..n_rounds)
            .map(|r| {
                let tasks: Vec<RoundTask> = orders
                    .iter()
                    .enumerate()
                    .filter_map(|(k, o)| {
                        o.get(r).map(|&i| RoundTask {
                            arm: problem.arms[k].name.clone(),
                            piece: problem.pieces[i],
                            time_s: per_round[k][r],
                        })
                    })
                    .collect();
                let time_s = tasks.iter().map(|t| t.time_s).fold(0.0, f64::max);
                Round { tasks, time_s }
            })
            .collect();
        Self {
            arms,
            rounds,
            estimated_total_s,
            makespan_s,
            valid: unreachable.is_empty(),
            unreachable,
            orders,
        }
    }

    /// The value of this sequence under a metric and an objective.
    pub fn cost(&self, problem: &Problem, metric: Metric, objective: Objective) -> f64 {
        objective_value(problem, metric, objective, &self.orders)
    }
}

/// The objective value of per-arm orders.
pub(crate) fn objective_value(
    problem: &Problem,
    metric: Metric,
    objective: Objective,
    orders: &[Vec<usize>],
) -> f64 {
    let rounds = round_costs(problem, metric, orders);
    let (total, makespan) = total_and_makespan(&rounds);
    match objective {
        Objective::Total => total,
        Objective::Makespan => makespan,
        Objective::Async => longest_arm(&rounds),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::problem::{ArmInput, CostTable, Reach};

    /// Costs encode the arc so sums can be checked by hand: H→P_i = 1,
    /// P_i→D_i = 10, D_i→P_j = 100, D_i→H = 1000.
    fn coded(p: usize) -> Problem {
        let table = CostTable::from_fn(p, |a| match a {
            Arc::HomeToPick(_) => 1.0,
            Arc::PickToPlace(_) => 10.0,
            Arc::PlaceToPick(..) => 100.0,
            Arc::PlaceToHome(_) => 1000.0,
            Arc::Idle => 0.0,
        });
        let arm = |n: &str| ArmInput {
            name: n.into(),
            reach: Reach::all(p),
            time: table.clone(),
            distance: None,
        };
        Problem {
            pieces: (0..p as u32).map(|i| 10 + i).collect(),
            arms: vec![arm("a"), arm("b")],
        }
    }

    #[test]
    fn rounds_count_the_return_in_the_arms_last_round() {
        let pb = coded(4);
        let s = Sequence::from_orders(&pb, vec![vec![2, 0, 3], vec![1]]);
        assert_eq!(s.arms[0].pieces, vec![12, 10, 13]);
        assert_eq!(s.rounds.len(), 3);
        // Round 0: a = 1 + 10, b = 1 + 10 + 1000 (its only piece, so it returns).
        assert_eq!(s.rounds[0].tasks[0].time_s, 11.0);
        assert_eq!(s.rounds[0].tasks[1].time_s, 1011.0);
        assert_eq!(s.rounds[0].time_s, 1011.0);
        // Round 1: a = 100 + 10; round 2: a = 100 + 10 + 1000; b absent.
        assert_eq!(s.rounds[1].tasks.len(), 1);
        assert_eq!(s.rounds[2].time_s, 1110.0);
        assert_eq!(s.estimated_total_s, 11.0 + 110.0 + 1110.0 + 1011.0);
        assert_eq!(s.makespan_s, 1011.0 + 110.0 + 1110.0);
        assert_eq!(s.arms[0].moves.len(), 7);
        assert_eq!(
            s.arms[0].moves[2],
            Move {
                from: Node::Place(12),
                to: Node::Pick(10),
                time_s: 100.0
            }
        );
        assert!(s.valid);
    }

    #[test]
    fn idle_arm_has_no_moves_and_unreachable_pieces_invalidate() {
        let mut pb = coded(2);
        pb.arms[1].reach.pick[0] = false;
        let s = Sequence::from_orders(&pb, vec![vec![], vec![0, 1]]);
        assert!(s.arms[0].moves.is_empty() && s.arms[0].time_s == 0.0);
        assert!(!s.valid);
        assert_eq!(s.unreachable, vec![("b".to_string(), 10)]);
    }
}
