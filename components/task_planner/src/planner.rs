//! BILP, R-BILP and the enumerated baselines; the [`Options`] and [`Plan`]
//! every algorithm shares; and [`SequenceModel`], either MILP behind one
//! interface. CR-BILP (`crbilp.rs`) builds on this file, and the dispatcher
//! `plan` (`dispatch.rs`) on both, so the files depend one way.

use crate::conflict::Conflict;
use crate::enumerate::{self, DEFAULT_LIMIT};
use crate::error::PlanError;
use crate::makespan::MakespanModel;
use crate::milp::{Formulation, SolverOptions};
use crate::oracle::Collision;
use crate::problem::{Metric, Objective, Problem};
use crate::routing::RoutingModel;
use crate::sequence::{objective_value, Sequence};
use crate::space::{BalanceRule, Space};
use serde::Serialize;
use std::time::Instant;

/// The planning algorithms.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum Algorithm {
    /// Distance objective, no reachability; the result is checked afterwards.
    Bilp,
    /// Time objective with reachability.
    RBilp,
    /// R-BILP in a loop with a collision oracle.
    CrBilp,
    /// Best enumerated sequence.
    Bseq,
    /// Worst enumerated sequence.
    Wseq,
    /// Seeded uniform random feasible sequence.
    Rseq,
}

/// Options shared by every algorithm.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct Options {
    /// What is minimised (BSEQ/WSEQ rank by it too).
    pub objective: Objective,
    /// The cost table minimised; `None`: the algorithm's own (distance for
    /// BILP, time otherwise). Reachability is still the algorithm's.
    pub metric: Option<Metric>,
    /// The balance constraint.
    pub balance: BalanceRule,
    /// HiGHS settings.
    pub solver: SolverOptions,
    /// CR-BILP's limits.
    pub limits: CrLimits,
    /// RSEQ's seed.
    pub seed: u64,
    /// Most sequences an enumeration may visit.
    pub enumeration_limit: u64,
}

impl Default for Options {
    fn default() -> Self {
        Self {
            objective: Objective::Total,
            metric: None,
            balance: BalanceRule::Auto,
            solver: SolverOptions::default(),
            limits: CrLimits::default(),
            seed: 0,
            enumeration_limit: DEFAULT_LIMIT,
        }
    }
}

/// CR-BILP's limits.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct CrLimits {
    /// Most sequences checked: a guard (the cuts end the loop, with a
    /// collision-free sequence or the proof that none exists).
    pub max_iterations: usize,
    /// From `repair_from_pieces` pieces on: after
    /// each MILP solve, at most this many sequences near it that avoid every
    /// known conflict are checked too (found by local search), so conflicts
    /// are learnt without a solve each and a collision-free one bounds the
    /// next solves. 0: one check per solve, the paper's loop.
    pub repairs: usize,
    /// Below this many pieces a MILP solve costs less than a check
    /// (measured: ~1 ms against ~10 ms at 4 pieces), and only the MILP's
    /// sequences are checked.
    pub repair_from_pieces: usize,
    /// Wall-time budget of the whole loop; checked before each iteration.
    pub max_wall_s: f64,
}

impl Default for CrLimits {
    fn default() -> Self {
        Self {
            max_iterations: 1000,
            repairs: 32,
            repair_from_pieces: 7,
            max_wall_s: 120.0,
        }
    }
}

/// Wall times of a run, as in the paper's Table 1.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize)]
pub struct Timings {
    /// Building and solving the MILP(s), or enumerating: milliseconds.
    pub sequence_ms: f64,
    /// Time spent in the collision oracle, milliseconds.
    pub collision_check_ms: f64,
}

/// A planner's answer.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Plan {
    /// Which algorithm produced it.
    pub algorithm: Algorithm,
    /// The objective it minimised.
    pub objective: Objective,
    /// The metric of `objective_value` (BILP: distance, else time).
    pub metric: Metric,
    /// The sequence.
    pub sequence: Sequence,
    /// The objective under `metric` (for R-BILP total: = `estimated_total_s`).
    pub objective_value: f64,
    /// Sequences solved (and checked, for CR-BILP); 1 for BILP/R-BILP; 0 for baselines.
    pub iterations: usize,
    /// `None` where nothing was checked; for CR-BILP whether the returned
    /// sequence passed the oracle (false: the fallback, the first sequence).
    pub collision_free: Option<bool>,
    /// The collisions the oracle reported, every one of every iteration.
    pub collisions: Vec<Collision>,
    /// CR-BILP: conflict cuts added (each excludes every sequence containing
    /// one collision); collisions without a usable key cut their sequence only.
    pub conflict_cuts: usize,
    /// CR-BILP: the cuts left no sequence, which proves that no
    /// collision-free sequence exists in this space (then the fallback).
    pub exhausted: bool,
    /// CR-BILP: the time of each MILP solve (with the cuts before it), ms.
    pub iteration_ms: Vec<f64>,
    /// False when an arm got a piece it cannot reach (BILP only).
    pub valid: bool,
    /// The balance cap in force (`None`: none).
    pub balance_cap: Option<usize>,
    /// Number of feasible sequences, for the enumerated baselines.
    pub feasible_sequences: Option<u64>,
    /// Wall times.
    pub timings: Timings,
}

/// Either MILP, behind one interface for the CR-BILP loop. The total
/// objective runs on either ([`Formulation`]); the makespan only on positions.
pub(crate) enum SequenceModel {
    Routing(RoutingModel),
    Positions(MakespanModel),
}

impl SequenceModel {
    pub fn build(
        problem: &Problem,
        metric: Metric,
        space: &Space,
        o: &Options,
    ) -> Result<Self, PlanError> {
        let positions = match o.solver.formulation {
            Formulation::Auto => space.longest_route() <= Formulation::SHORT_ROUTE,
            Formulation::Routing => false,
            Formulation::Positions => true,
        };
        Ok(match o.objective {
            Objective::Total if !positions => {
                Self::Routing(RoutingModel::build(problem, metric, space, &o.solver)?)
            }
            objective => Self::Positions(MakespanModel::build(
                problem, metric, space, &o.solver, objective,
            )?),
        })
    }

    /// The model CR-BILP cuts conflicts in: positions unless the options
    /// ask for routing explicitly (conflicts are about rounds, which only
    /// the position-indexed model has; with routing CR-BILP can only cut
    /// sequences one by one).
    pub fn build_for_conflicts(
        problem: &Problem,
        metric: Metric,
        space: &Space,
        o: &Options,
    ) -> Result<Self, PlanError> {
        let mut o = *o;
        if o.solver.formulation == Formulation::Auto {
            o.solver.formulation = Formulation::Positions;
        }
        Self::build(problem, metric, space, &o)
    }

    pub fn solve(&mut self) -> Result<Option<Vec<Vec<usize>>>, PlanError> {
        match self {
            Self::Routing(m) => m.solve(),
            Self::Positions(m) => m.solve(),
        }
    }

    /// Some sequence cheaper than `cutoff` (positions; routing solves to
    /// the optimum and filters), `Ok(None)` when there is none.
    pub fn solve_below(&mut self, cutoff: f64) -> Result<Option<Vec<Vec<usize>>>, PlanError> {
        match self {
            Self::Positions(m) => m.solve_below(cutoff),
            Self::Routing(_) => self.solve(),
        }
    }

    pub fn exclude(&mut self, orders: &[Vec<usize>]) -> Result<(), PlanError> {
        match self {
            Self::Routing(m) => m.exclude(orders),
            Self::Positions(m) => m.exclude(orders),
        }
    }

    /// Cuts every sequence containing `conflict`; false when this model
    /// cannot (routing) or no sequence of it contains the conflict.
    pub fn cut(&mut self, conflict: &Conflict) -> Result<bool, PlanError> {
        match self {
            Self::Routing(_) => Ok(false),
            Self::Positions(m) => m.cut_conflict(conflict),
        }
    }
}

pub(crate) fn ms(t: Instant) -> f64 {
    t.elapsed().as_secs_f64() * 1e3
}

/// Solves one MILP and wraps the optimum.
fn solve_once(
    problem: &Problem,
    algorithm: Algorithm,
    metric: Metric,
    use_reach: bool,
    o: &Options,
) -> Result<Plan, PlanError> {
    let t = Instant::now();
    let metric = o.metric.unwrap_or(metric);
    problem.validate(metric, use_reach)?;
    let space = Space::new(problem, use_reach, o.balance)?;
    let mut model = SequenceModel::build(problem, metric, &space, o)?;
    let orders = model.solve()?.ok_or(PlanError::Infeasible)?;
    let mut plan = wrap(problem, algorithm, metric, o, &space, orders);
    plan.iterations = 1;
    plan.timings.sequence_ms = ms(t);
    Ok(plan)
}

/// A plan of `orders` with no iterations, checks or timings yet.
pub(crate) fn wrap(
    problem: &Problem,
    algorithm: Algorithm,
    metric: Metric,
    o: &Options,
    space: &Space,
    orders: Vec<Vec<usize>>,
) -> Plan {
    let objective_value = objective_value(problem, metric, o.objective, &orders);
    let sequence = Sequence::from_orders(problem, orders);
    Plan {
        algorithm,
        objective: o.objective,
        metric,
        valid: sequence.valid,
        sequence,
        objective_value,
        iterations: 0,
        collision_free: None,
        collisions: Vec::new(),
        conflict_cuts: 0,
        exhausted: false,
        iteration_ms: Vec::new(),
        balance_cap: space.cap,
        feasible_sequences: None,
        timings: Timings::default(),
    }
}

/// BILP: minimises the end-effector distance without reachability, then
/// checks the result: `valid = false` (and [`Sequence::unreachable`] lists
/// why) when an arm got a piece it cannot reach. Needs distance tables.
pub fn bilp(problem: &Problem, options: &Options) -> Result<Plan, PlanError> {
    solve_once(problem, Algorithm::Bilp, Metric::Distance, false, options)
}

/// R-BILP: minimises the estimated time with the reachability constraint;
/// an unreachable piece is a [`PlanError::Unreachable`].
pub fn rbilp(problem: &Problem, options: &Options) -> Result<Plan, PlanError> {
    solve_once(problem, Algorithm::RBilp, Metric::Time, true, options)
}

/// Which enumerated baseline.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Baseline {
    /// BSEQ.
    Best,
    /// WSEQ.
    Worst,
    /// RSEQ with [`Options::seed`].
    Random,
}

/// A baseline over the R-BILP feasible space (reachability, the same balance
/// rule), ranked by [`Options::objective`] under the metric (time unless
/// [`Options::metric`] says otherwise).
pub fn baseline(problem: &Problem, which: Baseline, o: &Options) -> Result<Plan, PlanError> {
    let t = Instant::now();
    let metric = o.metric.unwrap_or(Metric::Time);
    problem.validate(metric, true)?;
    let space = Space::new(problem, true, o.balance)?;
    let (algorithm, orders, count) = match which {
        Baseline::Best | Baseline::Worst => {
            let e = enumerate::extremes(problem, &space, metric, o.objective, o.enumeration_limit)?;
            if which == Baseline::Best {
                (Algorithm::Bseq, e.best, e.count)
            } else {
                (Algorithm::Wseq, e.worst, e.count)
            }
        }
        Baseline::Random => {
            let mut draw = enumerate::random_sequences(&space, 1, o.seed, o.enumeration_limit)?;
            let count = enumerate::count(&space, o.enumeration_limit)?;
            (
                Algorithm::Rseq,
                draw.pop().ok_or(PlanError::Infeasible)?,
                count,
            )
        }
    };
    let mut plan = wrap(problem, algorithm, metric, o, &space, orders);
    plan.timings.sequence_ms = ms(t);
    plan.feasible_sequences = Some(count);
    Ok(plan)
}
