//! CR-BILP at scale on this cell's tasks (random 10-piece tasks, seeds 0–7;
//! `models/scenarios/pieces-20.json`), two benchmarks per size; one
//! repetition runs every task of the size once (the sum is timed):
//!
//! * `crbilp_cell_N`: the task planner's time alone. The first repetition
//!   (the runner's warm-up) runs each task's CR-BILP loop with the GMP's
//!   in-process verification on the motion planners and records every
//!   verdict; the timed ones replay them, so they measure the MILP solves,
//!   the conflict cuts and the repair searches (a verdict lookup is a hash
//!   of the sequence).
//! * `crbilp_cell_N_checked`: the whole loop from cold (estimates, a new
//!   motion cache, every candidate planned and checked by the GMP): what a
//!   cell waits for.

use crate::pipeline::oracle::SequenceOracle;
use crate::pipeline::Task;
use std::collections::HashMap;
use std::path::Path;
use std::sync::Arc;
use tma_bench::Bench;
use tma_cell::scenario::Scenario;
use tma_cell::Cell;
use tma_task_planner::{crbilp, CollisionOracle, CollisionVerdict, Options, Problem, Sequence};

const TEN: [(&str, &str); 2] = [
    (
        "crbilp_cell_10",
        "CR-BILP, random 10-piece tasks of this cell (seeds 0-7, all 8 per repetition): task-planner time, the GMP's verdicts replayed",
    ),
    (
        "crbilp_cell_10_checked",
        "the same 8 loops from cold with the GMP's checks on the motion planners (estimates included)",
    ),
];
const TWENTY: [(&str, &str); 2] = [
    (
        "crbilp_cell_20",
        "CR-BILP, models/scenarios/pieces-20.json: task-planner time, the GMP's verdicts replayed",
    ),
    (
        "crbilp_cell_20_checked",
        "the same loop from cold with the GMP's checks on the motion planners (estimates included)",
    ),
];

/// The verdicts of one task's CR-BILP loop, by sequence (piece ids per arm).
type Verdicts = HashMap<Vec<Vec<u32>>, CollisionVerdict>;

fn ids(seq: &Sequence) -> Vec<Vec<u32>> {
    seq.arms.iter().map(|a| a.pieces.clone()).collect()
}

/// An oracle that records the real one's verdicts.
struct Recording<'a, 'o> {
    real: &'a mut SequenceOracle<'o>,
    seen: Verdicts,
}

impl CollisionOracle for Recording<'_, '_> {
    fn check(&mut self, seq: &Sequence) -> CollisionVerdict {
        let v = self.real.check(seq);
        self.seen.insert(ids(seq), v.clone());
        v
    }
}

/// One task: its problem and the recorded verdicts of its loop.
struct Recorded {
    problem: Problem,
    verdicts: Verdicts,
}

/// Runs CR-BILP on `scenario` with the GMP's in-process check, cold.
fn checked_run(cell: &Arc<Cell>, scenario: &Scenario) -> Result<Recorded, String> {
    let task = Task::new(cell.clone(), scenario).map_err(|e| format!("{e:#}"))?;
    let mut real = SequenceOracle::new(&task.cell, &task.planner, &task.pieces);
    let mut rec = Recording {
        real: &mut real,
        seen: HashMap::new(),
    };
    crbilp(&task.problem, &Options::default(), &mut rec).map_err(|e| e.to_string())?;
    Ok(Recorded {
        verdicts: rec.seen,
        problem: task.problem.clone(),
    })
}

/// CR-BILP with the recorded verdicts; an unrecorded sequence is a bug.
fn replay(r: &Recorded) {
    let mut oracle = |s: &Sequence| {
        r.verdicts
            .get(&ids(s))
            .cloned()
            .unwrap_or_else(|| CollisionVerdict::Unavailable {
                reason: "a sequence the recorded loop did not check".into(),
            })
    };
    if let Err(e) = std::hint::black_box(crbilp(&r.problem, &Options::default(), &mut oracle)) {
        panic!("the replayed CR-BILP loop failed: {e}");
    }
}

/// The pair of benchmarks of one size. The replay's recording runs on the
/// first repetition (the runner's warm-up), so listing benchmarks stays cheap.
fn pair(
    cell: &Arc<Cell>,
    names: [(&'static str, &'static str); 2],
    tasks: Result<Vec<Scenario>, String>,
) -> Vec<Bench> {
    let (c, c2) = (cell.clone(), cell.clone());
    let mut recorded: Option<Vec<Recorded>> = None;
    vec![
        Bench::from_setup(
            names[0].0,
            names[0].1,
            tasks.clone().map(|ts| {
                move || {
                    let rs = recorded.get_or_insert_with(|| {
                        ts.iter()
                            .map(|s| checked_run(&c, s))
                            .collect::<Result<Vec<_>, _>>()
                            .unwrap_or_else(|e| panic!("recording the CR-BILP loops: {e}"))
                    });
                    rs.iter().for_each(replay);
                }
            }),
        ),
        Bench::from_setup(
            names[1].0,
            names[1].1,
            tasks.map(|ts| {
                move || {
                    for s in &ts {
                        if let Err(e) = checked_run(&c2, s) {
                            panic!("the checked CR-BILP loop failed: {e}");
                        }
                    }
                }
            }),
        ),
    ]
}

/// CR-BILP's benchmarks on this cell.
pub fn benches(cell: &Arc<Cell>, models: &Path) -> Vec<Bench> {
    let ten = (0..8)
        .map(|seed| Scenario::random(cell, 10, seed).map_err(|e| e.to_string()))
        .collect::<Result<Vec<_>, _>>();
    let twenty = Scenario::load(&models.join("scenarios/pieces-20.json"))
        .map(|s| vec![s])
        .map_err(|e| e.to_string());
    let mut out = pair(cell, TEN, ten);
    out.extend(pair(cell, TWENTY, twenty));
    out
}

/// The names and descriptions, for a cell that did not load.
pub fn names() -> impl Iterator<Item = (&'static str, &'static str)> {
    TEN.into_iter().chain(TWENTY)
}
