//! `experiment_mujoco_plan`: one 4-piece execution plan run in MuJoCo in
//! process, as `tma experiment --mujoco` runs every plan ([`Physics::execute`]:
//! a fresh cell built from the scenario, the GMP's dispatch, every physics
//! step, the bridge's messages decoded, the monitor and the cell judge); and
//! `experiment_mujoco_plan_reference`, the same plan with the physics of
//! before issue #15's speed-up ([`PhysicsOptions::reference`]: 2 ms steps,
//! servo damping explicit, no collision culling), to measure the two side by
//! side (`tma bench 'experiment_mujoco_plan*'`).
//!
//! The plan is R-BILP's hybrid plan of the random 4-piece task of seed 0 (both
//! arms move at once for most of it), planned once at set-up. One repetition
//! is one whole plan, so the median is wall µs per plan; the factor of real
//! time is the plan's simulated seconds over its wall seconds,
//! [`realtime_factor`]`(simulated_s, median_us)`. The simulated seconds are in
//! each benchmark's `what`, and every run prints its own factor on stderr.

use crate::experiment::mujoco::Physics;
use crate::pipeline::{strategy_options, Task};
use std::path::{Path, PathBuf};
use std::sync::Arc;
use tma_bench::Bench;
use tma_cell::scenario::{Scenario, DEFAULT_PIECES};
use tma_cell::Cell;
use tma_global_motion_planner::{ExecutionPlan, SafePointSearch, Strategy};
use tma_sim_bridge::bridge::PhysicsOptions;
use tma_task_planner::{Algorithm, Objective};

const PLAN: (&str, &str) = (
    "experiment_mujoco_plan",
    "one 4-piece plan (seed 0, R-BILP, hybrid) run in MuJoCo in process as `tma experiment --mujoco` runs it; per run; factor of real time = simulated s / wall s",
);
const REFERENCE: (&str, &str) = (
    "experiment_mujoco_plan_reference",
    "experiment_mujoco_plan with the physics before issue #15 (2 ms, explicit servo damping, no culling); factor of real time = simulated s / wall s",
);
/// The configuration's seed.
const SEED: u64 = 0;

fn models() -> PathBuf {
    PathBuf::from(concat!(env!("CARGO_MANIFEST_DIR"), "/../../models"))
}

/// Simulated seconds per wall second of a run that simulated `simulated_s`
/// in `wall_us` µs of wall time.
pub fn realtime_factor(simulated_s: f64, wall_us: f64) -> f64 {
    simulated_s * 1e6 / wall_us
}

/// The benchmark's plan and scenario.
fn plan(models: &Path) -> Result<(ExecutionPlan, Scenario), String> {
    let cell = Arc::new(Cell::load(models).map_err(|e| format!("cell: {e}"))?);
    let scenario =
        Scenario::random(&cell, DEFAULT_PIECES, SEED).map_err(|e| format!("scenario: {e}"))?;
    let task = Task::new(cell, &scenario).map_err(|e| format!("task: {e:#}"))?;
    let session = task.session();
    let plan = session
        .plan(Algorithm::RBilp, Objective::Total, SEED, false)
        .map_err(|e| format!("plan: {e:#}"))?;
    let planned = session
        .execute(
            &plan,
            Strategy::Hybrid,
            &strategy_options(SafePointSearch::Binary),
        )
        .map_err(|e| format!("hybrid: {e:#}"))?;
    Ok((planned.plan, scenario))
}

/// The benchmark `(name, what)` running the plan with `options`; its set-up
/// runs it once, so a plan that does not run is a failed benchmark.
fn bench(
    (name, what): (&'static str, &'static str),
    planned: &Result<(ExecutionPlan, Scenario), String>,
    options: PhysicsOptions,
) -> Bench {
    let (plan, scenario) = match planned {
        Ok(p) => p.clone(),
        Err(e) => return Bench::failed(name, what, e),
    };
    let models = models();
    let physics = Physics {
        models: &models,
        scenario: &scenario,
    };
    let once = physics.execute_with(&plan, &options);
    if let Some(e) = once.error {
        return Bench::failed(name, what, format!("the plan does not run in MuJoCo: {e}"));
    }
    // Once per process: the text names this plan's simulated length.
    let what: &'static str = Box::leak(
        format!("{what}: {:.3} s simulated / median s", once.simulated_s).into_boxed_str(),
    );
    Bench::new(name, what, move || {
        let physics = Physics {
            models: &models,
            scenario: &scenario,
        };
        let run = physics.execute_with(&plan, &options);
        eprintln!(
            "{name}: {:.3} s simulated in {:.3} s wall: {:.1}× real time{}",
            run.simulated_s,
            run.wall_s,
            realtime_factor(run.simulated_s, run.wall_s * 1e6),
            run.error
                .map_or(String::new(), |e| format!(" (error: {e})"))
        );
    })
}

/// This file's benchmarks.
pub fn benches() -> Vec<Bench> {
    let planned = plan(&models());
    vec![
        bench(PLAN, &planned, PhysicsOptions::default()),
        bench(REFERENCE, &planned, PhysicsOptions::reference()),
    ]
}
