//! Every trajectory the GMP dispatches for our plans passes the bridges'
//! shared admission (`tma_wire::Admission` with its defaults: 1° inside the
//! URDF ranges, URDF speeds and accelerations between the samples, the start
//! at the arm, `start_utime` on the bridge clock 0.5 s ahead), for seeded
//! tasks × algorithms × strategies through the in-process pipeline: no plan
//! of ours is refused by the real cell.

use std::sync::Arc;
use tma_cell::scenario::Scenario;
use tma_cell::Cell;
use tma_cli::pipeline::{strategy_options, Task};
use tma_global_motion_planner::execution::dispatch::{Dispatch, Dwells};
use tma_global_motion_planner::execution::ExecOptions;
use tma_global_motion_planner::{SafePointSearch, Strategy};
use tma_task_planner::{Algorithm, Objective};
use tma_wire::Admission;

#[test]
fn dispatched_trajectories_are_admitted_by_both_bridges_rules() {
    let dir = concat!(env!("CARGO_MANIFEST_DIR"), "/../../models");
    let cell = Arc::new(Cell::load(dir).unwrap());
    let admission = Admission::iiwa14();
    let lead_s = ExecOptions::default().lead_s;
    let mut checked = 0;
    for seed in 0..6 {
        let scenario = Scenario::random(&cell, 4, seed).unwrap();
        let task = Task::new(cell.clone(), &scenario).unwrap();
        let session = task.session();
        for algorithm in [Algorithm::RBilp, Algorithm::CrBilp] {
            let plan = session
                .plan(algorithm, Objective::Total, seed, true)
                .unwrap();
            for strategy in [
                Strategy::Sequential,
                Strategy::Hybrid,
                Strategy::Parallel,
                Strategy::Coordinated,
            ] {
                let opts = strategy_options(SafePointSearch::Binary);
                let planned = session.execute(&plan, strategy, &opts).unwrap();
                // A controller clock near 0 and a start 0.5 s ahead, as the GMP sends it.
                let now_s = 3.25;
                let d = Dispatch::new(&planned.plan, now_s + lead_s, Dwells::from_cell(&cell), 100);
                for (_, msg) in d.trajectories() {
                    let home = cell.arm(&msg.arm).unwrap().home;
                    let ok = admission.admit(&msg, &msg.arm, &home, (now_s * 1e6) as i64);
                    assert!(
                        ok.is_ok(),
                        "seed {seed} {algorithm:?} {strategy:?} {}: {}",
                        msg.arm,
                        ok.unwrap_err()
                    );
                    assert_eq!(ok.unwrap().start_us, Some(msg.start_utime));
                    checked += 1;
                }
            }
        }
    }
    assert_eq!(checked, 6 * 2 * 4 * 2);
}
