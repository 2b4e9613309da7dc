//! Every strategy on hundreds of seeded tasks (release: 2 × 150; debug: 2 × 12),
//! checked independently of the planner: a dense fixed-step re-check of the
//! merged plan (its own sampling of each segment, its own carrying state from
//! the gripper events), continuity, pieces picked and placed in order at the
//! right poses, both arms home at the end.

use rayon::prelude::*;
use tma_cell::Cell;
use tma_global_motion_planner::scenario::{sequence, Sharing};
use tma_global_motion_planner::*;

/// Dense re-check step, s.
const STEP_S: f64 = 0.005;

fn cell() -> Cell {
    match Cell::load(concat!(env!("CARGO_MANIFEST_DIR"), "/../../models")) {
        Ok(c) => c,
        Err(e) => panic!("committed cell does not load: {e}"),
    }
}

fn seeds() -> u64 {
    if cfg!(debug_assertions) {
        12
    } else {
        150
    }
}

/// Position of a timeline at plan time `t`, from its own segments.
fn at(a: &ArmTimeline, t: f64) -> [f64; 7] {
    let s = a.segments.iter().rev().find(|s| s.start_s <= t);
    s.map_or(a.start, |s| s.trajectory.position(t - s.start_s))
}

/// Whether the gripper holds a piece at `t`: the last event at or before `t` closed it.
fn holding(a: &ArmTimeline, t: f64) -> bool {
    a.gripper
        .iter()
        .rev()
        .find(|e| e.time_s <= t)
        .is_some_and(|e| e.action == GripperAction::Close)
}

/// The dense re-check; returns the smallest distance seen.
fn dense_min(cell: &Cell, p: &ExecutionPlan) -> (f64, f64) {
    let piece = cell.carried_piece();
    let (a, b) = (&p.arms[0], &p.arms[1]);
    let (arm_a, arm_b) = (&cell.arms[a.index], &cell.arms[b.index]);
    let end = p.makespan_s();
    let mut worst = (f64::INFINITY, 0.0);
    let n = (end / STEP_S).ceil() as usize;
    for i in 0..=n {
        let t = (i as f64 * STEP_S).min(end);
        let (pa, pb) = (
            holding(a, t).then_some(piece),
            holding(b, t).then_some(piece),
        );
        let d = cell
            .arm_arm_distance(arm_a, &at(a, t), pa.as_ref(), arm_b, &at(b, t), pb.as_ref())
            .distance;
        if d < worst.0 {
            worst = (d, t);
        }
    }
    worst
}

/// Order, poses, continuity and home; panics with the seed on failure.
fn check_structure(cell: &Cell, seq: &TaskSequence, p: &ExecutionPlan, what: &str) {
    for (k, a) in p.arms.iter().enumerate() {
        let arm = &cell.arms[a.index];
        let mut q = a.start;
        let mut t = 0.0;
        for s in &a.segments {
            assert!((s.start_s - t).abs() < 1e-9, "{what}: {} gap at {t}", a.arm);
            let jump = s
                .trajectory
                .start()
                .iter()
                .zip(&q)
                .map(|(x, y)| (x - y).abs())
                .fold(0.0, f64::max);
            assert!(jump < 1e-6, "{what}: {} jumps {jump} rad at {t}", a.arm);
            q = s.trajectory.end();
            t = s.end_s();
        }
        let home = q
            .iter()
            .zip(&arm.home)
            .map(|(x, y)| (x - y).abs())
            .fold(0.0, f64::max);
        assert!(home < 1e-6, "{what}: {} ends {home} rad from home", a.arm);
        let want: Vec<(GripperAction, PieceId)> = seq.per_arm[k]
            .iter()
            .flat_map(|p| [(GripperAction::Close, p.id), (GripperAction::Open, p.id)])
            .collect();
        let got: Vec<_> = a.gripper.iter().map(|e| (e.action, e.piece)).collect();
        assert_eq!(got, want, "{what}: {} gripper events", a.arm);
        assert!(
            a.gripper.windows(2).all(|w| w[0].time_s <= w[1].time_s),
            "{what}: events out of order"
        );
        for e in &a.gripper {
            let task = seq.per_arm[k].iter().find(|p| p.id == e.piece).map(|p| {
                if e.action == GripperAction::Close {
                    p.pick
                } else {
                    p.place
                }
            });
            let Some(pose) = task else {
                panic!("{what}: unknown piece {}", e.piece)
            };
            let tcp = arm.fk_tcp(&at(a, e.time_s)).p;
            let want = cell.grasp_pose(pose.x, pose.y, pose.yaw).p;
            assert!(
                (tcp - want).norm() < 2e-3,
                "{what}: {} {:?} piece {} at {:?}, not {:?}",
                a.arm,
                e.action,
                e.piece,
                tcp,
                want
            );
        }
    }
}

#[test]
fn every_strategy_is_collision_free_under_a_dense_recheck_and_keeps_the_order() {
    let cell = cell();
    let planner = SimplePlanner::new(&cell);
    let margin = cell.margin();
    let cases: Vec<(u64, Sharing)> = (0..seeds())
        .flat_map(|s| [(s, Sharing::Nearest), (s + 10_000, Sharing::Random)])
        .collect();
    let results: Vec<_> = cases
        .par_iter()
        .filter_map(|&(seed, sharing)| {
            let seq = sequence(&cell, 4, seed, sharing)?;
            let rounds = plan_rounds(&cell, &seq, &planner).ok()?;
            let collides = !verify_rounds(&cell, &rounds).is_free();
            let mut out = Vec::new();
            for (k, strategy) in Strategy::ALL.into_iter().enumerate() {
                let what = format!("seed {seed} {sharing:?} {}", strategy.name());
                match plan_strategy(
                    &cell,
                    &planner,
                    &rounds,
                    strategy,
                    &StrategyOptions::default(),
                ) {
                    Ok(p) => {
                        check_structure(&cell, &seq, &p, &what);
                        let (d, t) = dense_min(&cell, &p);
                        assert!(
                            d > margin - 1e-4,
                            "{what}: dense re-check finds {d:.5} m at {t:.3} s (margin {margin})"
                        );
                        out.push((k, Some(p.makespan_s())));
                    }
                    // A pick next to a piece already placed (or a place next to
                    // one not yet picked): the reference planner cannot go
                    // around it, the final check refuses the plan.
                    Err(GmpError::Blocked { .. } | GmpError::PlanHitsPiece { .. }) => {
                        out.push((k, None))
                    }
                    Err(e) => panic!("{what}: {e}"),
                }
            }
            Some((collides, out))
        })
        .collect();
    let n = results.len();
    let colliding = results.iter().filter(|r| r.0).count();
    assert!(n as u64 >= seeds(), "only {n} tasks generated");
    assert!(
        colliding > 0,
        "no task collides: the test would not exercise the strategies"
    );
    for (k, s) in Strategy::ALL.into_iter().enumerate() {
        let planned = results.iter().filter(|r| r.1[k].1.is_some()).count();
        eprintln!(
            "{}: {planned}/{n} planned ({colliding} tasks collide simultaneously)",
            s.name()
        );
        // Only `Blocked` (the waiting arm in the way even parked) and `PlanHitsPiece`
        // may fail; they must stay rare.
        assert!(
            planned * 100 >= n * 70,
            "{}: only {planned}/{n} planned",
            s.name()
        );
    }
}

#[test]
fn coordinated_beats_the_paper_strategies_and_async_beats_coordinated_on_mean_makespan() {
    let cell = cell();
    let planner = SimplePlanner::new(&cell);
    let rows: Vec<[f64; 5]> = (0..seeds() / 3 + 4)
        .into_par_iter()
        .filter_map(|seed| {
            let rounds = plan_rounds(
                &cell,
                &sequence(&cell, 4, seed, Sharing::Nearest)?,
                &planner,
            )
            .ok()?;
            let mut row = [0.0; 5];
            for (k, s) in Strategy::ALL.into_iter().enumerate() {
                row[k] = plan_strategy(&cell, &planner, &rounds, s, &StrategyOptions::default())
                    .ok()?
                    .makespan_s();
            }
            Some(row)
        })
        .collect();
    assert!(
        rows.len() >= 3,
        "too few tasks every strategy plans: {}",
        rows.len()
    );
    let mean = |k: usize| rows.iter().map(|r| r[k]).sum::<f64>() / rows.len() as f64;
    let (seq, hyb, par, co, asy) = (mean(0), mean(1), mean(2), mean(3), mean(4));
    eprintln!("mean makespan over {} tasks: sequential {seq:.2}, hybrid {hyb:.2}, parallel {par:.2}, coordinated {co:.2}, async {asy:.2}", rows.len());
    assert!(
        co < hyb && co < par && co < seq,
        "coordinated {co:.2} vs hybrid {hyb:.2}, parallel {par:.2}, sequential {seq:.2}"
    );
    assert!(asy < co, "async {asy:.2} vs coordinated {co:.2}");
}

#[test]
fn the_three_safe_point_searches_agree_where_the_predicate_is_monotone() {
    let cell = cell();
    let planner = SimplePlanner::new(&cell);
    let opts = SafePointOptions::default();
    let (mut monotone, mut other) = (0, 0);
    for seed in 0..seeds() / 2 + 6 {
        let Some(seq) = sequence(&cell, 4, seed, Sharing::Nearest) else {
            continue;
        };
        let Ok(rounds) = plan_rounds(&cell, &seq, &planner) else {
            continue;
        };
        for (r, pair) in rounds.rounds.iter().enumerate() {
            let Some(c) = verify::check_round(&cell, r, pair).1 else {
                continue;
            };
            let first = strategy::simultaneous::nearer_first(pair, c.time_s);
            let p =
                strategy::hybrid::SafePointPredicate::new(&cell, &pair[first], &pair[1 - first]);
            let (h, n) = strategy::hybrid::candidates(c.time_s, &opts);
            let safe: Vec<bool> = (0..n).map(|i| p.safe(i as f64 * h)).collect();
            let found: Vec<_> = SafePointSearch::ALL
                .iter()
                .map(|&search| {
                    find_safe_point(&cell, pair, c.time_s, &SafePointOptions { search, ..opts })
                })
                .collect();
            // Every answer is a candidate the predicate accepts.
            for f in found.iter().flatten() {
                if f.first == first {
                    assert!(
                        safe[(f.at_s / h).round() as usize],
                        "seed {seed} round {r}: unsafe answer {f:?}"
                    );
                }
            }
            let is_monotone = safe.windows(2).all(|w| w[0] || !w[1]) && safe.first() == Some(&true);
            if is_monotone {
                monotone += 1;
                let want = safe.iter().rposition(|&x| x).map(|i| i as f64 * h);
                for f in &found {
                    assert_eq!(
                        f.map(|f| (f.first, f.at_s)),
                        want.map(|w| (first, w)),
                        "seed {seed} round {r}"
                    );
                }
            } else {
                other += 1;
            }
        }
    }
    eprintln!("{monotone} monotone safe-point predicates, {other} not");
    assert!(monotone > 0, "no monotone case to compare");
}
