//! CR-BILP: R-BILP in a loop with a collision oracle (the GMP in the
//! running system). Solve, check; on a collision add the no-good cut that
//! removes exactly that sequence and solve again; stop at the first
//! collision-free sequence. When the iteration or wall-time limit is spent,
//! or no sequence is left, return the first (R-BILP) sequence flagged as
//! colliding. With [`Objective::Makespan`](crate::problem::Objective::Makespan)
//! the loop runs over the makespan MILP instead. The oracle's interface is
//! in `oracle.rs`; the options, the [`Plan`] and the MILP behind the loop
//! (`SequenceModel`) in `planner.rs`, which this file builds on.

use crate::error::PlanError;
use crate::oracle::{CollisionOracle, CollisionVerdict};
use crate::planner::{ms, wrap, Algorithm, Options, Plan, SequenceModel, Timings};
use crate::problem::{Metric, Problem};
use crate::sequence::Sequence;
use crate::space::Space;
use std::time::{Duration, Instant};

/// Runs CR-BILP (reachability; time metric unless [`Options::metric`] says
/// otherwise). See the module doc.
pub fn crbilp(
    problem: &Problem,
    o: &Options,
    oracle: &mut dyn CollisionOracle,
) -> Result<Plan, PlanError> {
    let start = Instant::now();
    let wall = Duration::from_secs_f64(o.limits.max_wall_s.max(0.0));
    let mut timings = Timings::default();
    let t = Instant::now();
    let metric = o.metric.unwrap_or(Metric::Time);
    problem.validate(metric, true)?;
    let space = Space::new(problem, true, o.balance)?;
    let mut model = SequenceModel::build(problem, metric, &space, o)?;
    timings.sequence_ms += ms(t);
    let mut first: Option<Vec<Vec<usize>>> = None;
    let mut collisions = Vec::new();
    let mut iterations = 0;
    while iterations < o.limits.max_iterations.max(1) && (iterations == 0 || start.elapsed() < wall)
    {
        let t = Instant::now();
        let solved = model.solve()?;
        timings.sequence_ms += ms(t);
        let Some(orders) = solved else { break };
        iterations += 1;
        let seq = Sequence::from_orders(problem, orders.clone());
        let t = Instant::now();
        let verdict = oracle.check(&seq);
        timings.collision_check_ms += ms(t);
        match verdict {
            CollisionVerdict::Free => {
                let mut plan = wrap(problem, Algorithm::CrBilp, metric, o, &space, orders);
                (plan.iterations, plan.timings) = (iterations, timings);
                plan.collision_free = Some(true);
                plan.collisions = collisions;
                return Ok(plan);
            }
            CollisionVerdict::Collision(c) => {
                collisions.push(c);
                let t = Instant::now();
                model.exclude(&orders)?;
                timings.sequence_ms += ms(t);
                first.get_or_insert(orders);
            }
            CollisionVerdict::Unavailable { reason } => {
                return Err(PlanError::Oracle {
                    iteration: iterations,
                    reason,
                })
            }
        }
    }
    let orders = first.ok_or(PlanError::Infeasible)?;
    let mut plan = wrap(problem, Algorithm::CrBilp, metric, o, &space, orders);
    (plan.iterations, plan.timings) = (iterations, timings);
    plan.collision_free = Some(false);
    plan.collisions = collisions;
    Ok(plan)
}
