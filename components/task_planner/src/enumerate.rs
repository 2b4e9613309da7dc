//! Every feasible sequence of a [`Space`], and the paper's baselines from it:
//! the count, BSEQ (best), WSEQ (worst) and RSEQ (seeded uniform random).
//!
//! A sequence is built piece by piece: piece i goes to an allowed arm with
//! room under the cap, at any of the len+1 positions of that arm's current
//! order. Each (assignment, per-arm order) pair is produced exactly once.

use crate::error::PlanError;
use crate::problem::{Metric, Objective, Problem};
use crate::sequence::objective_value;
use crate::space::Space;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

/// Default bound on the number of sequences an enumeration visits.
pub const DEFAULT_LIMIT: u64 = 20_000_000;

/// Calls `visit` with every feasible sequence (per-arm piece-index orders), in
/// a fixed order. Fails before visiting more than `limit` sequences.
pub fn for_each_sequence(
    space: &Space,
    limit: u64,
    mut visit: impl FnMut(&[Vec<usize>]),
) -> Result<u64, PlanError> {
    let mut orders = vec![Vec::new(); space.num_arms()];
    let mut count = 0u64;
    if !rec(space, 0, &mut orders, &mut count, limit, &mut visit) {
        return Err(PlanError::TooManySequences { limit });
    }
    Ok(count)
}

fn rec(
    space: &Space,
    i: usize,
    orders: &mut [Vec<usize>],
    count: &mut u64,
    limit: u64,
    visit: &mut dyn FnMut(&[Vec<usize>]),
) -> bool {
    if i == space.num_pieces() {
        if *count >= limit {
            return false;
        }
        *count += 1;
        visit(orders);
        return true;
    }
    for k in 0..orders.len() {
        if !space.allowed[k][i] || space.cap.is_some_and(|c| orders[k].len() >= c) {
            continue;
        }
        for pos in 0..=orders[k].len() {
            orders[k].insert(pos, i);
            let ok = rec(space, i + 1, orders, count, limit, visit);
            orders[k].remove(pos);
            if !ok {
                return false;
            }
        }
    }
    true
}

/// Number of feasible sequences.
pub fn count(space: &Space, limit: u64) -> Result<u64, PlanError> {
    for_each_sequence(space, limit, |_| {})
}

/// The best and the worst sequence under `metric` and `objective`, with their
/// values and the count: BSEQ and WSEQ. Ties keep the first in enumeration order.
pub fn extremes(
    problem: &Problem,
    space: &Space,
    metric: Metric,
    objective: Objective,
    limit: u64,
) -> Result<Extremes, PlanError> {
    let mut best: Option<(f64, Vec<Vec<usize>>)> = None;
    let mut worst: Option<(f64, Vec<Vec<usize>>)> = None;
    let count = for_each_sequence(space, limit, |o| {
        let v = objective_value(problem, metric, objective, o);
        if !matches!(&best, Some((b, _)) if v >= *b) {
            best = Some((v, o.to_vec()));
        }
        if !matches!(&worst, Some((w, _)) if v <= *w) {
            worst = Some((v, o.to_vec()));
        }
    })?;
    match (best, worst) {
        (Some(b), Some(w)) => Ok(Extremes {
            best: b.1,
            best_value: b.0,
            worst: w.1,
            worst_value: w.0,
            count,
        }),
        _ => Err(PlanError::Infeasible),
    }
}

/// BSEQ, WSEQ and the count of one enumeration.
#[derive(Clone, Debug, PartialEq)]
pub struct Extremes {
    /// BSEQ: per-arm piece-index orders of the best sequence.
    pub best: Vec<Vec<usize>>,
    /// Its objective value.
    pub best_value: f64,
    /// WSEQ: the worst sequence.
    pub worst: Vec<Vec<usize>>,
    /// Its objective value.
    pub worst_value: f64,
    /// Number of feasible sequences.
    pub count: u64,
}

/// `n` sequences drawn uniformly (with replacement) from the feasible space
/// with a seeded ChaCha8 generator: RSEQ is `random_sequences(.., 1, seed)`.
/// Two passes: count, then pick the drawn indices.
pub fn random_sequences(
    space: &Space,
    n: usize,
    seed: u64,
    limit: u64,
) -> Result<Vec<Vec<Vec<usize>>>, PlanError> {
    let total = count(space, limit)?;
    if total == 0 {
        return Err(PlanError::Infeasible);
    }
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let draws: Vec<u64> = (0..n).map(|_| rng.gen_range(0..total)).collect();
    let mut order: Vec<usize> = (0..n).collect();
    order.sort_by_key(|&d| draws[d]);
    let mut out = vec![Vec::new(); n];
    let mut next = 0;
    let mut index = 0u64;
    for_each_sequence(space, limit, |o| {
        while next < n && draws[order[next]] == index {
            out[order[next]] = o.to_vec();
            next += 1;
        }
        index += 1;
    })?;
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn space(k: usize, p: usize, cap: Option<usize>) -> Space {
        Space {
            allowed: vec![vec![true; p]; k],
            cap,
        }
    }

    #[test]
    fn counts_match_closed_forms() {
        // 4 pieces, 2 arms, cap 2: C(4,2)·2!·2! = 24 (the paper's lower figure).
        assert_eq!(count(&space(2, 4, Some(2)), DEFAULT_LIMIT), Ok(24));
        // No cap: K(K+1)...(K+p−1) = 2·3·4·5 = 120.
        assert_eq!(count(&space(2, 4, None), DEFAULT_LIMIT), Ok(120));
        assert_eq!(count(&space(3, 3, None), DEFAULT_LIMIT), Ok(3 * 4 * 5));
        // Piece 0 only on arm 1.
        let mut s = space(2, 3, Some(2));
        s.allowed[0][0] = false;
        // Arm 1 gets piece 0 plus at most one more: {0}+{1,2} on arm 0 (1·2) or {0,1}/{0,2} (2·2·1).
        assert_eq!(count(&s, DEFAULT_LIMIT), Ok(2 + 4));
    }

    #[test]
    fn every_sequence_is_distinct_and_admitted() {
        let s = space(3, 4, Some(2));
        let mut seen = std::collections::HashSet::new();
        let n = for_each_sequence(&s, DEFAULT_LIMIT, |o| {
            assert!(s.admits(o));
            assert!(seen.insert(o.to_vec()));
        });
        assert_eq!(n, Ok(seen.len() as u64));
    }

    #[test]
    fn limit_is_enforced() {
        assert_eq!(
            count(&space(2, 4, None), 100),
            Err(PlanError::TooManySequences { limit: 100 })
        );
    }

    #[test]
    fn random_draws_are_seeded_and_feasible() {
        let s = space(2, 4, Some(2));
        let a = random_sequences(&s, 50, 7, DEFAULT_LIMIT).unwrap_or_default();
        let b = random_sequences(&s, 50, 7, DEFAULT_LIMIT).unwrap_or_default();
        assert_eq!(a.len(), 50);
        assert_eq!(a, b);
        assert!(a.iter().all(|o| s.admits(o)));
        let distinct: std::collections::HashSet<_> = a.iter().collect();
        assert!(
            distinct.len() > 10,
            "50 draws from 24 should hit many: {}",
            distinct.len()
        );
    }
}
