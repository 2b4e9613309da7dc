//! Diagnosis: HiGHS's own log of one benchmark instance (seed 1000 of the
//! synthetic cell), and the optimum and wall time of its solve.
//!
//! `cargo run --release -p tma-task-planner --example highs_log`, with
//! `TP_PIECES=n` (default 4), `TP_MAKESPAN=1` for the makespan objective and
//! `TP_BILP=1` for BILP instead of R-BILP.

use tma_task_planner::synthetic::SyntheticCell;
use tma_task_planner::{bilp, rbilp, Objective, Options};

fn main() {
    let n: usize = std::env::var("TP_PIECES")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(4);
    let pb = SyntheticCell::default().generate(n, 1000);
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
