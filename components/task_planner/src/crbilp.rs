//! CR-BILP: R-BILP in a loop with a collision oracle (the GMP in the
//! running system), as a logic-based Benders loop. Solve, check; for every
//! collision the oracle reports add the conflict cut (`conflict.rs`), which
//! excludes every sequence in which the same round motions meet again, and
//! solve again on the same HiGHS model; stop at the first collision-free
//! MILP optimum. A collision without a usable key cuts only its sequence
//! (the paper's no-good cut). With [`CrLimits::repairs`](crate::CrLimits),
//! each solve is followed by checks of nearby sequences that avoid every
//! known conflict (`incumbent::repair`): they teach conflicts without a
//! solve each, and a collision-free one bounds the next solves. Once a
//! collision-free sequence is known, a solve only looks for a cheaper one
//! (HiGHS's `objective_bound`, first solution found): proving each
//! candidate optimal is what made the loop slow; the proof comes once, when
//! nothing cheaper is left, so the answer is still the MILP's optimum over
//! the cut model. When the cuts leave no sequence, that proves no
//! collision-free sequence exists in this space; then, or when the
//! iteration or wall-time guard is spent with none found, return the first
//! (R-BILP) sequence flagged as colliding (at a guard with one found, the
//! best found). With the async objective an oracle may answer that a
//! colliding sequence runs with delays ([`CollisionVerdict::Delayed`]): it
//! is cut alone (its round conflicts do not make others wait as long), the
//! shortest of those bounds the solves like a free one (no candidate's
//! makespan is below its objective), and it is the answer where no free
//! sequence is shorter. The loop runs on the position-indexed MILP (rounds
//! are what conflicts are about), for every objective. The oracle's
//! interface is in `oracle.rs`; the options, the [`Plan`] and the MILP
//! (`SequenceModel`) in `planner.rs`.

use crate::conflict::Conflict;
use crate::error::PlanError;
use crate::incumbent::repair;
use crate::oracle::{Collision, CollisionOracle, CollisionVerdict};
use crate::planner::{ms, wrap, Algorithm, Options, Plan, SequenceModel, Timings};
use crate::problem::{Metric, Objective, Problem};
use crate::sequence::objective_value;
use crate::sequence::Sequence;
use crate::space::Space;
use std::time::{Duration, Instant};

/// What the loop has learnt: the cuts in the model and the record of them.
struct Learnt {
    model: SequenceModel,
    /// Conflicts cut, in indices.
    conflicts: Vec<Conflict>,
    /// Sequences cut one by one (collisions without a usable key).
    excluded: Vec<Vec<Vec<usize>>>,
    /// Every collision reported.
    collisions: Vec<Collision>,
}

impl Learnt {
    /// Cuts what `found` (the collisions of `orders`) teaches: a conflict
    /// cut per collision whose key describes `orders`, else the sequence.
    fn learn(
        &mut self,
        problem: &Problem,
        orders: &[Vec<usize>],
        found: Vec<Collision>,
    ) -> Result<(), PlanError> {
        let mut cut_this = false;
        for c in &found {
            // A key that does not describe the sequence checked (or none)
            // cannot be trusted with more than it.
            let Ok(key) = Conflict::from_collision(problem, c) else {
                continue;
            };
            if key.holds(orders) && self.model.cut(&key)? {
                self.conflicts.push(key);
                cut_this = true;
            }
        }
        if cut_this {
            self.collisions.extend(found);
            Ok(())
        } else {
            self.exclude(orders, found)
        }
    }

    /// Cuts `orders` alone (its collisions recorded).
    fn exclude(&mut self, orders: &[Vec<usize>], found: Vec<Collision>) -> Result<(), PlanError> {
        self.model.exclude(orders)?;
        self.excluded.push(orders.to_vec());
        self.collisions.extend(found);
        Ok(())
    }

    /// How many learnt cuts `orders` violate.
    fn violations(&self, orders: &[Vec<usize>]) -> usize {
        self.conflicts.iter().filter(|c| c.holds(orders)).count()
            + self
                .excluded
                .iter()
                .filter(|e| e.as_slice() == orders)
                .count()
    }
}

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
    let mut learnt = Learnt {
        model: SequenceModel::build_for_conflicts(problem, metric, &space, o)?,
        conflicts: Vec::new(),
        excluded: Vec::new(),
        collisions: Vec::new(),
    };
    timings.sequence_ms += ms(t);
    let repairs = if problem.num_pieces() >= o.limits.repair_from_pieces {
        o.limits.repairs
    } else {
        0
    };
    let max_iterations = o.limits.max_iterations.max(1);
    let mut first: Option<Vec<Vec<usize>>> = None;
    let mut iteration_ms = Vec::new();
    let mut iterations = 0;
    let mut learn_ms = 0.0;
    // A colliding sequence the async strategy executes with delays: the
    // shortest one and its makespan (async objective only).
    let by_makespan = o.objective == Objective::Async;
    let mut delayed: Option<(f64, Vec<Vec<usize>>)> = None;
    // One oracle call: true when free; a collision is learnt.
    let mut check = |orders: &[Vec<usize>],
                     learnt: &mut Learnt,
                     timings: &mut Timings,
                     iterations: &mut usize,
                     delayed: &mut Option<(f64, Vec<Vec<usize>>)>|
     -> Result<bool, PlanError> {
        *iterations += 1;
        let seq = Sequence::from_orders(problem, orders.to_vec());
        let t = Instant::now();
        let verdict = oracle.check(&seq);
        timings.collision_check_ms += ms(t);
        match verdict {
            CollisionVerdict::Free => Ok(true),
            CollisionVerdict::Collision(found) => {
                let t = Instant::now();
                learnt.learn(problem, orders, found)?;
                timings.sequence_ms += ms(t);
                Ok(false)
            }
            CollisionVerdict::Delayed {
                collisions,
                makespan_s,
            } => {
                let t = Instant::now();
                if by_makespan {
                    // Its round conflicts do not make other sequences wait
                    // as long: only this one is cut.
                    if delayed.as_ref().is_none_or(|(c, _)| makespan_s < *c) {
                        *delayed = Some((makespan_s, orders.to_vec()));
                    }
                    learnt.exclude(orders, collisions)?;
                } else {
                    learnt.learn(problem, orders, collisions)?;
                }
                timings.sequence_ms += ms(t);
                Ok(false)
            }
            CollisionVerdict::Unavailable { reason } => Err(PlanError::Oracle {
                iteration: *iterations,
                reason,
            }),
        }
    };
    // The best collision-free sequence so far and its objective. Once there
    // is one, a solve only has to find something cheaper (the first HiGHS
    // meets) or prove there is nothing: then it is the optimum.
    let value = |x: &[Vec<usize>]| objective_value(problem, metric, o.objective, x);
    let mut best: Option<(f64, Vec<Vec<usize>>)> = None;
    let mut proven = false;
    while iterations < max_iterations && (iterations == 0 || start.elapsed() < wall) {
        let t = Instant::now();
        // Below the best free sequence and the shortest delayed one.
        let bound = [&best, &delayed]
            .into_iter()
            .flatten()
            .map(|(c, _)| *c)
            .reduce(f64::min);
        let solved = match bound {
            None => learnt.model.solve()?,
            Some(c) => {
                let cutoff = c - 1e-9 * (1.0 + c.abs());
                // HiGHS may answer a bounded solve with the last solve's
                // solution, which is not below the bound: cut it and ask
                // again (only "nothing below" proves the bound optimal).
                loop {
                    match learnt.model.solve_below(cutoff)? {
                        Some(x) if value(&x) >= cutoff => learnt.exclude(&x, Vec::new())?,
                        other => break other,
                    }
                }
            }
        };
        let solve_ms = ms(t);
        timings.sequence_ms += solve_ms;
        iteration_ms.push(std::mem::take(&mut learn_ms) + solve_ms);
        let Some(orders) = solved else {
            proven = true;
            break;
        };
        let optimal = bound.is_none();
        first.get_or_insert(orders.clone());
        // Never a sequence checked before: a collision is cut, and a free
        // one is the bound every later solve stays below.
        if check(
            &orders,
            &mut learnt,
            &mut timings,
            &mut iterations,
            &mut delayed,
        )? {
            best = Some((value(&orders), orders));
            if optimal {
                proven = true;
                break;
            }
            continue;
        }
        let mut from = orders;
        for round in 0..repairs {
            if iterations >= max_iterations {
                break;
            }
            let t = Instant::now();
            let near = repair(
                problem,
                metric,
                &space,
                &from,
                &|x: &[Vec<usize>]| learnt.violations(x),
                (iterations * 31 + round) as u64,
            );
            learn_ms += ms(t);
            let Some(near) = near else { break };
            if check(
                &near,
                &mut learnt,
                &mut timings,
                &mut iterations,
                &mut delayed,
            )? {
                let v = value(&near);
                if best.as_ref().is_none_or(|(c, _)| v < *c) {
                    best = Some((v, near));
                }
                break;
            }
            from = near;
        }
    }
    let exhausted = proven && best.is_none() && delayed.is_none();
    // At a guard, the best collision-free sequence found (not proven best);
    // a delayed one where it is shorter.
    let (free, answer) = match (best, delayed) {
        (Some(b), Some(d)) if d.0 < b.0 => (false, Some(d.1)),
        (Some(b), _) => (true, Some(b.1)),
        (None, d) => (false, d.map(|(_, x)| x)),
    };
    timings.sequence_ms += learn_ms;
    let orders = answer.or(first).ok_or(PlanError::Infeasible)?;
    let mut plan = wrap(problem, Algorithm::CrBilp, metric, o, &space, orders);
    (plan.iterations, plan.timings) = (iterations, timings);
    plan.collision_free = Some(free);
    plan.conflict_cuts = learnt.conflicts.len();
    plan.collisions = learnt.collisions;
    (plan.exhausted, plan.iteration_ms) = (exhausted, iteration_ms);
    Ok(plan)
}
