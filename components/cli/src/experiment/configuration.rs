//! One configuration of the experiment: every algorithm variant on one
//! seeded scenario, its sequence checked for collisions, and every strategy
//! executed on it. Identical sequences (BSEQ is usually R-BILP's) share their
//! strategy plans. With MuJoCo ([`Physics`]), every distinct plan is also run
//! in the physics.
//!
//! A task with more feasible sequences than the task planner's enumeration
//! limit ([`DEFAULT_LIMIT`], counted in closed form by
//! [`crate::experiment::space::sequence_count`])
//! skips the enumerated baselines BSEQ and WSEQ (their rows say
//! [`SKIPPED`]) and samples RSEQ and RSEQ×500 uniformly without enumerating
//! ([`crate::experiment::space::sample_sequences`]); up to the limit everything is as the task planner
//! does it, so 4-piece results never change.

use crate::experiment::mujoco::{MujocoRun, Physics};
use crate::experiment::safe_point_study::{study, SafePointSample};
use crate::experiment::space::{sample_sequences, sequence_count, Definition, SPACES};
use crate::pipeline::report::serde_name;
use crate::pipeline::{strategy_options, Ask, Session, Task};
use std::collections::HashMap;
use std::path::Path;
use std::sync::Arc;
use tma_cell::scenario::Scenario;
use tma_cell::Cell;
use tma_global_motion_planner::{Planned, SafePointSearch, Strategy};
use tma_task_planner::enumerate::{random_sequences, DEFAULT_LIMIT};
use tma_task_planner::{
    Algorithm, BalanceRule, Metric, Objective, Options, Plan, Problem, Sequence, Space, Timings,
};

/// How the error of a skipped variant starts (BSEQ, WSEQ beyond the enumeration limit).
pub const SKIPPED: &str = "skipped:";

/// Whether a variant's row was skipped rather than failed.
pub fn is_skipped(r: &VariantRun) -> bool {
    r.error.as_deref().is_some_and(|e| e.starts_with(SKIPPED))
}

/// Random sequences per configuration for the Section 4.2 comparison.
pub const RANDOM_SEQUENCES: usize = 500;

/// The algorithm variants run on every configuration: (label, algorithm,
/// objective, capped). A capped variant plans in the capped space
/// ([`BalanceRule::Auto`], ⌈p/K⌉ pieces per arm) whatever the experiment's
/// balance; it is left out when the experiment's space is that one.
pub const VARIANTS: [(&str, Algorithm, Objective, bool); 12] = [
    ("bilp", Algorithm::Bilp, Objective::Total, false),
    ("r-bilp", Algorithm::RBilp, Objective::Total, false),
    ("cr-bilp", Algorithm::CrBilp, Objective::Total, false),
    ("bseq", Algorithm::Bseq, Objective::Total, false),
    ("wseq", Algorithm::Wseq, Objective::Total, false),
    ("rseq", Algorithm::Rseq, Objective::Total, false),
    (
        "r-bilp/makespan",
        Algorithm::RBilp,
        Objective::Makespan,
        false,
    ),
    (
        "cr-bilp/makespan",
        Algorithm::CrBilp,
        Objective::Makespan,
        false,
    ),
    ("r-bilp/async", Algorithm::RBilp, Objective::Async, false),
    ("cr-bilp/async", Algorithm::CrBilp, Objective::Async, false),
    ("r-bilp/capped", Algorithm::RBilp, Objective::Total, true),
    ("cr-bilp/capped", Algorithm::CrBilp, Objective::Total, true),
];

/// How the error of a capped variant starts when the experiment's space is the capped one.
pub const SAME_SPACE: &str = "same space:";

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
    /// The sequence, when the task planner planned it for this strategy
    /// (CR-BILP under the sequential strategy); `None`: the variant's.
    pub own: Option<Sequenced>,
}

/// What the task planner did for one execution's sequence.
#[derive(Clone, Debug, PartialEq)]
pub struct Sequenced {
    /// Estimated total, s.
    pub estimated_total_s: f64,
    /// Estimated round-synchronised makespan, s.
    pub makespan_s: f64,
    /// Rounds.
    pub rounds: usize,
    /// Task planner iterations.
    pub iterations: usize,
    /// The GMP's verdict under the strategy.
    pub collision_free: Option<bool>,
    /// Sequence calculation, ms.
    pub sequence_ms: f64,
    /// Collision check, ms.
    pub collision_check_ms: f64,
}

impl Sequenced {
    fn of(plan: &Plan) -> Self {
        Self {
            estimated_total_s: plan.sequence.estimated_total_s,
            makespan_s: plan.sequence.makespan_s,
            rounds: plan.sequence.rounds.len(),
            iterations: plan.iterations,
            collision_free: plan.collision_free,
            sequence_ms: plan.timings.sequence_ms,
            collision_check_ms: plan.timings.collision_check_ms,
        }
    }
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
    /// CR-BILP: conflict cuts added.
    pub conflict_cuts: usize,
    /// CR-BILP: the cuts proved that no collision-free sequence exists.
    pub exhausted: bool,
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
    /// Feasible sequences of the experiment's space.
    pub feasible: f64,
    /// Feasible sequences per [`SPACES`] definition.
    pub feasible_by_definition: Vec<f64>,
    /// Mean estimated total of [`RANDOM_SEQUENCES`] random feasible sequences, s.
    pub random_mean_s: f64,
    /// The interference-free asynchronous limit, s: the least, over the
    /// feasible sequences of the experiment's space, of the longest arm's
    /// estimated total (the task planner's async optimum, reach respected).
    pub async_bound_s: f64,
    /// Per variant, in [`VARIANTS`] order.
    pub runs: Vec<VariantRun>,
    /// Wall time of every plan simulated in MuJoCo (shared plans once), s.
    pub mujoco_wall_s: Vec<f64>,
    /// With the hybrid strategy: the three safe-point searches on every
    /// round of every distinct sequence that needs a safe point.
    pub safe_points: Vec<SafePointSample>,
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
            own: None,
        },
        Err(e) => Execution {
            strategy,
            makespan_s: f64::NAN,
            predicted: 0,
            gmp_ms: 0.0,
            error: Some(format!("{e:#}")),
            mujoco: None,
            own: None,
        },
    }
}

/// Every strategy's execution of `plan` (`ask` made it). CR-BILP verifies
/// its candidates under the strategy that executes them, so under the
/// sequential strategy (the arms never meet) and the asynchronous one (no
/// rounds: a sequence is free when its delays cost next to nothing) it
/// plans again for it.
fn execute_all(
    session: &Session,
    ask: &Ask,
    plan: &Plan,
    strategies: &[Strategy],
    safe_point: SafePointSearch,
    physics: Option<Physics>,
    done: &mut HashMap<Key, Execution>,
) -> Vec<Execution> {
    let opts = strategy_options(safe_point);
    strategies
        .iter()
        .map(|&strategy| {
            let own = (ask.algorithm == Algorithm::CrBilp
                && matches!(strategy, Strategy::Sequential | Strategy::Async))
            .then(|| {
                session.plan_for(&Ask {
                    under: Some((strategy, opts)),
                    ..ask.clone()
                })
            });
            let plan = match &own {
                Some(Ok(p)) => p,
                Some(Err(e)) => return execution(strategy, Err(anyhow::anyhow!("{e:#}")), None),
                None => plan,
            };
            let key = (plan.sequence.orders.clone(), strategy.name());
            let mut e = match done.get(&key) {
                Some(e) => e.clone(),
                None => {
                    let e = execution(strategy, session.execute(plan, strategy, &opts), physics);
                    done.insert(key, e.clone());
                    e
                }
            };
            e.own = own.is_some().then(|| Sequenced::of(plan));
            e
        })
        .collect()
}

/// RSEQ on a task beyond the enumeration limit: one sampled sequence,
/// not collision-checked.
fn sampled_rseq(
    problem: &Problem,
    space: &Space,
    objective: Objective,
    seed: u64,
) -> anyhow::Result<Plan> {
    let t = std::time::Instant::now();
    let orders = sample_sequences(space, 1, seed)
        .pop()
        .ok_or_else(|| anyhow::anyhow!("RSEQ: the task has no feasible sequence"))?;
    let sequence = Sequence::from_orders(problem, orders);
    let metric = Options::default().metric.unwrap_or(Metric::Time);
    Ok(Plan {
        algorithm: Algorithm::Rseq,
        objective,
        metric,
        objective_value: sequence.cost(problem, metric, objective),
        valid: sequence.valid,
        sequence,
        iterations: 0,
        collision_free: None,
        conflict_cuts: 0,
        exhausted: false,
        iteration_ms: Vec::new(),
        collisions: Vec::new(),
        balance_cap: space.cap,
        feasible_sequences: None,
        timings: Timings {
            sequence_ms: t.elapsed().as_secs_f64() * 1e3,
            collision_check_ms: 0.0,
        },
    })
}

/// Mean estimated total of `n` random feasible sequences of the task
/// (sampled without enumeration beyond the limit).
fn random_mean(task: &Task, n: usize, seed: u64) -> anyhow::Result<f64> {
    let space = Space::new(&task.problem, true, task.balance)?;
    let draws = if sequence_count(&space) > DEFAULT_LIMIT as f64 {
        sample_sequences(&space, n, seed)
    } else {
        random_sequences(&space, n, seed, u64::MAX)?
    };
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
    balance: BalanceRule,
    mujoco: Option<&Path>,
) -> ConfigResult {
    let mut out = ConfigResult {
        config,
        seed,
        estimate_ms: f64::NAN,
        feasible: f64::NAN,
        feasible_by_definition: Vec::new(),
        random_mean_s: f64::NAN,
        async_bound_s: f64::NAN,
        runs: Vec::new(),
        mujoco_wall_s: Vec::new(),
        safe_points: Vec::new(),
        error: None,
    };
    let setup = Scenario::random(cell, pieces, seed)
        .map_err(anyhow::Error::from)
        .and_then(|s| Ok((Task::new(cell.clone(), &s)?, s)));
    let (mut task, scenario) = match setup {
        Ok(t) => t,
        Err(e) => {
            out.error = Some(format!("{e:#}"));
            return out;
        }
    };
    task.balance = balance;
    out.estimate_ms = task.estimate_ms;
    out.feasible = Definition::Rule(balance).count(&task.problem);
    out.feasible_by_definition = SPACES.iter().map(|d| d.count(&task.problem)).collect();
    out.random_mean_s = random_mean(&task, RANDOM_SEQUENCES, seed).unwrap_or(f64::NAN);
    let session = task.session();
    out.async_bound_s = session
        .plan_for(&Ask {
            algorithm: Algorithm::RBilp,
            objective: Objective::Async,
            seed,
            check: false,
            balance,
            under: None,
        })
        .map_or(f64::NAN, |p| p.objective_value);
    let physics = mujoco.map(|models| Physics {
        models,
        scenario: &scenario,
    });
    let mut done = HashMap::new();
    let mut studied = std::collections::HashSet::new();
    // Beyond the enumeration limit: BSEQ and WSEQ skipped, RSEQ sampled.
    let beyond = Space::new(&task.problem, true, task.balance)
        .ok()
        .map(|s| (sequence_count(&s), s))
        .filter(|(n, _)| *n > DEFAULT_LIMIT as f64);
    for (v, &(_, algorithm, objective, capped)) in VARIANTS.iter().enumerate() {
        let mut run = VariantRun {
            variant: v,
            valid: false,
            estimated_total_s: f64::NAN,
            makespan_s: f64::NAN,
            rounds: 0,
            iterations: 0,
            collision_free: None,
            conflict_cuts: 0,
            exhausted: false,
            sequence_ms: f64::NAN,
            collision_check_ms: f64::NAN,
            executions: Vec::new(),
            error: None,
        };
        if capped && balance == BalanceRule::Auto {
            run.error = Some(format!(
                "{SAME_SPACE} the experiment's space is the capped one"
            ));
            out.runs.push(run);
            continue;
        }
        let ask = Ask {
            algorithm,
            objective,
            seed,
            check: true,
            balance: if capped { BalanceRule::Auto } else { balance },
            under: None,
        };
        let planned = match (&beyond, algorithm) {
            (Some((n, _)), Algorithm::Bseq | Algorithm::Wseq) => {
                run.error = Some(format!(
                    "{SKIPPED} {n:.3e} feasible sequences, more than the enumeration limit {DEFAULT_LIMIT}"
                ));
                out.runs.push(run);
                continue;
            }
            (Some((_, space)), Algorithm::Rseq) => {
                sampled_rseq(&task.problem, space, objective, seed)
            }
            _ => session.plan_for(&ask),
        };
        match planned {
            Ok(plan) => {
                run.valid = plan.valid;
                run.estimated_total_s = plan.sequence.estimated_total_s;
                run.makespan_s = plan.sequence.makespan_s;
                run.rounds = plan.sequence.rounds.len();
                run.iterations = plan.iterations;
                run.collision_free = plan.collision_free;
                (run.conflict_cuts, run.exhausted) = (plan.conflict_cuts, plan.exhausted);
                run.sequence_ms = plan.timings.sequence_ms;
                run.collision_check_ms = plan.timings.collision_check_ms;
                let fresh = studied.insert(plan.sequence.orders.clone());
                if plan.valid && fresh && strategies.contains(&Strategy::Hybrid) {
                    let opts = strategy_options(safe_point);
                    // A sequence the hybrid cannot plan says so in its rows.
                    out.safe_points
                        .extend(study(&session, &plan, &opts).unwrap_or_default());
                }
                if plan.valid {
                    run.executions = execute_all(
                        &session, &ask, &plan, strategies, safe_point, physics, &mut done,
                    );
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
pub const CSV_HEADER: &str = "config,seed,algorithm,objective,strategy,valid,rounds,estimated_total_s,estimated_makespan_s,iterations,collision_free,sequence_ms,collision_check_ms,conflict_cuts,no_free_sequence,executed_makespan_s,predicted_collisions,gmp_ms,error,executed_s,arm_arm_contacts,unplanned_piece_contacts,pieces_placed,pieces_total,execution_error,estimate_ms,feasible_sequences,balance,async_bound_s";

fn field(x: f64) -> String {
    if x.is_finite() {
        format!("{x:.6}")
    } else {
        String::new()
    }
}

/// One CSV line per variant × strategy (one with an empty strategy when
/// nothing was executed; none for a capped variant in the capped space). A
/// strategy the task planner planned its own sequence for (CR-BILP,
/// sequential) has that sequence's columns.
pub fn csv_rows(c: &ConfigResult, balance: BalanceRule) -> Vec<String> {
    let quote = |s: &str| format!("\"{}\"", s.replace('"', "\"\""));
    let tail = |capped: bool| {
        let b = if capped { BalanceRule::Auto } else { balance };
        format!(
            "{},{},{},{}",
            field(c.estimate_ms),
            field(c.feasible),
            serde_name(&b),
            field(c.async_bound_s)
        )
    };
    if let Some(e) = &c.error {
        return vec![format!(
            "{},{},,,,,,,,,,,,,,,,,{},,,,,,,{}",
            c.config,
            c.seed,
            quote(e),
            tail(false)
        )];
    }
    let mut rows = Vec::new();
    for r in &c.runs {
        let (_, algorithm, objective, capped) = VARIANTS[r.variant];
        if r.error
            .as_deref()
            .is_some_and(|e| e.starts_with(SAME_SPACE))
        {
            continue;
        }
        let head = format!(
            "{},{},{},{}",
            c.config,
            c.seed,
            serde_name(&algorithm),
            serde_name(&objective)
        );
        let own = |o: Option<&Sequenced>| {
            let d = Sequenced {
                estimated_total_s: r.estimated_total_s,
                makespan_s: r.makespan_s,
                rounds: r.rounds,
                iterations: r.iterations,
                collision_free: r.collision_free,
                sequence_ms: r.sequence_ms,
                collision_check_ms: r.collision_check_ms,
            };
            let q = o.unwrap_or(&d);
            format!(
                "{},{},{},{},{},{},{},{},{},{}",
                r.valid,
                q.rounds,
                field(q.estimated_total_s),
                field(q.makespan_s),
                q.iterations,
                q.collision_free.map_or(String::new(), |b| b.to_string()),
                field(q.sequence_ms),
                field(q.collision_check_ms),
                r.conflict_cuts,
                r.exhausted
            )
        };
        let tail = tail(capped);
        if r.executions.is_empty() {
            let err = r.error.as_deref().map_or(String::new(), quote);
            rows.push(format!("{head},,{},,,,{err},,,,,,,{tail}", own(None)));
        }
        for e in &r.executions {
            let mujoco = e.mujoco.as_ref().map_or(",,,,,".to_string(), |m| {
                format!(
                    "{},{},{},{},{},{}",
                    field(m.executed_s),
                    m.arm_arm_contacts,
                    m.unplanned_piece_contacts,
                    m.pieces_placed,
                    m.pieces_total,
                    m.error.as_deref().map_or(String::new(), quote)
                )
            });
            rows.push(format!(
                "{head},{},{},{},{},{},{},{mujoco},{tail}",
                e.strategy.name(),
                own(e.own.as_ref()),
                field(e.makespan_s),
                e.predicted,
                field(e.gmp_ms),
                e.error.as_deref().map_or(String::new(), quote)
            ));
        }
    }
    rows
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_sampled_rseq_is_a_valid_unchecked_plan_of_the_task() {
        let p = 12;
        let problem = Problem {
            pieces: (0..p as u32).collect(),
            arms: ["left", "right"]
                .map(|name| tma_task_planner::ArmInput {
                    name: name.into(),
                    reach: tma_task_planner::Reach::all(p),
                    time: tma_task_planner::CostTable::from_fn(p, |_| 1.0),
                    distance: None,
                })
                .to_vec(),
        };
        let s = Space::new(&problem, true, BalanceRule::Auto);
        let Ok(s) = s else { panic!("{s:?}") };
        assert!(sequence_count(&s) > DEFAULT_LIMIT as f64);
        let plan = sampled_rseq(&problem, &s, Objective::Total, 5);
        let Ok(plan) = plan else { panic!("{plan:?}") };
        assert!(plan.valid && plan.collision_free.is_none());
        assert_eq!(plan.algorithm, Algorithm::Rseq);
        assert!(s.admits(&plan.sequence.orders));
        assert_eq!(plan.sequence.orders.iter().map(Vec::len).sum::<usize>(), p);
        assert!(plan.objective_value.is_finite());
    }
}
