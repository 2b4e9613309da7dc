//! The async strategy on the sequences its benchmarks use (SimplePlanner
//! trajectories; they collide in rounds).

use tma_global_motion_planner::colliding::colliding_rounds;
use tma_global_motion_planner::strategy::asynchronous::{
    asynchronous, interference_free_s, schedule,
};
use tma_global_motion_planner::{coordinated, CoordinationOptions, Resolution, SimplePlanner};

/// The benchmarks' sequences, which collide in rounds, run without
/// rounds: every conflict is resolved by a delay, the plan is verified,
/// and its makespan lies between the arms' own totals and the
/// coordinated plan's.
#[test]
fn colliding_sequences_are_resolved_by_delays_between_the_limit_and_rounds() {
    let cell = tma_cell::Cell::load(concat!(env!("CARGO_MANIFEST_DIR"), "/../../models"))
        .expect("the committed cell loads");
    let planner = SimplePlanner::new(&cell);
    let opts = CoordinationOptions::default();
    for pieces in [4, 8] {
        let rounds = colliding_rounds(&cell, pieces).expect("a colliding sequence");
        let (paths, conflicts) = schedule(&cell, &rounds, &opts).expect("scheduled");
        assert!(!conflicts.is_empty(), "{pieces}: the rounds collide");
        let limit = interference_free_s(&rounds);
        let plan = asynchronous(&cell, &planner, &rounds, &opts).unwrap();
        assert!(
            plan.resolutions
                .iter()
                .flatten()
                .all(|r| matches!(r, Resolution::Delay { .. })),
            "{pieces}: {:?}",
            plan.resolutions
        );
        let end = paths[0].end_s().max(paths[1].end_s());
        assert!((plan.makespan_s() - end).abs() < 1e-6, "{pieces}: {end}");
        let rounds_s = coordinated(&cell, &planner, &rounds, &opts)
            .unwrap()
            .makespan_s();
        assert!(
            limit - 1e-9 <= plan.makespan_s() && plan.makespan_s() <= rounds_s + 0.1,
            "{pieces}: {limit} <= {} <= {rounds_s}",
            plan.makespan_s()
        );
    }
}
