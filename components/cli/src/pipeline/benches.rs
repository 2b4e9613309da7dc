//! Benchmarks of the whole planning chain in process, on tasks with many
//! pieces: both arms' estimates, the task planner, the GMP's strategy on the
//! real motion planners. Every run starts cold (new planners, empty caches),
//! as a new task on the cell does.

use crate::pipeline::Task;
use std::path::Path;
use std::sync::Arc;
use tma_bench::Bench;
use tma_cell::scenario::Scenario;
use tma_cell::Cell;
use tma_global_motion_planner::{SafePointSearch, Strategy};
use tma_task_planner::{Algorithm, Objective};

const PLAN_8: (&str, &str) = (
    "plan_8_pieces",
    "a random 8-piece task (seed 0): both arms' estimates, R-BILP, the coordinated strategy on the motion planners, in process, cold",
);
const PLAN_20: (&str, &str) = (
    "plan_20_pieces",
    "models/scenarios/pieces-20.json (5 × 4 picks): estimates, R-BILP, the coordinated strategy, in process, cold",
);
const ESTIMATES_20: (&str, &str) = (
    "estimates_20_pieces",
    "models/scenarios/pieces-20.json: both arms' estimates (the task planner's cost matrices) alone, cold",
);

fn models() -> &'static Path {
    Path::new(concat!(env!("CARGO_MANIFEST_DIR"), "/../../models"))
}

/// Estimates, R-BILP and the coordinated strategy of `scenario`; panics on
/// failure (set-up checks every task once with [`plan_check`], so it does not).
fn plan_once(cell: &Arc<Cell>, scenario: &Scenario) {
    if let Err(e) = plan_check(cell, scenario) {
        panic!("the benchmark's plan failed: {e}");
    }
}

/// The chain's benchmarks.
pub fn benches() -> Vec<Bench> {
    let cell = match Cell::load(models()) {
        Ok(c) => Arc::new(c),
        Err(e) => {
            return [PLAN_8, PLAN_20, ESTIMATES_20]
                .into_iter()
                .chain(crate::pipeline::crbilp_benches::names())
                .map(|(n, w)| Bench::failed(n, w, &e))
                .collect()
        }
    };
    let crbilp = crate::pipeline::crbilp_benches::benches(&cell, models());
    let eight = Scenario::random(&cell, 8, 0).map_err(|e| e.to_string());
    let twenty =
        Scenario::load(&models().join("scenarios/pieces-20.json")).map_err(|e| e.to_string());
    // Checked once here, so a set-up problem is a failed benchmark, not a panic.
    let checked = |s: Result<Scenario, String>| {
        s.and_then(|s| {
            plan_check(&cell, &s)?;
            Ok(s)
        })
    };
    let (eight, twenty) = (checked(eight), checked(twenty));
    let (c8, c20, ce) = (cell.clone(), cell.clone(), cell);
    let mut out = vec![
        Bench::from_setup(
            PLAN_8.0,
            PLAN_8.1,
            eight.map(|s| move || plan_once(&c8, &s)),
        ),
        Bench::from_setup(
            PLAN_20.0,
            PLAN_20.1,
            twenty.clone().map(|s| move || plan_once(&c20, &s)),
        ),
        Bench::from_setup(
            ESTIMATES_20.0,
            ESTIMATES_20.1,
            twenty.map(|s| {
                move || {
                    std::hint::black_box(Task::new(ce.clone(), &s).ok());
                }
            }),
        ),
    ];
    out.extend(crbilp);
    out
}

/// Estimates, R-BILP and the coordinated strategy of `s`, or why not.
fn plan_check(cell: &Arc<Cell>, s: &Scenario) -> Result<(), String> {
    let task = Task::new(cell.clone(), s).map_err(|e| format!("{e:#}"))?;
    let session = task.session();
    let plan = session
        .plan(Algorithm::RBilp, Objective::Total, 0, false)
        .map_err(|e| format!("{e:#}"))?;
    let opts = crate::pipeline::strategy_options(SafePointSearch::Binary);
    let planned = session
        .execute(&plan, Strategy::Coordinated, &opts)
        .map_err(|e| format!("{e:#}"))?;
    std::hint::black_box(planned);
    Ok(())
}
