//! Diagnosis under a loaded machine: per benchmark instance (16 seeds of the
//! synthetic cell) the fastest of 7 solves (2 above 12 pieces), then the
//! median and the maximum over the instances.
//!
//! `TP_PIECES=4 TP_BILP=1 cargo run --release -p tma-task-planner --example solve_time_profile`;
//! also `TP_ARMS=k` (default 2), `TP_MAKESPAN=1` (makespan objective),
//! `TP_PRESOLVE_OFF=1` (no HiGHS presolve), `TP_LAZY=1` (lazy subtour cuts),
//! `TP_POSITIONS=1` (the position-indexed formulation).

use tma_task_planner::synthetic::SyntheticCell;
use tma_task_planner::{bilp, rbilp, Formulation, Objective, Options, PlanError, Subtours};

fn main() -> Result<(), PlanError> {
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
        o.solver.subtours = Subtours::Lazy;
    }
    if std::env::var("TP_POSITIONS").is_ok() {
        o.solver.formulation = Formulation::Positions;
    }
    let reps = if n > 12 { 2 } else { 7 };
    let cell = SyntheticCell::with_arms(arms);
    let mut mins = Vec::new();
    for s in 0..16 {
        let pb = cell.generate(n, 1000 + s);
        let mut min = f64::INFINITY;
        for _ in 0..reps {
            let t = std::time::Instant::now();
            if std::env::var("TP_BILP").is_ok() {
                bilp(&pb, &o)?;
            } else {
                rbilp(&pb, &o)?;
            }
            min = min.min(t.elapsed().as_secs_f64() * 1e3);
        }
        mins.push(min);
    }
    mins.sort_by(f64::total_cmp);
    println!(
        "p={n} K={arms}: per-instance min ms: median {:.3}, max {:.3}, all {:?}",
        mins[8],
        mins[15],
        mins.iter()
            .map(|m| (m * 1000.0).round() / 1000.0)
            .collect::<Vec<_>>()
    );
    Ok(())
}
