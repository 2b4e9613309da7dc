//! The strategy entry point: a sequence in, a verified [`ExecutionPlan`] out.
//!
//! [`plan_sequence`] asks the planner for every round ([`plan_rounds`]), then
//! runs the chosen strategy; [`plan_strategy`] does the second step on
//! rounds already planned (CR-BILP's verification has planned them).
//! Executing a plan on the bridges is `crate::execution::execute`.

use crate::error::Result;
use crate::plan::rounds::{plan_rounds, RoundPlan};
use crate::plan::ExecutionPlan;
use crate::planner::ArmPlanner;
use crate::strategy::asynchronous::asynchronous;
use crate::strategy::coordinated::{coordinated, CoordinationOptions};
use crate::strategy::hybrid::{hybrid, SafePointOptions};
use crate::strategy::parallel::{parallel, ParallelOptions};
use crate::strategy::sequential::sequential;
use crate::strategy::Strategy;
use crate::task::TaskSequence;
use std::time::Instant;
use tma_cell::Cell;

/// Options of every strategy.
#[derive(Clone, Copy, Debug, PartialEq, Default)]
pub struct StrategyOptions {
    /// Hybrid: the safe-point search.
    pub safe_point: SafePointOptions,
    /// Coordinated and async: the delay grids.
    pub coordination: CoordinationOptions,
    /// Parallel: the aside pose.
    pub parallel: ParallelOptions,
}

/// Runs `strategy` on planned rounds: the timed plan of both arms.
pub fn plan_strategy(
    cell: &Cell,
    planner: &dyn ArmPlanner,
    rounds: &RoundPlan,
    strategy: Strategy,
    opts: &StrategyOptions,
) -> Result<ExecutionPlan> {
    match strategy {
        Strategy::Sequential => sequential(cell, planner, rounds),
        Strategy::Hybrid => hybrid(cell, planner, rounds, &opts.safe_point),
        Strategy::Parallel => parallel(cell, planner, rounds, &opts.parallel),
        Strategy::Coordinated => coordinated(cell, planner, rounds, &opts.coordination),
        Strategy::Async => asynchronous(cell, planner, rounds, &opts.coordination),
    }
}

/// A plan and what it took.
#[derive(Clone, Debug)]
pub struct Planned {
    /// The plan.
    pub plan: ExecutionPlan,
    /// Asking the planner for the rounds, ms.
    pub rounds_ms: f64,
    /// The strategy including its final verification, ms.
    pub strategy_ms: f64,
}

/// Plans the rounds of `seq` and runs `strategy`.
pub fn plan_sequence(
    cell: &Cell,
    planner: &dyn ArmPlanner,
    seq: &TaskSequence,
    strategy: Strategy,
    opts: &StrategyOptions,
) -> Result<Planned> {
    let t = Instant::now();
    let rounds = plan_rounds(cell, seq, planner)?;
    let rounds_ms = t.elapsed().as_secs_f64() * 1e3;
    let t = Instant::now();
    let plan = plan_strategy(cell, planner, &rounds, strategy, opts)?;
    Ok(Planned {
        plan,
        rounds_ms,
        strategy_ms: t.elapsed().as_secs_f64() * 1e3,
    })
}
