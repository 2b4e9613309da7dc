//! A good feasible sequence for the total objective, handed to HiGHS as a MIP
//! start: cheapest insertion, then local search (segment relocation across
//! and within arms, swaps, reversals) with a few seeded perturbations.
//!
//! It only speeds the solve up: HiGHS still proves the optimum (gap 0), so a
//! poor start costs time, never correctness. Measured on the bench instances,
//! without a start HiGHS spends most of its time on its own primal
//! heuristics before it has any incumbent to prune with.

use crate::problem::{Arc, CostTable, Metric, Problem};
use crate::space::Space;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

/// Total cost of one arm's route (0 when idle).
pub(crate) fn route_cost(t: &CostTable, order: &[usize]) -> f64 {
    let (Some(&first), Some(&last)) = (order.first(), order.last()) else {
        return 0.0;
    };
    let moves: f64 = order.iter().map(|&i| t.cost(Arc::PickToPlace(i))).sum();
    let links: f64 = order
        .windows(2)
        .map(|w| t.cost(Arc::PlaceToPick(w[0], w[1])))
        .sum();
    t.cost(Arc::HomeToPick(first)) + moves + links + t.cost(Arc::PlaceToHome(last))
}

/// How many known conflicts (or excluded sequences) per-arm orders contain.
pub(crate) type Violations<'a> = &'a dyn Fn(&[Vec<usize>]) -> usize;

/// The search state: per-arm orders and their route costs; with a
/// penalty, fewer violations come first and the cost second.
struct Search<'a> {
    tables: Vec<&'a CostTable>,
    space: &'a Space,
    orders: Vec<Vec<usize>>,
    costs: Vec<f64>,
    penalty: Option<Violations<'a>>,
    violations: usize,
}

/// Improvements smaller than this are noise, not progress (guards loops).
const EPS: f64 = 1e-9;

impl Search<'_> {
    fn total(&self) -> f64 {
        self.costs.iter().sum()
    }

    /// Applies the move that gives arms `changes` (arm, order, its cost)
    /// when it lowers the violations, or keeps them and lowers the cost.
    fn try_move(&mut self, changes: &[(usize, &[usize], f64)]) -> bool {
        let old: f64 = changes.iter().map(|(k, _, _)| self.costs[*k]).sum();
        let new: f64 = changes.iter().map(|(_, _, c)| c).sum();
        let v = match self.penalty {
            None => 0,
            Some(f) => {
                let mut cand = self.orders.clone();
                for (k, o, _) in changes {
                    cand[*k] = o.to_vec();
                }
                f(&cand)
            }
        };
        if v < self.violations || (v == self.violations && new < old - EPS) {
            for (k, o, c) in changes {
                self.orders[*k] = o.to_vec();
                self.costs[*k] = *c;
            }
            self.violations = v;
            return true;
        }
        false
    }

    /// Recomputes every arm's cost and the violations after a jump.
    fn reset(&mut self) {
        for k in 0..self.orders.len() {
            self.costs[k] = route_cost(self.tables[k], &self.orders[k]);
        }
        self.violations = self.penalty.map_or(0, |f| f(&self.orders));
    }

    fn fits(&self, k: usize, extra: usize) -> bool {
        !matches!(self.space.cap, Some(c) if self.orders[k].len() + extra > c)
    }

    /// Cheapest insertion, pieces with the fewest allowed arms first.
    fn construct(&mut self) -> bool {
        let p = self.space.num_pieces();
        let arms = |i: usize| {
            (0..self.orders.len())
                .filter(|&k| self.space.allowed[k][i])
                .count()
        };
        let mut pieces: Vec<usize> = (0..p).collect();
        pieces.sort_by_key(|&i| arms(i));
        for i in pieces {
            let mut best: Option<(f64, usize, usize)> = None;
            for k in (0..self.orders.len()).filter(|&k| self.space.allowed[k][i] && self.fits(k, 1))
            {
                for pos in 0..=self.orders[k].len() {
                    let mut o = self.orders[k].clone();
                    o.insert(pos, i);
                    let d = route_cost(self.tables[k], &o) - self.costs[k];
                    if !best.is_some_and(|b| b.0 <= d) {
                        best = Some((d, k, pos));
                    }
                }
            }
            let Some((d, k, pos)) = best else {
                return false;
            };
            self.orders[k].insert(pos, i);
            self.costs[k] += d;
        }
        true
    }

    /// Applies the first improving move found; false at a local optimum.
    fn improve_once(&mut self) -> bool {
        let kk = self.orders.len();
        // Relocate a segment of 1..=3 pieces, possibly reversed, to any arm and position.
        for from in 0..kk {
            for len in 1..=3 {
                for s in 0..self.orders[from].len().saturating_sub(len - 1) {
                    let seg: Vec<usize> = self.orders[from][s..s + len].to_vec();
                    let mut rest = self.orders[from].clone();
                    rest.drain(s..s + len);
                    let rest_cost = route_cost(self.tables[from], &rest);
                    for to in 0..kk {
                        if !seg.iter().all(|&i| self.space.allowed[to][i])
                            || (to != from && !self.fits(to, len))
                        {
                            continue;
                        }
                        let base = if to == from {
                            rest.clone()
                        } else {
                            self.orders[to].clone()
                        };
                        for rev in [false, true].into_iter().take(if len > 1 { 2 } else { 1 }) {
                            for pos in 0..=base.len() {
                                let mut o = base.clone();
                                let mut g = seg.clone();
                                if rev {
                                    g.reverse();
                                }
                                o.splice(pos..pos, g);
                                let c = route_cost(self.tables[to], &o);
                                let moved = if to == from {
                                    self.try_move(&[(to, &o, c)])
                                } else {
                                    self.try_move(&[(from, &rest, rest_cost), (to, &o, c)])
                                };
                                if moved {
                                    return true;
                                }
                            }
                        }
                    }
                }
            }
        }
        // Swap two pieces (any arms, any positions).
        for a in 0..kk {
            for b in a..kk {
                for x in 0..self.orders[a].len() {
                    for y in 0..self.orders[b].len() {
                        if a == b && y <= x {
                            continue;
                        }
                        let (i, j) = (self.orders[a][x], self.orders[b][y]);
                        if !self.space.allowed[a][j] || !self.space.allowed[b][i] {
                            continue;
                        }
                        let mut oa = self.orders[a].clone();
                        if a == b {
                            oa.swap(x, y);
                            let c = route_cost(self.tables[a], &oa);
                            if self.try_move(&[(a, &oa, c)]) {
                                return true;
                            }
                            continue;
                        }
                        let mut ob = self.orders[b].clone();
                        oa[x] = j;
                        ob[y] = i;
                        let (ca, cb) = (
                            route_cost(self.tables[a], &oa),
                            route_cost(self.tables[b], &ob),
                        );
                        if self.try_move(&[(a, &oa, ca), (b, &ob, cb)]) {
                            return true;
                        }
                    }
                }
            }
        }
        // Reverse a stretch of one route.
        for k in 0..kk {
            let n = self.orders[k].len();
            for s in 0..n {
                for e in s + 2..n {
                    let mut o = self.orders[k].clone();
                    o[s..=e].reverse();
                    let c = route_cost(self.tables[k], &o);
                    if self.try_move(&[(k, &o, c)]) {
                        return true;
                    }
                }
            }
        }
        false
    }

    fn descend(&mut self) {
        while self.improve_once() {}
    }

    /// Moves two random pieces to random allowed arms (with room) and positions.
    fn perturb(&mut self, rng: &mut ChaCha8Rng) {
        for _ in 0..2 {
            let from = rng.gen_range(0..self.orders.len());
            if self.orders[from].is_empty() {
                continue;
            }
            let at = rng.gen_range(0..self.orders[from].len());
            let i = self.orders[from].remove(at);
            let arms: Vec<usize> = (0..self.orders.len())
                .filter(|&k| self.space.allowed[k][i] && (k == from || self.fits(k, 1)))
                .collect();
            let to = arms[rng.gen_range(0..arms.len())];
            let pos = rng.gen_range(0..=self.orders[to].len());
            self.orders[to].insert(pos, i);
        }
        self.reset();
    }
}

/// Most sequences [`total_incumbents`] keeps.
const POOL: usize = 16;

/// Distinct feasible sequences of `space` with a low total under `metric`,
/// best first: the local optima the search met (CR-BILP takes the next one
/// as its start once a no-good cut removes the first). Empty when greedy
/// insertion cannot place every piece within the cap (the solve then runs
/// without a start). Deterministic.
pub(crate) fn total_incumbents(
    problem: &Problem,
    metric: Metric,
    space: &Space,
) -> Vec<Vec<Vec<usize>>> {
    let kk = space.num_arms();
    let mut s = Search {
        tables: (0..kk).map(|k| problem.table(k, metric)).collect(),
        space,
        orders: vec![Vec::new(); kk],
        costs: vec![0.0; kk],
        penalty: None,
        violations: 0,
    };
    if !s.construct() {
        return Vec::new();
    }
    s.descend();
    let mut best = (s.total(), s.orders.clone());
    let mut pool = vec![best.clone()];
    let mut rng = ChaCha8Rng::seed_from_u64(7);
    // Iterated local search; a few rounds per piece are enough on the benches.
    for _ in 0..2 * space.num_pieces() {
        s.perturb(&mut rng);
        s.descend();
        if !pool.iter().any(|(_, o)| *o == s.orders) {
            pool.push((s.total(), s.orders.clone()));
        }
        if s.total() < best.0 - EPS {
            best = (s.total(), s.orders.clone());
        } else {
            s.orders = best.1.clone();
            s.reset();
        }
    }
    pool.sort_by(|a, b| a.0.total_cmp(&b.0));
    pool.truncate(POOL);
    pool.into_iter().map(|(_, o)| o).collect()
}

/// A sequence of `space` near `start` that violates nothing, by the same
/// local search with the violations first and the total second (a few
/// seeded perturbations when it sticks); `None` when it finds none. CR-BILP
/// checks it, so known conflicts are harvested without a MILP solve, and a
/// collision-free one bounds the next solves.
pub(crate) fn repair(
    problem: &Problem,
    metric: Metric,
    space: &Space,
    start: &[Vec<usize>],
    violations: Violations<'_>,
    seed: u64,
) -> Option<Vec<Vec<usize>>> {
    let kk = space.num_arms();
    let mut s = Search {
        tables: (0..kk).map(|k| problem.table(k, metric)).collect(),
        space,
        orders: start.to_vec(),
        costs: vec![0.0; kk],
        penalty: Some(violations),
        violations: 0,
    };
    s.reset();
    s.descend();
    let mut best = (s.violations, s.total(), s.orders.clone());
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    for _ in 0..space.num_pieces() {
        if best.0 == 0 {
            break;
        }
        s.perturb(&mut rng);
        s.descend();
        if (s.violations, s.total()) < (best.0, best.1) {
            best = (s.violations, s.total(), s.orders.clone());
        }
    }
    (best.0 == 0).then_some(best.2)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::enumerate::{extremes, DEFAULT_LIMIT};
    use crate::problem::Objective;
    use crate::sequence::objective_value;
    use crate::space::BalanceRule;
    use crate::synthetic::random_problem;

    #[test]
    fn incumbent_is_admitted_and_near_the_enumerated_best() {
        let mut rng = ChaCha8Rng::seed_from_u64(3);
        let mut optimal = 0;
        for case in 0..60 {
            let pb = random_problem(&mut rng, 2 + case % 2, 1 + case % 6);
            let space = Space::new(&pb, true, BalanceRule::Auto).expect("space");
            let pool = total_incumbents(&pb, Metric::Time, &space);
            assert!(pool.iter().all(|o| space.admits(o)), "case {case}");
            let Some(o) = pool.first().cloned() else {
                continue;
            };
            assert!(space.admits(&o), "case {case}: {o:?}");
            let value = objective_value(&pb, Metric::Time, Objective::Total, &o);
            let e = extremes(&pb, &space, Metric::Time, Objective::Total, DEFAULT_LIMIT)
                .expect("enumeration");
            assert!(value >= e.best_value - 1e-9, "case {case}");
            optimal += usize::from(value <= e.best_value + 1e-9);
        }
        assert!(
            optimal >= 45,
            "the local search should mostly find the optimum: {optimal}/60"
        );
    }
}
