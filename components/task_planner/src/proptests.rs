//! Property tests: the MILPs against exhaustive enumeration on random tasks
//! (p ≤ 6, 2–4 arms, random reachability including one-arm pieces), and
//! CR-BILP against the best collision-free enumerated sequence.
//! Sized for CI (2 cores, debug with opt-level 1).

use crate::enumerate::{extremes, for_each_sequence, DEFAULT_LIMIT};
use crate::problem::{Arc, ArmInput, CostTable, Metric, Problem, Reach};
use crate::sequence::objective_value;
use crate::space::{BalanceRule, Space};
use crate::{bilp, crbilp, rbilp, CollisionVerdict, CrLimits, Objective, Options, Sequence};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use std::collections::HashSet;

/// A random task: costs uniform in [0.5, 10) (NaN on unreachable arcs), and
/// per piece either every arm reaches it, exactly one does, or a random
/// subset; pick and place may fail separately on the other arms.
pub(crate) fn random_problem(rng: &mut ChaCha8Rng, arms: usize, pieces: usize) -> Problem {
    let mut reach: Vec<Reach> = (0..arms).map(|_| Reach::all(pieces)).collect();
    for i in 0..pieces {
        let mode = rng.gen_range(0..10);
        let keeper = rng.gen_range(0..arms);
        for (k, r) in reach.iter_mut().enumerate() {
            let drop = match mode {
                0..=4 => false,
                5..=7 => k != keeper,
                _ => k != keeper && rng.gen_bool(0.5),
            };
            if drop {
                match rng.gen_range(0..3) {
                    0 => r.pick[i] = false,
                    1 => r.place[i] = false,
                    _ => {
                        r.pick[i] = false;
                        r.place[i] = false;
                    }
                }
            }
        }
    }
    let arms = reach
        .into_iter()
        .enumerate()
        .map(|(k, reach)| {
            let usable = |a: Arc| match a {
                Arc::HomeToPick(i) | Arc::PickToPlace(i) | Arc::PlaceToHome(i) => reach.piece(i),
                Arc::PlaceToPick(i, j) => reach.piece(i) && reach.piece(j),
                Arc::Idle => true,
            };
            let time = CostTable::from_fn(pieces, |a| {
                if usable(a) {
                    rng.gen_range(0.5..10.0)
                } else {
                    f64::NAN
                }
            });
            let distance = Some(CostTable::from_fn(pieces, |_| rng.gen_range(0.1..2.0)));
            ArmInput {
                name: format!("arm{k}"),
                reach,
                time,
                distance,
            }
        })
        .collect();
    Problem {
        pieces: (0..pieces as u32).map(|i| 100 + i).collect(),
        arms,
    }
}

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
    o.solver.subtours = crate::Subtours::Lazy;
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
    CollisionVerdict::Collision(crate::Collision {
        round: 0,
        arms: ("arm0".into(), "arm1".into()),
        time_s: 0.5,
        min_distance_m: -0.01,
        links: ("link_7".into(), "link_6".into()),
    })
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
            max_wall_s: 60.0,
        },
        ..Options::default()
    };
    if lazy {
        options.solver.subtours = crate::Subtours::Lazy;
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

/// Diagnosis: `cargo test -p tma-task-planner highs_log -- --ignored --nocapture`.
#[test]
#[ignore]
fn highs_log_of_a_bench_instance() {
    let n: usize = std::env::var("TP_PIECES")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(4);
    let pb = crate::synthetic::SyntheticCell::default().generate(n, 1000);
    let mut o = Options::default();
    o.solver.log = true;
    if std::env::var("TP_MAKESPAN").is_ok() {
        o.objective = Objective::Makespan;
    }
    let t = std::time::Instant::now();
    let r = if std::env::var("TP_BILP").is_ok() {
        bilp(&pb, &o)
    } else {
        rbilp(&pb, &o)
    };
    println!("{:?} in {:?}", r.map(|p| p.objective_value), t.elapsed());
}

/// Diagnosis under a loaded machine: per bench instance the fastest of 7
/// solves, then the median over instances.
/// `TP_PIECES=4 TP_BILP=1 cargo test -p tma-task-planner solve_time_profile -- --ignored --nocapture`.
#[test]
#[ignore]
fn solve_time_profile() {
    let n: usize = std::env::var("TP_PIECES")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(4);
    let arms: usize = std::env::var("TP_ARMS")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(2);
    let mut o = Options::default();
    if std::env::var("TP_MAKESPAN").is_ok() {
        o.objective = Objective::Makespan;
    }
    o.solver.presolve = std::env::var("TP_PRESOLVE_OFF").is_err();
    if std::env::var("TP_LAZY").is_ok() {
        o.solver.subtours = crate::Subtours::Lazy;
    }
    let reps = if n > 12 { 2 } else { 7 };
    let cell = crate::synthetic::SyntheticCell::with_arms(arms);
    let mut mins: Vec<f64> = (0..16)
        .map(|s| {
            let pb = cell.generate(n, 1000 + s);
            (0..reps)
                .map(|_| {
                    let t = std::time::Instant::now();
                    let r = if std::env::var("TP_BILP").is_ok() {
                        bilp(&pb, &o)
                    } else {
                        rbilp(&pb, &o)
                    };
                    assert!(r.is_ok());
                    t.elapsed().as_secs_f64() * 1e3
                })
                .fold(f64::INFINITY, f64::min)
        })
        .collect();
    mins.sort_by(f64::total_cmp);
    println!(
        "p={n} K={arms}: per-instance min ms: median {:.3}, max {:.3}, all {:?}",
        mins[8],
        mins[15],
        mins.iter()
            .map(|m| (m * 1000.0).round() / 1000.0)
            .collect::<Vec<_>>()
    );
}
