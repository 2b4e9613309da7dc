//! The GMP as CR-BILP's collision oracle, in process: the task planner's
//! loop, on problems whose times come from the planner's own trajectories,
//! ends on what the GMP's verification says. (Moved from the GMP crate with
//! the oracle: the GMP links no task planner.)

use super::*;
use tma_global_motion_planner::scenario::{sequence, Sharing};
use tma_global_motion_planner::{verify_sequence, SimplePlanner};
use tma_task_planner::{crbilp, rbilp, Options};

fn cell() -> Cell {
    match Cell::load(concat!(env!("CARGO_MANIFEST_DIR"), "/../../models")) {
        Ok(c) => c,
        Err(e) => panic!("committed cell does not load: {e}"),
    }
}

#[test]
fn crbilp_stops_on_the_gmp_verdict_and_every_verdict_matches_an_independent_verification() {
    let cell = cell();
    let planner = SimplePlanner::new(&cell);
    let mut found_free_after_collision = 0;
    let mut tasks = 0;
    for seed in 0..8u64 {
        let Some(seq) = sequence(&cell, 4, seed, Sharing::Nearest) else {
            continue;
        };
        let pieces: Vec<PieceTask> = seq.per_arm.iter().flatten().copied().collect();
        let pb = problem(&cell, &planner, &pieces);
        let first = match rbilp(&pb, &Options::default()) {
            Ok(p) => p,
            Err(e) => panic!("seed {seed}: R-BILP fails: {e}"),
        };
        let mut oracle = SequenceOracle::new(&cell, &planner, &pieces);
        let plan = match crbilp(&pb, &Options::default(), &mut oracle) {
            Ok(p) => p,
            Err(e) => panic!("seed {seed}: CR-BILP fails: {e}"),
        };
        tasks += 1;
        assert_eq!(
            oracle.verdicts.len(),
            plan.iterations,
            "seed {seed}: one verdict per iteration"
        );
        let collisions = oracle
            .verdicts
            .iter()
            .filter(|v| !v.conflicts.is_empty())
            .count();
        let conflicts: usize = oracle.verdicts.iter().map(|v| v.conflicts.len()).sum();
        assert_eq!(plan.collisions.len(), conflicts, "seed {seed}");
        // Independent verification of what CR-BILP returned.
        let task = task_sequence(
            &cell,
            &plan.sequence,
            &pieces.iter().map(|p| (p.id, *p)).collect(),
        )
        .unwrap_or_else(|e| panic!("{e}"));
        let verdict = verify_sequence(&cell, &task, &planner).unwrap_or_else(|e| panic!("{e}"));
        match plan.collision_free {
            Some(true) => {
                assert!(
                    verdict.is_free(),
                    "seed {seed}: CR-BILP's sequence collides: {verdict:?}"
                );
                assert!(oracle
                    .verdicts
                    .last()
                    .is_some_and(|v| v.conflicts.is_empty()));
                assert_eq!(collisions + 1, plan.iterations);
                if plan.iterations > 1 {
                    found_free_after_collision += 1;
                    assert_ne!(
                        plan.sequence.orders, first.sequence.orders,
                        "a cut must have changed the sequence"
                    );
                }
            }
            _ => {
                assert_eq!(
                    collisions, plan.iterations,
                    "seed {seed}: flagged colliding, so every verdict collided"
                );
                assert_eq!(
                    plan.sequence.orders, first.sequence.orders,
                    "seed {seed}: falls back to the R-BILP sequence"
                );
                assert!(!verdict.is_free());
            }
        }
    }
    assert!(tasks >= 6, "only {tasks} tasks");
    eprintln!("{found_free_after_collision}/{tasks} tasks: CR-BILP found a collision-free sequence after a colliding R-BILP one");
}

#[test]
fn under_the_sequential_strategy_crbilp_keeps_rbilps_sequence_where_it_collides_simultaneously() {
    let cell = cell();
    let planner = SimplePlanner::new(&cell);
    let mut colliding = 0;
    for seed in 0..8u64 {
        let Some(seq) = sequence(&cell, 4, seed, Sharing::Nearest) else {
            continue;
        };
        let pieces: Vec<PieceTask> = seq.per_arm.iter().flatten().copied().collect();
        let pb = problem(&cell, &planner, &pieces);
        let first = rbilp(&pb, &Options::default()).unwrap_or_else(|e| panic!("{e}"));
        let simultaneous = SequenceOracle::new(&cell, &planner, &pieces)
            .verdict(&first.sequence)
            .unwrap_or_else(|e| panic!("seed {seed}: {e}"));
        if simultaneous.is_free() {
            continue;
        }
        colliding += 1;
        let mut oracle = SequenceOracle::new(&cell, &planner, &pieces)
            .under(Strategy::Sequential, StrategyOptions::default());
        let plan = crbilp(&pb, &Options::default(), &mut oracle).unwrap_or_else(|e| panic!("{e}"));
        assert_eq!(
            (plan.iterations, plan.collision_free),
            (1, Some(true)),
            "seed {seed}: the sequential check accepts the first candidate"
        );
        assert_eq!(plan.sequence.orders, first.sequence.orders, "seed {seed}");
        // The hybrid strategy checks simultaneous execution again.
        let hybrid = SequenceOracle::new(&cell, &planner, &pieces)
            .under(Strategy::Hybrid, StrategyOptions::default());
        let verdict = hybrid
            .verdict(&first.sequence)
            .unwrap_or_else(|e| panic!("{e}"));
        assert_eq!(
            verdict.conflicts.len(),
            simultaneous.conflicts.len(),
            "seed {seed}"
        );
    }
    assert!(colliding >= 1, "no seed's R-BILP sequence collides");
}
