//! The whole planning pipeline in one process, with the same library code the
//! processes run: scenario → both motion planners' estimates → task planner
//! → (optionally) the GMP's collision check and execution strategy. This is
//! where the GMP meets the real motion planners and the task planner in
//! process (the GMP crate links neither):
//!
//! * here: [`Task`], [`Session`], [`run`];
//! * [`mp_planner`]: [`MpPlanner`], the motion planners as the GMP's
//!   `ArmPlanner`;
//! * [`oracle`]: [`SequenceOracle`], the GMP's verification as CR-BILP's
//!   collision oracle;
//! * [`report`]: [`Report`], what `tma plan --json` prints;
//! * [`benches`]: the chain on 8 and 20 pieces, for `tma bench`;
//!   [`crbilp_benches`]: CR-BILP on 10 and 20 pieces.
//!
//! * [`Task::new`] computes the estimates once per scenario (the expensive,
//!   shared part); [`Task::session`] adds a motion cache, so every algorithm
//!   and strategy of one experiment configuration reuses the same planned
//!   motions.
//! * [`Session::plan`] runs one [`Algorithm`] (CR-BILP with the GMP's
//!   [`SequenceOracle`] on the real motion planners); [`Session::execute`]
//!   turns its sequence into a verified timed plan by a [`Strategy`].
//! * [`run`] does both and returns the [`Report`] that `tma plan --json` prints.

pub mod benches;
pub mod crbilp_benches;
pub mod mp_planner;
pub mod oracle;
pub mod report;

use crate::pipeline::mp_planner::MpPlanner;
use crate::pipeline::oracle::{task_sequence, SequenceOracle};
use crate::pipeline::report::{add_execution, serde_name, Report};
use anyhow::{anyhow, bail, Context};
use std::collections::HashMap;
use std::sync::Arc;
use std::time::Instant;
use tma_cell::scenario::Scenario;
use tma_cell::{Cell, Frame};
use tma_global_motion_planner::{
    plan_sequence, CachedPlanner, PieceTask, Planned, SafePointSearch, Strategy, StrategyOptions,
};
use tma_motion_planner::{NodeKind, NodeSpec, PlannerConfig};
use tma_task_planner::matrices::NodeSlot;
use tma_task_planner::matrices::{node_count, node_index, problem_from_matrices, NodeMatrices};
use tma_task_planner::{
    plan, Algorithm, BalanceRule, Objective, Options, Plan, PlanError, Problem,
};
use tma_wire::{bus_piece_id, piece_index};

/// What [`run`] does.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PipelineOptions {
    /// The task planner's algorithm.
    pub algorithm: Algorithm,
    /// What it minimises.
    pub objective: Objective,
    /// The task planner's balance constraint.
    pub balance: BalanceRule,
    /// The execution strategy; `None`: the sequence only.
    pub strategy: Option<Strategy>,
    /// The hybrid strategy's safe-point search.
    pub safe_point: SafePointSearch,
    /// RSEQ's seed.
    pub seed: u64,
    /// Check the sequence for collisions under simultaneous execution even
    /// when the algorithm does not (CR-BILP always does).
    pub check: bool,
}

impl Default for PipelineOptions {
    fn default() -> Self {
        Self {
            algorithm: Algorithm::RBilp,
            objective: Objective::Total,
            balance: BalanceRule::Auto,
            strategy: None,
            safe_point: SafePointSearch::Binary,
            seed: 0,
            check: false,
        }
    }
}

/// One scenario with its estimates: the task planner's [`Problem`] and the
/// motion planners that made it.
pub struct Task {
    /// The cell.
    pub cell: Arc<Cell>,
    /// The pieces with geometry; piece `i` of the scenario has the bus number
    /// [`bus_piece_id`]`(i)`.
    pub pieces: Vec<PieceTask>,
    /// The scenario's piece ids (`"red"`), by piece index.
    pub names: Vec<String>,
    /// The real motion planners, one per arm.
    pub planner: MpPlanner,
    /// The task planner's problem from the estimates.
    pub problem: Problem,
    /// Per arm, per node: why the arm cannot take it (`None`: it can).
    pub reasons: Vec<Vec<Option<String>>>,
    /// The balance constraint every plan of this task uses ([`BalanceRule::Auto`]
    /// unless the caller sets it).
    pub balance: BalanceRule,
    /// Computing both arms' estimates, ms.
    pub estimate_ms: f64,
}

/// The node specs of [`node_index`]'s order: home, then pick and place of every piece.
fn node_specs(cell: &Cell, pieces: &[PieceTask]) -> Vec<NodeSpec> {
    let mut nodes = vec![
        NodeSpec {
            kind: NodeKind::Home,
            pose: Frame::rot_z(0.0),
        };
        node_count(pieces.len())
    ];
    for (i, p) in pieces.iter().enumerate() {
        nodes[node_index(NodeSlot::Pick(i))] = NodeSpec {
            kind: NodeKind::Pick,
            pose: cell.grasp_pose(p.pick.x, p.pick.y, p.pick.yaw),
        };
        nodes[node_index(NodeSlot::Place(i))] = NodeSpec {
            kind: NodeKind::Place,
            pose: cell.grasp_pose(p.place.x, p.place.y, p.place.yaw),
        };
    }
    nodes
}

impl Task {
    /// Asks both motion planners for the estimates of `scenario` (checked by the caller).
    pub fn new(cell: Arc<Cell>, scenario: &Scenario) -> anyhow::Result<Task> {
        let pieces: Vec<PieceTask> = scenario
            .pieces
            .iter()
            .enumerate()
            .map(|(i, p)| PieceTask {
                id: bus_piece_id(i) as u32,
                pick: p.pick,
                place: p.place,
            })
            .collect();
        let names = scenario.pieces.iter().map(|p| p.id.clone()).collect();
        let planner = MpPlanner::new(cell.clone(), PlannerConfig::from_cell(&cell))?;
        let nodes = node_specs(&cell, &pieces);
        let t = Instant::now();
        let mut matrices = Vec::with_capacity(cell.arms.len());
        let mut reasons = Vec::with_capacity(cell.arms.len());
        for (k, arm) in cell.arms.iter().enumerate() {
            let mp = planner
                .arm(k)
                .ok_or_else(|| anyhow!("no motion planner for arm {}", arm.name))?;
            let est = mp
                .lock()
                .map_err(|_| anyhow!("the motion planner of arm {} is poisoned", arm.name))?
                .estimate(&nodes);
            reasons.push(
                est.reach
                    .iter()
                    .map(|r| r.as_ref().err().map(|e| e.to_string()))
                    .collect(),
            );
            matrices.push(NodeMatrices {
                arm: arm.name.clone(),
                reachable: est.reach.iter().map(Result::is_ok).collect(),
                time_s: est.time_s,
                distance_m: est
                    .distance_m
                    .into_iter()
                    .map(|r| r.into_iter().map(Some).collect())
                    .collect(),
            });
        }
        let estimate_ms = t.elapsed().as_secs_f64() * 1e3;
        let ids: Vec<u32> = pieces.iter().map(|p| p.id).collect();
        let problem = problem_from_matrices(&ids, &matrices)?;
        Ok(Task {
            cell,
            pieces,
            names,
            planner,
            problem,
            reasons,
            balance: BalanceRule::Auto,
            estimate_ms,
        })
    }

    /// The report of the task planner's `plan` on this task, without execution.
    pub fn report(&self, plan: &Plan) -> Report {
        report::report(plan, &self.pieces, |id| self.name(id), self.estimate_ms)
    }

    /// A session that caches the motions planned for this task.
    pub fn session(&self) -> Session<'_> {
        Session {
            task: self,
            cache: CachedPlanner::new(&self.planner),
        }
    }

    /// The scenario id of piece number `id`.
    pub fn name(&self, id: u32) -> &str {
        piece_index(id as i32)
            .and_then(|i| self.names.get(i))
            .map_or("?", String::as_str)
    }

    /// The task planner's error, with piece numbers as scenario ids and the
    /// motion planners' reasons for an unreachable piece.
    fn explain(&self, e: PlanError) -> anyhow::Error {
        let PlanError::Unreachable { piece, side } = &e else {
            return anyhow!(e);
        };
        let i = piece_index(*piece as i32);
        let why: Vec<String> = self
            .cell
            .arms
            .iter()
            .zip(&self.reasons)
            .filter_map(|(arm, r)| {
                let i = i?;
                let pick = r.get(node_index(NodeSlot::Pick(i)))?.as_ref();
                let place = r.get(node_index(NodeSlot::Place(i)))?.as_ref();
                let reason = match (pick, place) {
                    (Some(p), _) => format!("pick: {p}"),
                    (None, Some(p)) => format!("place: {p}"),
                    (None, None) => "no motion between its poses".into(),
                };
                Some(format!("{}: {reason}", arm.name))
            })
            .collect();
        anyhow!(
            "piece `{}` cannot be handled: {side} ({})",
            self.name(*piece),
            why.join("; ")
        )
    }
}

/// A task's planned motions, shared by every algorithm and strategy run on it.
pub struct Session<'t> {
    /// The task.
    pub task: &'t Task,
    cache: CachedPlanner<'t>,
}

/// What [`Session::plan_for`] asks the task planner for.
#[derive(Clone, Debug)]
pub struct Ask {
    /// The algorithm.
    pub algorithm: Algorithm,
    /// What it minimises.
    pub objective: Objective,
    /// RSEQ's seed.
    pub seed: u64,
    /// Verify the sequence's simultaneous execution even when the algorithm
    /// does not (CR-BILP always verifies).
    pub check: bool,
    /// The balance constraint (the task's by default).
    pub balance: BalanceRule,
    /// The strategy the sequence is for: CR-BILP verifies its candidates
    /// under it ([`SequenceOracle::under`]); `None`: a simultaneous one.
    pub under: Option<(Strategy, StrategyOptions)>,
}

impl Session<'_> {
    /// The session's cached motion planners (the trajectories `execute`
    /// runs on), for studies that plan rounds themselves.
    pub fn planner(&self) -> &dyn tma_global_motion_planner::ArmPlanner {
        &self.cache
    }

    /// Runs `algorithm` in the task's balance for a simultaneous strategy;
    /// with `check`, the sequence's simultaneous execution is verified by the
    /// GMP (CR-BILP always verifies).
    pub fn plan(
        &self,
        algorithm: Algorithm,
        objective: Objective,
        seed: u64,
        check: bool,
    ) -> anyhow::Result<Plan> {
        self.plan_for(&Ask {
            algorithm,
            objective,
            seed,
            check,
            balance: self.task.balance,
            under: None,
        })
    }

    /// Runs the task planner as `ask` says.
    pub fn plan_for(&self, ask: &Ask) -> anyhow::Result<Plan> {
        let task = self.task;
        let algorithm = ask.algorithm;
        let options = Options {
            objective: ask.objective,
            seed: ask.seed,
            balance: ask.balance,
            ..Options::default()
        };
        let mut oracle = SequenceOracle::new(&task.cell, &self.cache, &task.pieces);
        if let Some((strategy, o)) = &ask.under {
            oracle = oracle.under(*strategy, *o);
        }
        let mut checked = || {
            plan(&task.problem, algorithm, &options, Some(&mut oracle)).map_err(|e| task.explain(e))
        };
        // BILP's sequence may be invalid (not executable): checked only when valid.
        if algorithm == Algorithm::CrBilp || (ask.check && algorithm != Algorithm::Bilp) {
            return checked();
        }
        let result = plan(&task.problem, algorithm, &options, None).map_err(|e| task.explain(e))?;
        if ask.check && result.valid {
            return checked();
        }
        Ok(result)
    }

    /// The verified timed plan of `plan`'s sequence by `strategy`.
    pub fn execute(
        &self,
        plan: &Plan,
        strategy: Strategy,
        opts: &StrategyOptions,
    ) -> anyhow::Result<Planned> {
        let task = self.task;
        if !plan.valid {
            let bad: Vec<String> = plan
                .sequence
                .unreachable
                .iter()
                .map(|(arm, id)| format!("{arm} cannot handle `{}`", task.name(*id)))
                .collect();
            bail!(
                "the {} sequence cannot be executed: {}",
                serde_name(&plan.algorithm),
                bad.join(", ")
            );
        }
        let by_id: HashMap<u32, PieceTask> = task.pieces.iter().map(|p| (p.id, *p)).collect();
        let seq = task_sequence(&task.cell, &plan.sequence, &by_id)?;
        plan_sequence(&task.cell, &self.cache, &seq, strategy, opts)
            .with_context(|| format!("{} strategy", strategy.name()))
    }
}

/// The strategy options with the given safe-point search.
pub fn strategy_options(safe_point: SafePointSearch) -> StrategyOptions {
    let mut o = StrategyOptions::default();
    o.safe_point.search = safe_point;
    o
}

/// The pipeline: estimates, the task planner, and the strategy if asked.
pub fn run(cell: Arc<Cell>, scenario: &Scenario, o: &PipelineOptions) -> anyhow::Result<Report> {
    let mut task = Task::new(cell, scenario)?;
    task.balance = o.balance;
    let session = task.session();
    let opts = strategy_options(o.safe_point);
    let plan = session.plan_for(&Ask {
        algorithm: o.algorithm,
        objective: o.objective,
        seed: o.seed,
        check: o.check || o.strategy.is_some(),
        balance: o.balance,
        under: o.strategy.map(|s| (s, opts)),
    })?;
    let mut report = task.report(&plan);
    if let Some(strategy) = o.strategy {
        match session.execute(&plan, strategy, &opts) {
            Ok(planned) => add_execution(&mut report, &planned, &opts),
            Err(e) => {
                report.strategy = Some(strategy);
                report.error = Some(format!("{e:#}"));
            }
        }
    }
    Ok(report)
}
