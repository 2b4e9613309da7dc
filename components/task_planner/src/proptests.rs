//! Property tests: the MILPs against exhaustive enumeration on random tasks
//! (p ≤ 6, 2–4 arms, random reachability including one-arm pieces), and
//! CR-BILP against the best collision-free enumerated sequence (and, with the
//! async objective, the least delayed one).
//! Sized for CI (2 cores, debug with opt-level 1).

use crate::enumerate::{extremes, for_each_sequence, DEFAULT_LIMIT};
use crate::problem::{Metric, Problem};
use crate::sequence::objective_value;
use crate::space::{BalanceRule, Space};
use crate::synthetic::random_problem;
use crate::{
    bilp, crbilp, rbilp, CollisionVerdict, CrLimits, Formulation, Objective, Options, Sequence,
    Subtours,
};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use std::collections::HashSet;

fn close(a: f64, b: f64) -> bool {
    (a - b).abs() <= 1e-6 * (1.0 + a.abs().max(b.abs()))
}

/// R-BILP's optimum equals BSEQ on random tasks, for one objective.
fn milp_matches_enumeration(objective: Objective, cases: &[(usize, usize, u64)]) {
    let options = Options {
        objective,
        ..Options::default()
    };
    milp_matches_enumeration_with(options, cases);
}

/// The same with any options.
fn milp_matches_enumeration_with(options: Options, cases: &[(usize, usize, u64)]) {
    let objective = options.objective;
    for &(arms, n, seed0) in cases {
        let mut rng = ChaCha8Rng::seed_from_u64(seed0);
        for case in 0..n {
            let p = rng.gen_range(1..=6usize.min(if arms >= 4 { 5 } else { 6 }));
            let pb = random_problem(&mut rng, arms, p);
            let ctx = format!("{objective:?} arms={arms} p={p} seed={seed0} case={case}");
            let plan = rbilp(&pb, &options).unwrap_or_else(|e| panic!("{ctx}: {e}"));
            let space =
                Space::new(&pb, true, BalanceRule::Auto).unwrap_or_else(|e| panic!("{ctx}: {e}"));
            assert!(
                space.admits(&plan.sequence.orders),
                "{ctx}: {:?}",
                plan.sequence.orders
            );
            let e = extremes(&pb, &space, Metric::Time, objective, DEFAULT_LIMIT)
                .unwrap_or_else(|e| panic!("{ctx}: {e}"));
            assert!(
                close(plan.objective_value, e.best_value),
                "{ctx}: milp {} vs bseq {}",
                plan.objective_value,
                e.best_value
            );
            let recomputed = objective_value(&pb, Metric::Time, objective, &plan.sequence.orders);
            assert!(close(plan.objective_value, recomputed), "{ctx}");
            assert!(e.worst_value >= e.best_value);
        }
    }
}

#[test]
fn rbilp_total_equals_bseq_on_random_tasks() {
    milp_matches_enumeration(Objective::Total, &[(2, 150, 1), (3, 100, 2), (4, 30, 3)]);
}

#[test]
fn lazy_subtour_cuts_equal_bseq_on_random_tasks() {
    let mut o = Options::default();
    o.solver.subtours = Subtours::Lazy;
    milp_matches_enumeration_with(o, &[(2, 60, 4), (3, 40, 5)]);
}

#[test]
fn makespan_milp_equals_enumerated_best_makespan() {
    milp_matches_enumeration(
        Objective::Makespan,
        &[(2, 120, 11), (3, 80, 12), (4, 20, 13)],
    );
}

#[test]
fn async_milp_equals_enumerated_best_longest_arm() {
    milp_matches_enumeration(Objective::Async, &[(2, 120, 31), (3, 80, 32), (4, 20, 33)]);
}

#[test]
fn bilp_equals_enumerated_best_distance_without_reachability() {
    let mut rng = ChaCha8Rng::seed_from_u64(21);
    let mut invalid = 0;
    for case in 0..80 {
        let arms = 2 + case % 2;
        let p = rng.gen_range(1..=6);
        let pb = random_problem(&mut rng, arms, p);
        let plan = bilp(&pb, &Options::default()).unwrap_or_else(|e| panic!("case {case}: {e}"));
        let space = Space::new(&pb, false, BalanceRule::Auto).unwrap_or_else(|e| panic!("{e}"));
        let e = extremes(
            &pb,
            &space,
            Metric::Distance,
            Objective::Total,
            DEFAULT_LIMIT,
        )
        .unwrap_or_else(|e| panic!("{e}"));
        assert!(close(plan.objective_value, e.best_value), "case {case}");
        let reaches = plan
            .sequence
            .orders
            .iter()
            .enumerate()
            .all(|(k, o)| o.iter().all(|&i| pb.arms[k].reach.piece(i)));
        assert_eq!(plan.valid, reaches, "case {case}");
        invalid += usize::from(!plan.valid);
    }
    assert!(
        invalid > 0,
        "the random tasks should make BILP pick unreachable assignments sometimes"
    );
}

#[test]
fn subtour_elimination_holds_with_eight_pieces() {
    let mut rng = ChaCha8Rng::seed_from_u64(31);
    for case in 0..4 {
        let pb = random_problem(&mut rng, 2, 8);
        let plan = rbilp(&pb, &Options::default()).unwrap_or_else(|e| panic!("case {case}: {e}"));
        let space = Space::new(&pb, true, BalanceRule::Auto).unwrap_or_else(|e| panic!("{e}"));
        let e = extremes(&pb, &space, Metric::Time, Objective::Total, DEFAULT_LIMIT)
            .unwrap_or_else(|e| panic!("{e}"));
        assert!(close(plan.objective_value, e.best_value), "case {case}");
    }
}

/// All feasible sequences with their objective values, best first.
fn ranked(pb: &Problem, objective: Objective) -> Vec<(f64, Vec<Vec<usize>>)> {
    let space = Space::new(pb, true, BalanceRule::Auto).unwrap_or_else(|e| panic!("{e}"));
    let mut all = Vec::new();
    let r = for_each_sequence(&space, DEFAULT_LIMIT, |o| {
        all.push((objective_value(pb, Metric::Time, objective, o), o.to_vec()))
    });
    assert!(r.is_ok());
    all.sort_by(|a, b| a.0.total_cmp(&b.0));
    all
}

fn collision() -> CollisionVerdict {
    CollisionVerdict::Collision(vec![crate::Collision::unkeyed(
        0,
        ("arm0".into(), "arm1".into()),
        0.5,
        -0.01,
        ("link_7".into(), "link_6".into()),
    )])
}

/// CR-BILP against the best sequence the oracle accepts, for a predicate oracle.
fn crbilp_matches(
    objective: Objective,
    lazy: bool,
    pb: &Problem,
    forbidden: impl Fn(&Sequence) -> bool,
    ctx: &str,
) {
    let all = ranked(pb, objective);
    let mut options = Options {
        objective,
        limits: CrLimits {
            max_iterations: 10_000,
            repairs: 8,
            repair_from_pieces: 7,
            max_wall_s: 60.0,
        },
        ..Options::default()
    };
    if lazy {
        options.solver.subtours = Subtours::Lazy;
    }
    let mut checked = HashSet::new();
    let mut oracle = |s: &Sequence| {
        assert!(
            checked.insert(s.orders.clone()),
            "{ctx}: sequence checked twice: the cut did not remove it"
        );
        if forbidden(s) {
            collision()
        } else {
            CollisionVerdict::Free
        }
    };
    let plan = crbilp(pb, &options, &mut oracle).unwrap_or_else(|e| panic!("{ctx}: {e}"));
    let free: Vec<&(f64, Vec<Vec<usize>>)> = all
        .iter()
        .filter(|(_, o)| !forbidden(&Sequence::from_orders(pb, o.clone())))
        .collect();
    match free.first() {
        Some((best, orders)) => {
            assert_eq!(plan.collision_free, Some(true), "{ctx}");
            assert!(
                close(plan.objective_value, *best),
                "{ctx}: {} vs {}",
                plan.objective_value,
                best
            );
            let unique = !matches!(free.get(1), Some((second, _)) if *second - *best <= 1e-6);
            if unique {
                assert_eq!(&plan.sequence.orders, orders, "{ctx}");
            }
            // It visited exactly the sequences better than the best free one (plus it).
            let better = all.iter().filter(|(v, _)| *v < *best - 1e-6).count();
            assert!(plan.iterations > better, "{ctx}");
            assert_eq!(plan.collisions.len(), plan.iterations - 1, "{ctx}");
        }
        None => {
            assert_eq!(plan.collision_free, Some(false), "{ctx}");
            assert_eq!(
                plan.iterations,
                all.len(),
                "{ctx}: every sequence checked once, then exhausted"
            );
            assert!(
                close(plan.objective_value, all[0].0),
                "{ctx}: the fallback is the first (optimal) sequence"
            );
        }
    }
}

#[test]
fn crbilp_returns_best_sequence_without_same_round_pair() {
    let mut rng = ChaCha8Rng::seed_from_u64(41);
    for case in 0..60 {
        let arms = 2 + case % 2;
        let p = rng.gen_range(2..=5);
        let pb = random_problem(&mut rng, arms, p);
        let (a, b) = (pb.pieces[0], pb.pieces[1]);
        let same_round = move |s: &Sequence| {
            s.rounds.iter().any(|r| {
                r.tasks.iter().any(|t| t.piece == a) && r.tasks.iter().any(|t| t.piece == b)
            })
        };
        let objective = if case % 3 == 0 {
            Objective::Makespan
        } else {
            Objective::Total
        };
        crbilp_matches(
            objective,
            case % 4 == 1,
            &pb,
            same_round,
            &format!("pair case {case}"),
        );
    }
}

#[test]
fn crbilp_returns_best_sequence_outside_a_random_forbidden_set() {
    let mut rng = ChaCha8Rng::seed_from_u64(51);
    for case in 0..40 {
        let p = rng.gen_range(1..=4);
        let pb = random_problem(&mut rng, 2 + case % 2, p);
        // Forbid the best ones with high probability, so the loop iterates;
        // every fifth case forbids everything (fallback).
        let all = ranked(&pb, Objective::Total);
        let everything = case % 5 == 0;
        let forbidden: HashSet<Vec<Vec<usize>>> = all
            .iter()
            .enumerate()
            .filter(|(rank, _)| everything || rng.gen_bool(if *rank < 4 { 0.8 } else { 0.3 }))
            .map(|(_, (_, o))| o.clone())
            .collect();
        crbilp_matches(
            Objective::Total,
            case % 2 == 1,
            &pb,
            |s| forbidden.contains(&s.orders),
            &format!("set case {case}"),
        );
    }
}

#[test]
fn crbilp_stops_at_the_iteration_limit_with_the_first_sequence() {
    let mut rng = ChaCha8Rng::seed_from_u64(61);
    let pb = random_problem(&mut rng, 2, 4);
    let options = Options {
        limits: CrLimits {
            max_iterations: 3,
            repairs: 8,
            repair_from_pieces: 7,
            max_wall_s: 60.0,
        },
        ..Options::default()
    };
    let mut first = None;
    let mut oracle = |s: &Sequence| {
        first.get_or_insert(s.orders.clone());
        collision()
    };
    let plan = crbilp(&pb, &options, &mut oracle).unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(
        (plan.iterations, plan.collision_free, plan.collisions.len()),
        (3, Some(false), 3)
    );
    assert_eq!(Some(plan.sequence.orders.clone()), first);
    let r = rbilp(&pb, &Options::default()).unwrap_or_else(|e| panic!("{e}"));
    assert!(close(plan.objective_value, r.objective_value));
}

// The routing MILP (`routing.rs`) with either subtour elimination, against
// enumeration: the tests above run the default, which puts these small tasks
// on the position formulation.

fn routing(subtours: Subtours) -> Options {
    let mut o = Options::default();
    o.solver.formulation = Formulation::Routing;
    o.solver.subtours = subtours;
    o
}

/// The property tests run the default, which puts these small tasks on
/// the position formulation; here the routing MILP with either subtour
/// elimination, against enumeration.
#[test]
fn routing_optimum_equals_the_enumerated_best() {
    let mut rng = ChaCha8Rng::seed_from_u64(71);
    for case in 0..120 {
        let o = routing(if case % 2 == 0 {
            Subtours::Lazy
        } else {
            Subtours::Mtz
        });
        let arms = 2 + case % 3 / 2;
        let p = rng.gen_range(1..=6);
        let pb = random_problem(&mut rng, arms, p);
        let (plan, reach, metric) = if case % 3 == 0 {
            (bilp(&pb, &o), false, Metric::Distance)
        } else {
            (rbilp(&pb, &o), true, Metric::Time)
        };
        let plan = plan.unwrap_or_else(|e| panic!("case {case}: {e}"));
        let space = Space::new(&pb, reach, BalanceRule::Auto).expect("space");
        let e =
            extremes(&pb, &space, metric, Objective::Total, DEFAULT_LIMIT).expect("enumeration");
        assert!(space.admits(&plan.sequence.orders), "case {case}");
        assert!(
            close(plan.objective_value, e.best_value),
            "case {case}: {} vs {}",
            plan.objective_value,
            e.best_value
        );
    }
}

/// CR-BILP on the routing MILP (no-good cuts on a model with subtour
/// cuts and a MIP start) returns the best sequence outside a forbidden set.
#[test]
fn routing_crbilp_skips_exactly_the_forbidden_sequences() {
    let mut rng = ChaCha8Rng::seed_from_u64(72);
    for case in 0..30 {
        let mut o = routing(if case % 2 == 0 {
            Subtours::Lazy
        } else {
            Subtours::Mtz
        });
        o.limits = CrLimits {
            max_iterations: 10_000,
            repairs: 8,
            repair_from_pieces: 7,
            max_wall_s: 60.0,
        };
        let p = rng.gen_range(2..=4);
        let pb = random_problem(&mut rng, 2, p);
        let all = ranked(&pb, Objective::Total);
        let forbidden: Vec<Vec<Vec<usize>>> = all
            .iter()
            .take(rng.gen_range(0..=all.len().min(6)))
            .map(|(_, o)| o.clone())
            .collect();
        let mut oracle = |s: &Sequence| {
            if forbidden.contains(&s.orders) {
                collision()
            } else {
                CollisionVerdict::Free
            }
        };
        let plan = crbilp(&pb, &o, &mut oracle).unwrap_or_else(|e| panic!("case {case}: {e}"));
        match all.iter().find(|(_, s)| !forbidden.contains(s)) {
            Some((best, _)) => {
                assert_eq!(plan.collision_free, Some(true), "case {case}");
                assert!(close(plan.objective_value, *best), "case {case}");
            }
            None => {
                assert_eq!(plan.collision_free, Some(false), "case {case}");
                assert_eq!(plan.iterations, all.len(), "case {case}");
            }
        }
    }
}

/// CR-BILP with the async objective and an oracle that delays some
/// sequences (executed makespan = objective × a factor of 1.0–1.3 drawn from
/// the orders; factor 1: free) returns the enumerated sequence of the least
/// executed makespan, checks no sequence twice, and says whether it is free.
#[test]
fn async_crbilp_returns_the_least_delayed_makespan() {
    let mut rng = ChaCha8Rng::seed_from_u64(41);
    for case in 0..40 {
        let p = rng.gen_range(2..=6usize);
        let pb = random_problem(&mut rng, 2, p);
        let ctx = format!("p={p} case={case}");
        let factor = |o: &[Vec<usize>]| {
            let h = o
                .iter()
                .flatten()
                .enumerate()
                .fold(case as u64 + 7, |h, (i, &x)| {
                    h.wrapping_mul(31).wrapping_add(((i + 1) * (x + 3)) as u64)
                });
            1.0 + 0.1 * (h % 4) as f64
        };
        let all = ranked(&pb, Objective::Async);
        let executed =
            |o: &[Vec<usize>]| objective_value(&pb, Metric::Time, Objective::Async, o) * factor(o);
        let best = all
            .iter()
            .map(|(_, o)| executed(o))
            .fold(f64::INFINITY, f64::min);
        let mut checked = HashSet::new();
        let mut oracle = |s: &Sequence| {
            assert!(checked.insert(s.orders.clone()), "{ctx}: checked twice");
            if factor(&s.orders) == 1.0 {
                return CollisionVerdict::Free;
            }
            let CollisionVerdict::Collision(collisions) = collision() else {
                unreachable!()
            };
            CollisionVerdict::Delayed {
                collisions,
                makespan_s: executed(&s.orders),
            }
        };
        let options = Options {
            objective: Objective::Async,
            ..Options::default()
        };
        let plan = crbilp(&pb, &options, &mut oracle).unwrap_or_else(|e| panic!("{ctx}: {e}"));
        let got = executed(&plan.sequence.orders);
        assert!(close(got, best), "{ctx}: {got} vs the least {best}");
        assert_eq!(
            plan.collision_free,
            Some(factor(&plan.sequence.orders) == 1.0),
            "{ctx}"
        );
    }
}
