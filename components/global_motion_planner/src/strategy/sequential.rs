//! Sequential strategy: one arm does all its pieces, then the other; the idle
//! arm waits at home. Never simultaneous, so the only possible collision is
//! with the waiting arm at home: then it waits at its park pose instead
//! ([`crate::strategy::solo`]).

use crate::error::Result;
use crate::plan::rounds::{RoundMotion, RoundPlan};
use crate::plan::timeline::ArmTimeline;
use crate::plan::{ExecutionPlan, Resolution};
use crate::planner::ArmPlanner;
use crate::strategy::solo::run_alone;
use crate::strategy::Strategy;
use crate::verify::predict_rounds;
use tma_cell::Cell;

/// Arm `j`'s whole sequence planned again from `from` (after it parked).
fn whole_from_here(
    cell: &Cell,
    planner: &dyn ArmPlanner,
    rounds: &RoundPlan,
    j: usize,
    from: tma_cell::JointVector,
) -> Result<RoundMotion> {
    let mut q = from;
    let mut segments = Vec::new();
    for pair in &rounds.rounds {
        let m = pair[j].from_here(cell, planner, q)?;
        q = m.trajectory.end();
        segments.extend(m.segments);
    }
    Ok(RoundMotion::from_segments(
        rounds.arms[j],
        None,
        from,
        segments,
    ))
}

/// The sequential plan of `rounds`: the first arm of the sequence does all its
/// pieces, then the second.
pub fn sequential(
    cell: &Cell,
    planner: &dyn ArmPlanner,
    rounds: &RoundPlan,
) -> Result<ExecutionPlan> {
    let mut arms = rounds.arms.map(|i| ArmTimeline::new(&cell.arms[i]));
    for j in 0..2 {
        let segments = rounds
            .rounds
            .iter()
            .flat_map(|pair| pair[j].segments.iter().cloned())
            .collect();
        let start = rounds
            .rounds
            .first()
            .map_or(arms[j].position(), |r| r[j].trajectory.start());
        let planned = RoundMotion::from_segments(rounds.arms[j], None, start, segments);
        let all = if j == 1 {
            whole_from_here(cell, planner, rounds, j, arms[j].position())?
        } else {
            planned
        };
        run_alone(
            cell,
            planner,
            &mut arms,
            j,
            &all,
            [false; 2],
            "the other arm works alone",
        )?;
    }
    crate::strategy::solo::return_home(cell, planner, &mut arms)?;
    let predicted = predict_rounds(cell, rounds);
    let resolutions = predicted
        .iter()
        .map(|p| p.as_ref().map(|_| Resolution::Sequential))
        .collect();
    ExecutionPlan::verified(cell, Strategy::Sequential, arms, predicted, resolutions)
}
