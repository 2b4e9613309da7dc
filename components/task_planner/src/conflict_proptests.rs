//! Property tests of the conflict cuts against enumeration on random tasks
//! (p ≤ 6, 2–3 arms, random reachability): the cut row excludes exactly the
//! sequences that contain its conflict, and CR-BILP with an oracle that
//! reports keyed conflicts returns the best collision-free sequence of the
//! space, or proves that none exists.

use crate::conflict::{ArmMotion, Conflict};
use crate::enumerate::{for_each_sequence, DEFAULT_LIMIT};
use crate::makespan::MakespanModel;
use crate::oracle::{Collision, CollisionVerdict, PieceCondition, RoundMotionKey};
use crate::problem::{Metric, Problem};
use crate::sequence::objective_value;
use crate::space::{BalanceRule, Space};
use crate::synthetic::random_problem;
use crate::{crbilp, CrLimits, Objective, Options, Sequence, SolverOptions};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use std::collections::HashSet;

fn all_sequences(space: &Space) -> Vec<Vec<Vec<usize>>> {
    let mut all = Vec::new();
    for_each_sequence(space, DEFAULT_LIMIT, |o| all.push(o.to_vec())).expect("small space");
    all
}

/// A conflict that `orders` contains: two arms' (or one arm's and a
/// standing arm's) motions of a random round, and a random part of the
/// other pieces' states as conditions.
fn conflict_in(rng: &mut ChaCha8Rng, orders: &[Vec<usize>]) -> Conflict {
    let rounds = orders.iter().map(Vec::len).max().unwrap_or(0).max(1);
    let r = rng.gen_range(0..rounds);
    let mut arms: Vec<usize> = (0..orders.len()).collect();
    // Arms with an r-th piece first, so most conflicts are between movers.
    arms.sort_by_key(|&k| (orders[k].len() <= r, rng.gen_range(0..100)));
    let motions: Vec<ArmMotion> = arms[..2]
        .iter()
        .map(|&k| ArmMotion {
            arm: k,
            from: (r > 0).then(|| orders[k].get(r - 1).copied()).flatten(),
            piece: orders[k].get(r).copied(),
            home: orders[k].len() == r + 1,
        })
        .collect();
    let handled: Vec<usize> = motions.iter().filter_map(|m| m.piece).collect();
    let mut context = Vec::new();
    for o in orders {
        for (pos, &q) in o.iter().enumerate() {
            if pos != r && !handled.contains(&q) && rng.gen_bool(0.3) {
                context.push((q, pos < r));
            }
        }
    }
    Conflict {
        round: r,
        motions,
        context,
    }
}

/// The oracle's record of a conflict, with ids and names.
fn keyed(pb: &Problem, c: &Conflict) -> Collision {
    let name = |k: usize| pb.arms[k].name.clone();
    let mut x = Collision::unkeyed(
        c.round,
        (name(c.motions[0].arm), name(c.motions[1].arm)),
        0.1,
        -0.01,
        ("link_7".into(), "link_7".into()),
    );
    x.motions = c
        .motions
        .iter()
        .map(|m| RoundMotionKey {
            arm: name(m.arm),
            from: m.from.map(|i| pb.pieces[i]),
            piece: m.piece.map(|i| pb.pieces[i]),
            home: m.home,
        })
        .collect();
    x.context = c
        .context
        .iter()
        .map(|&(q, placed)| PieceCondition {
            piece: pb.pieces[q],
            placed,
        })
        .collect();
    x
}

#[test]
fn a_conflict_row_cuts_exactly_the_sequences_that_contain_it() {
    let mut rng = ChaCha8Rng::seed_from_u64(71);
    for case in 0..40 {
        let p = rng.gen_range(2..=6);
        let pb = random_problem(&mut rng, 2 + case % 2, p);
        let balance = if case % 3 == 0 {
            BalanceRule::Off
        } else {
            BalanceRule::Auto
        };
        let space = Space::new(&pb, true, balance).expect("space");
        let objective = [Objective::Total, Objective::Makespan, Objective::Async][case % 3];
        let model = MakespanModel::build(
            &pb,
            Metric::Time,
            &space,
            &SolverOptions::default(),
            objective,
        )
        .expect("model");
        let all = all_sequences(&space);
        for _ in 0..6 {
            let at = rng.gen_range(0..all.len());
            let c = conflict_in(&mut rng, &all[at]);
            let rows: Vec<_> = (0..space.longest_route())
                .filter_map(|r| model.conflict_row(&c, r))
                .collect();
            assert!(
                model.conflict_row(&c, c.round).is_some(),
                "case {case}: its own round"
            );
            let mut cut = 0;
            for o in &all {
                let x = model.values(o).expect("every sequence of the space");
                let excluded = rows.iter().any(|(terms, upper)| {
                    let lhs: f64 = terms.iter().map(|(col, v)| v * x[col.index()]).sum();
                    lhs > upper + 1e-9
                });
                assert_eq!(excluded, c.holds(o), "case {case}: {c:?} on {o:?}");
                cut += usize::from(excluded);
            }
            assert!(cut >= 1, "case {case}");
        }
    }
}

#[test]
fn crbilp_with_conflict_cuts_finds_the_best_collision_free_sequence() {
    let mut rng = ChaCha8Rng::seed_from_u64(81);
    for case in 0..50 {
        let p = rng.gen_range(2..=6);
        let pb = random_problem(&mut rng, 2 + case % 2, p);
        let objective = if case % 3 == 0 {
            Objective::Makespan
        } else {
            Objective::Total
        };
        let options = Options {
            objective,
            balance: if case % 4 == 0 {
                BalanceRule::Off
            } else {
                BalanceRule::Auto
            },
            limits: CrLimits {
                max_iterations: 10_000,
                repairs: 8,
                repair_from_pieces: if case % 2 == 0 { 0 } else { 7 },
                max_wall_s: 60.0,
            },
            ..Options::default()
        };
        let space = Space::new(&pb, true, options.balance).expect("space");
        let all = all_sequences(&space);
        // The cell's truth: conflicts planted in random sequences; every
        // fifth case also the round-0 motions of every sequence, so none is free.
        let mut truth: Vec<Conflict> = Vec::new();
        for _ in 0..3 {
            let at = rng.gen_range(0..all.len());
            truth.push(conflict_in(&mut rng, &all[at]));
        }
        if case % 5 == 0 {
            for o in &all {
                let mut c = conflict_in(&mut rng, o);
                c.round = 0;
                c.context.clear();
                for m in &mut c.motions {
                    (m.from, m.piece, m.home) =
                        (None, o[m.arm].first().copied(), o[m.arm].len() == 1);
                }
                if !truth.contains(&c) {
                    truth.push(c);
                }
            }
        }
        let mut checked = HashSet::new();
        let mut reported: Vec<Conflict> = Vec::new();
        let mut oracle = |s: &Sequence| {
            assert!(
                checked.insert(s.orders.clone()),
                "case {case}: checked twice"
            );
            assert!(
                !reported.iter().any(|c| c.holds(&s.orders)),
                "case {case}: {:?} contains a conflict already cut",
                s.orders
            );
            let hits: Vec<&Conflict> = truth.iter().filter(|c| c.holds(&s.orders)).collect();
            if hits.is_empty() {
                return CollisionVerdict::Free;
            }
            reported.extend(hits.iter().map(|&c| c.clone()));
            CollisionVerdict::Collision(hits.iter().map(|c| keyed(&pb, c)).collect())
        };
        let plan =
            crbilp(&pb, &options, &mut oracle).unwrap_or_else(|e| panic!("case {case}: {e}"));
        let value = |o: &[Vec<usize>]| objective_value(&pb, Metric::Time, objective, o);
        let best_free = all
            .iter()
            .filter(|o| !truth.iter().any(|c| c.holds(o)))
            .map(|o| value(o))
            .fold(f64::INFINITY, f64::min);
        if best_free.is_finite() {
            assert_eq!(plan.collision_free, Some(true), "case {case}");
            assert!(
                (plan.objective_value - best_free).abs() <= 1e-6 * (1.0 + best_free),
                "case {case}: {} vs {best_free}",
                plan.objective_value
            );
            assert!(!plan.exhausted);
        } else {
            assert_eq!(plan.collision_free, Some(false), "case {case}");
            assert!(
                plan.exhausted,
                "case {case}: the cuts prove that none is free: {} iterations, {} cuts, {} sequences",
                plan.iterations,
                plan.conflict_cuts,
                all.len()
            );
            let best = all.iter().map(|o| value(o)).fold(f64::INFINITY, f64::min);
            assert!((plan.objective_value - best).abs() <= 1e-6 * (1.0 + best));
        }
        // Every iteration but a free last one reports a new conflict and cuts it.
        assert!(plan.iterations <= truth.len() + 1, "case {case}");
        assert_eq!(plan.conflict_cuts, plan.collisions.len(), "case {case}");
    }
}
