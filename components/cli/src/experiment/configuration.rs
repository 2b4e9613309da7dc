//! One configuration of the experiment: every algorithm variant on one
//! seeded scenario, its sequence checked for collisions, and every strategy
//! executed on it. Identical sequences (BSEQ is usually R-BILP's) share their
//! strategy plans. With MuJoCo ([`Physics`]), every distinct plan is also run
//! in the physics.

use crate::experiment::mujoco::{MujocoRun, Physics};
use crate::pipeline::report::serde_name;
use crate::pipeline::{strategy_options, Session, Task};
use std::collections::HashMap;
use std::path::Path;
use std::sync::Arc;
use tma_cell::scenario::Scenario;
use tma_cell::Cell;
use tma_global_motion_planner::{Planned, SafePointSearch, Strategy};
use tma_task_planner::enumerate::random_sequences;
use tma_task_planner::{Algorithm, BalanceRule, Objective, Sequence, Space};

/// Random sequences per configuration for the Section 4.2 comparison.
pub const RANDOM_SEQUENCES: usize = 500;

/// The algorithm variants run on every configuration: (label, algorithm, objective).
pub const VARIANTS: [(&str, Algorithm, Objective); 8] = [
    ("bilp", Algorithm::Bilp, Objective::Total),
    ("r-bilp", Algorithm::RBilp, Objective::Total),
    ("cr-bilp", Algorithm::CrBilp, Objective::Total),
    ("bseq", Algorithm::Bseq, Objective::Total),
    ("wseq", Algorithm::Wseq, Objective::Total),
    ("rseq", Algorithm::Rseq, Objective::Total),
    ("r-bilp/makespan", Algorithm::RBilp, Objective::Makespan),
    ("cr-bilp/makespan", Algorithm::CrBilp, Objective::Makespan),
];

/// One strategy's execution of a variant's sequence.
#[derive(Clone, Debug, PartialEq)]
pub struct Execution {
    /// The strategy.
    pub strategy: Strategy,
    /// When the last arm finishes, s (NaN on error).
    pub makespan_s: f64,
    /// Rounds predicted to collide.
    pub predicted: usize,
    /// The GMP's time, ms.
    pub gmp_ms: f64,
    /// Why it could not be planned.
    pub error: Option<String>,
    /// The plan run in MuJoCo (with `--mujoco` and a plan).
    pub mujoco: Option<MujocoRun>,
}

/// One variant on one configuration.
#[derive(Clone, Debug, PartialEq)]
pub struct VariantRun {
    /// Index into [`VARIANTS`].
    pub variant: usize,
    /// False for an invalid BILP sequence (no executions then).
    pub valid: bool,
    /// Estimated total, s.
    pub estimated_total_s: f64,
    /// Estimated round-synchronised makespan, s.
    pub makespan_s: f64,
    /// Rounds (the paper's processes).
    pub rounds: usize,
    /// Task planner iterations.
    pub iterations: usize,
    /// The GMP's verdict on the sequence.
    pub collision_free: Option<bool>,
    /// Sequence calculation, ms.
    pub sequence_ms: f64,
    /// Collision check, ms.
    pub collision_check_ms: f64,
    /// Per strategy of the experiment.
    pub executions: Vec<Execution>,
    /// Why the planner failed (the row is then empty).
    pub error: Option<String>,
}

/// One configuration's results.
#[derive(Clone, Debug, PartialEq)]
pub struct ConfigResult {
    /// Configuration number.
    pub config: usize,
    /// Its scenario seed.
    pub seed: u64,
    /// The motion planners' estimates, ms.
    pub estimate_ms: f64,
    /// Mean estimated total of [`RANDOM_SEQUENCES`] random feasible sequences, s.
    pub random_mean_s: f64,
    /// Per variant, in [`VARIANTS`] order.
    pub runs: Vec<VariantRun>,
    /// Wall time of every plan simulated in MuJoCo (shared plans once), s.
    pub mujoco_wall_s: Vec<f64>,
    /// Why the configuration could not be set up.
    pub error: Option<String>,
}

type Key = (Vec<Vec<usize>>, &'static str);

/// The row of one strategy's plan (or why there is none), run in `physics` if given.
pub fn execution(
    strategy: Strategy,
    planned: anyhow::Result<Planned>,
    physics: Option<Physics>,
) -> Execution {
    match planned {
        Ok(p) => Execution {
            strategy,
            makespan_s: p.plan.makespan_s(),
            predicted: p.plan.predicted.iter().filter(|c| c.is_some()).count(),
            gmp_ms: p.rounds_ms + p.strategy_ms,
            error: None,
            mujoco: physics.map(|m| m.execute(&p.plan)),
        },
        Err(e) => Execution {
            strategy,
            makespan_s: f64::NAN,
            predicted: 0,
            gmp_ms: 0.0,
            error: Some(format!("{e:#}")),
            mujoco: None,
        },
    }
}

fn execute_all(
    session: &Session,
    plan: &tma_task_planner::Plan,
    strategies: &[Strategy],
    safe_point: SafePointSearch,
    physics: Option<Physics>,
    done: &mut HashMap<Key, Execution>,
) -> Vec<Execution> {
    let opts = strategy_options(safe_point);
    strategies
        .iter()
        .map(|&strategy| {
            let key = (plan.sequence.orders.clone(), strategy.name());
            if let Some(e) = done.get(&key) {
                return e.clone();
            }
            let e = execution(strategy, session.execute(plan, strategy, &opts), physics);
            done.insert(key, e.clone());
            e
        })
        .collect()
}

/// Mean estimated total of `n` random feasible sequences of the task.
fn random_mean(task: &Task, n: usize, seed: u64) -> anyhow::Result<f64> {
    let space = Space::new(&task.problem, true, BalanceRule::Auto)?;
    let draws = random_sequences(&space, n, seed, u64::MAX)?;
    let total: f64 = draws
        .into_iter()
        .map(|o| Sequence::from_orders(&task.problem, o).estimated_total_s)
        .sum();
    Ok(total / n as f64)
}

/// Runs every variant and strategy on configuration `config` (scenario seed
/// `seed`); with `mujoco` (the models folder) every distinct plan also in MuJoCo.
pub fn run_config(
    cell: &Arc<Cell>,
    config: usize,
    seed: u64,
    pieces: usize,
    strategies: &[Strategy],
    safe_point: SafePointSearch,
    mujoco: Option<&Path>,
) -> ConfigResult {
    let mut out = ConfigResult {
        config,
        seed,
        estimate_ms: f64::NAN,
        random_mean_s: f64::NAN,
        runs: Vec::new(),
        mujoco_wall_s: Vec::new(),
        error: None,
    };
    let setup = Scenario::random(cell, pieces, seed)
        .map_err(anyhow::Error::from)
        .and_then(|s| Ok((Task::new(cell.clone(), &s)?, s)));
    let (task, scenario) = match setup {
        Ok(t) => t,
        Err(e) => {
            out.error = Some(format!("{e:#}"));
            return out;
        }
    };
    out.estimate_ms = task.estimate_ms;
    out.random_mean_s = random_mean(&task, RANDOM_SEQUENCES, seed).unwrap_or(f64::NAN);
    let session = task.session();
    let physics = mujoco.map(|models| Physics {
        models,
        scenario: &scenario,
    });
    let mut done = HashMap::new();
    for (v, (_, algorithm, objective)) in VARIANTS.iter().enumerate() {
        let mut run = VariantRun {
            variant: v,
            valid: false,
            estimated_total_s: f64::NAN,
            makespan_s: f64::NAN,
            rounds: 0,
            iterations: 0,
            collision_free: None,
            sequence_ms: f64::NAN,
            collision_check_ms: f64::NAN,
            executions: Vec::new(),
            error: None,
        };
        match session.plan(*algorithm, *objective, seed, true) {
            Ok(plan) => {
                run.valid = plan.valid;
                run.estimated_total_s = plan.sequence.estimated_total_s;
                run.makespan_s = plan.sequence.makespan_s;
                run.rounds = plan.sequence.rounds.len();
                run.iterations = plan.iterations;
                run.collision_free = plan.collision_free;
                run.sequence_ms = plan.timings.sequence_ms;
                run.collision_check_ms = plan.timings.collision_check_ms;
                if plan.valid {
                    run.executions =
                        execute_all(&session, &plan, strategies, safe_point, physics, &mut done);
                }
            }
            Err(e) => run.error = Some(format!("{e:#}")),
        }
        out.runs.push(run);
    }
    out.mujoco_wall_s = done
        .values()
        .filter_map(|e| e.mujoco.as_ref().map(|m| m.wall_s))
        .collect();
    out
}

/// The CSV header of [`csv_rows`].
pub const CSV_HEADER: &str = "config,seed,algorithm,objective,strategy,valid,rounds,estimated_total_s,estimated_makespan_s,iterations,collision_free,sequence_ms,collision_check_ms,executed_makespan_s,predicted_collisions,gmp_ms,error,executed_s,arm_arm_contacts,pieces_placed,pieces_total,execution_error";

fn field(x: f64) -> String {
    if x.is_finite() {
        format!("{x:.6}")
    } else {
        String::new()
    }
}

/// One CSV line per variant × strategy (one with an empty strategy when
/// nothing was executed).
pub fn csv_rows(c: &ConfigResult) -> Vec<String> {
    let quote = |s: &str| format!("\"{}\"", s.replace('"', "\"\""));
    if let Some(e) = &c.error {
        return vec![format!(
            "{},{},,,,,,,,,,,,,,,{},,,,,",
            c.config,
            c.seed,
            quote(e)
        )];
    }
    let mut rows = Vec::new();
    for r in &c.runs {
        let (_, algorithm, objective) = VARIANTS[r.variant];
        let head = format!(
            "{},{},{},{}",
            c.config,
            c.seed,
            serde_name(&algorithm),
            serde_name(&objective)
        );
        let common = format!(
            "{},{},{},{},{},{},{},{}",
            r.valid,
            r.rounds,
            field(r.estimated_total_s),
            field(r.makespan_s),
            r.iterations,
            r.collision_free.map_or(String::new(), |b| b.to_string()),
            field(r.sequence_ms),
            field(r.collision_check_ms)
        );
        if r.executions.is_empty() {
            let err = r.error.as_deref().map_or(String::new(), quote);
            rows.push(format!("{head},,{common},,,,{err},,,,,"));
        }
        for e in &r.executions {
            let mujoco = e.mujoco.as_ref().map_or(",,,,".to_string(), |m| {
                format!(
                    "{},{},{},{},{}",
                    field(m.executed_s),
                    m.arm_arm_contacts,
                    m.pieces_placed,
                    m.pieces_total,
                    m.error.as_deref().map_or(String::new(), quote)
                )
            });
            rows.push(format!(
                "{head},{},{common},{},{},{},{},{mujoco}",
                e.strategy.name(),
                field(e.makespan_s),
                e.predicted,
                field(e.gmp_ms),
                e.error.as_deref().map_or(String::new(), quote)
            ));
        }
    }
    rows
}
