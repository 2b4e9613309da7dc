//! The round loop the simultaneous strategies share (hybrid and
//! coordinated): rounds one after the other, both arms starting a round
//! together; a round that is clear runs as planned; a colliding one goes to
//! the strategy's resolver, and if the resolver has no answer the round runs
//! one arm after the other ([`crate::strategy::solo::round_alone`]). At the end both
//! arms go home and the plan is verified as a whole. [`nearer_first`] is
//! which arm of a colliding round goes first (here, and the hybrid's
//! preferred order).

use crate::error::Result;
use crate::plan::rounds::{RoundMotion, RoundPlan};
use crate::plan::timeline::ArmTimeline;
use crate::plan::{ExecutionPlan, Resolution};
use crate::planner::ArmPlanner;
use crate::strategy::solo::{return_home, round_alone};
use crate::strategy::Strategy;
use crate::verify::{check_round, PredictedCollision};
use tma_cell::Cell;

/// Resolves one colliding round: appends it to the timelines (both start at
/// the round start) and says how, or `None` (appending nothing) when it cannot.
pub type Resolver<'r> = dyn FnMut(
        &mut [ArmTimeline; 2],
        usize,
        &[RoundMotion; 2],
        &PredictedCollision,
    ) -> Option<Resolution>
    + 'r;

/// Runs the round loop with `resolve` (see the module docs).
pub fn run_rounds(
    cell: &Cell,
    planner: &dyn ArmPlanner,
    rounds: &RoundPlan,
    strategy: Strategy,
    resolve: &mut Resolver,
) -> Result<ExecutionPlan> {
    let mut arms = ArmTimeline::pair(cell, rounds);
    let mut predicted = Vec::new();
    let mut resolutions = Vec::new();
    for (r, planned) in rounds.rounds.iter().enumerate() {
        let start = arms[0].end_s().max(arms[1].end_s());
        for a in &mut arms {
            a.wait_until(start, "round start");
        }
        // An arm a fallback parked starts its round from there.
        let pair = &[
            planned[0].from_here(cell, planner, arms[0].position())?,
            planned[1].from_here(cell, planner, arms[1].position())?,
        ];
        let (_, hit) = check_round(cell, r, pair);
        let Some(c) = hit else {
            arms[0].push_round(&pair[0]);
            arms[1].push_round(&pair[1]);
            predicted.push(None);
            resolutions.push(None);
            continue;
        };
        let how = match resolve(&mut arms, r, pair, &c) {
            Some(how) => how,
            None => {
                let (first, parked) =
                    round_alone(cell, planner, &mut arms, pair, nearer_first(pair, c.time_s))?;
                Resolution::Alone {
                    first: arms[first].arm.clone(),
                    parked,
                }
            }
        };
        resolutions.push(Some(how));
        predicted.push(Some(c));
    }
    return_home(cell, planner, &mut arms)?;
    let end = arms[0].end_s().max(arms[1].end_s());
    for a in &mut arms {
        a.wait_until(end, "done");
    }
    ExecutionPlan::verified(cell, strategy, arms, predicted, resolutions)
}

/// The arm (0 or 1) with less of its round left at `t`: "nearer its target".
pub fn nearer_first(pair: &[RoundMotion; 2], t: f64) -> usize {
    let left = |k: usize| pair[k].duration() - t;
    if left(0) <= left(1) {
        0
    } else {
        1
    }
}
