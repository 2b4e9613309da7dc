//! Sequential strategy: one arm does all its pieces, then the other; the idle
//! arm waits at home. Each arm's motions are planned for the table as it is
//! then: the other arm's pieces all at their picks (first arm) or all placed. Never simultaneous, so the only possible collision is
//! with the waiting arm at home: then it waits at its park pose instead
//! ([`crate::strategy::solo`]).

use crate::error::Result;
use crate::plan::motion::Motion;
use crate::plan::rounds::{PlannedSegment, RoundMotion, RoundPlan};
use crate::plan::table::Where;
use crate::plan::timeline::ArmTimeline;
use crate::plan::{ExecutionPlan, Resolution};
use crate::planner::ArmPlanner;
use crate::strategy::solo::run_alone;
use crate::strategy::Strategy;
use crate::verify::predict_rounds;
use tma_cell::Cell;

/// Arm `j`'s whole sequence from `from`, each motion in the scene of one
/// arm working alone: the other arm's pieces all at their picks (`others`
/// [`Where::Pick`], the first arm) or all placed (the second). A motion
/// whose start and scene are those it was planned with is kept.
fn alone(
    cell: &Cell,
    planner: &dyn ArmPlanner,
    rounds: &RoundPlan,
    j: usize,
    from: tma_cell::JointVector,
    others: Where,
) -> Result<RoundMotion> {
    let arm = &cell.arms[rounds.arms[j]];
    let mut q = from;
    let mut placed = 0;
    let mut segments = Vec::new();
    for pair in &rounds.rounds {
        let m = &pair[j];
        for (g, s) in m.goals().iter().zip(&m.segments) {
            let holding = matches!(s.motion, Motion::ToPlace { .. });
            let scene = rounds.table.scene(arm.index, placed, holding, |_| others);
            let trajectory = if q == s.trajectory.start() && scene == s.scene {
                s.trajectory.clone()
            } else {
                planner.plan(arm, &q, g, &scene)?
            };
            placed += usize::from(holding);
            q = trajectory.end();
            segments.push(PlannedSegment {
                motion: s.motion.clone(),
                trajectory,
                scene,
            });
        }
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
    let mut arms = ArmTimeline::pair(cell, rounds);
    for j in 0..2 {
        let others = if j == 0 { Where::Pick } else { Where::Place };
        let all = alone(cell, planner, rounds, j, arms[j].position(), others)?;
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
