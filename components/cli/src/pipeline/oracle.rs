//! The GMP as CR-BILP's collision oracle, in process: [`SequenceOracle`]
//! implements `tma_task_planner::CollisionOracle`. It maps the task
//! planner's sequence (piece ids per arm name) to geometry, asks the planner
//! for the rounds — through a [`CachedPlanner`], since CR-BILP's iterations
//! share most motions — and runs [`check_task`]: every colliding round's
//! conflict with its key, as the GMP process sends them on the bus.
//!
//! A motion that cannot be planned, or an arm the cell does not have, is an
//! `Unavailable` verdict (CR-BILP stops rather than guess). A conflict is
//! handed over as the TP's own input record ([`tp_collision`]).

use std::collections::HashMap;
use tma_cell::table_pieces::Scene;
use tma_cell::trajectory::JointTrajectory;
use tma_cell::Cell;
use tma_global_motion_planner::{
    check_task, check_task_under, ArmPlanner, CachedPlanner, Checked, Conflict, GmpError, Goal,
    PieceId, PieceState, PieceTask, PredictedCollision, Result, RoundKey, Strategy,
    StrategyOptions, TaskSequence,
};
use tma_task_planner::{
    Arc, ArmInput, Collision, CollisionOracle, CollisionVerdict, CostTable, PieceCondition,
    Problem, Reach, RoundMotionKey, Sequence,
};

/// The task planner's record of a conflict from the GMP's: the one copy
/// between the two types, which neither crate can convert with a `From`
/// (neither may depend on the other, and both are foreign here). The
/// distance is passed on as is (negative when the capsules overlap; only the
/// bus clamps it). Destructured, so a field added to either type fails to
/// compile here instead of being dropped.
pub fn tp_collision(c: Conflict) -> Collision {
    let Conflict {
        collision,
        motions,
        context,
    } = c;
    let PredictedCollision {
        round,
        arms,
        time_s,
        min_distance_m,
        links,
    } = collision;
    let key = |m: RoundKey| {
        let RoundKey {
            arm,
            from,
            piece,
            home,
        } = m;
        RoundMotionKey {
            arm,
            from,
            piece,
            home,
        }
    };
    Collision {
        round,
        arms,
        time_s,
        min_distance_m,
        links,
        motions: motions.into_iter().map(key).collect(),
        context: context
            .into_iter()
            .map(|PieceState { piece, placed }| PieceCondition { piece, placed })
            .collect(),
    }
}

/// The task planner's sequence with the pieces' geometry: per cell arm, in
/// the sequence's order.
pub fn task_sequence(
    cell: &Cell,
    seq: &Sequence,
    pieces: &HashMap<PieceId, PieceTask>,
) -> Result<TaskSequence> {
    let mut per_arm = vec![Vec::new(); cell.arms.len()];
    for plan in &seq.arms {
        let k = cell
            .arms
            .iter()
            .position(|a| a.name == plan.arm)
            .ok_or_else(|| GmpError::UnknownArmName {
                name: plan.arm.clone(),
            })?;
        for id in &plan.pieces {
            let p = pieces.get(id).ok_or_else(|| GmpError::Planning {
                arm: plan.arm.clone(),
                motion: format!("piece {id}"),
                reason: "the piece is not in the task".into(),
            })?;
            per_arm[k].push(*p);
        }
    }
    Ok(TaskSequence { per_arm })
}

/// The task planner's problem for `pieces`, with every arc's time estimated
/// by the planner's trajectory for it (an arc that cannot be planned is
/// unreachable: NaN, `reach` false). The grasp configuration of a piece is
/// the end of the motion from home to it.
pub fn problem(cell: &Cell, planner: &dyn ArmPlanner, pieces: &[PieceTask]) -> Problem {
    let p = pieces.len();
    // Estimates ignore the pieces on the table (the order is not known yet).
    let none = Scene::default();
    let arms = cell
        .arms
        .iter()
        .map(|arm| {
            let to_pick: Vec<Option<JointTrajectory>> = pieces
                .iter()
                .map(|x| planner.plan(arm, &arm.home, &Goal::Pick(x), &none).ok())
                .collect();
            let to_place: Vec<Option<JointTrajectory>> = pieces
                .iter()
                .zip(&to_pick)
                .map(|(x, t)| {
                    t.as_ref()
                        .and_then(|t| planner.plan(arm, &t.end(), &Goal::Place(x), &none).ok())
                })
                .collect();
            let time = |t: Option<JointTrajectory>| t.map_or(f64::NAN, |t| t.duration());
            let placed = |i: usize| to_place[i].as_ref().map(|t| t.end());
            let time_table = CostTable::from_fn(p, |a| match a {
                Arc::HomeToPick(i) => time(to_pick[i].clone()),
                Arc::PickToPlace(i) => time(to_place[i].clone()),
                Arc::PlaceToPick(i, j) => time(
                    placed(i)
                        .and_then(|q| planner.plan(arm, &q, &Goal::Pick(&pieces[j]), &none).ok()),
                ),
                Arc::PlaceToHome(i) => {
                    time(placed(i).and_then(|q| planner.plan(arm, &q, &Goal::Home, &none).ok()))
                }
                Arc::Idle => 0.0,
            });
            let ok: Vec<bool> = (0..p).map(|i| to_place[i].is_some()).collect();
            ArmInput {
                name: arm.name.clone(),
                reach: Reach {
                    pick: ok.clone(),
                    place: ok,
                },
                time: time_table,
                distance: None,
            }
        })
        .collect();
    Problem {
        pieces: pieces.iter().map(|x| x.id).collect(),
        arms,
    }
}

/// The GMP's collision verification as a CR-BILP oracle.
pub struct SequenceOracle<'a> {
    cell: &'a Cell,
    planner: CachedPlanner<'a>,
    pieces: HashMap<PieceId, PieceTask>,
    /// The strategy the sequence will be executed by (`None`: a simultaneous one).
    under: Option<(Strategy, StrategyOptions)>,
    /// Every verdict so far, in order.
    pub verdicts: Vec<Checked>,
}

impl<'a> SequenceOracle<'a> {
    /// An oracle for the task with `pieces`, planning with `planner`.
    pub fn new(cell: &'a Cell, planner: &'a dyn ArmPlanner, pieces: &[PieceTask]) -> Self {
        Self {
            cell,
            planner: CachedPlanner::new(planner),
            pieces: pieces.iter().map(|p| (p.id, *p)).collect(),
            under: None,
            verdicts: Vec::new(),
        }
    }

    /// Checks for execution by `strategy` ([`check_task_under`]: under the
    /// sequential one the arms never meet), as the GMP process does for the
    /// task's strategy.
    pub fn under(mut self, strategy: Strategy, options: StrategyOptions) -> Self {
        self.under = Some((strategy, options));
        self
    }

    /// The conflicts of a task-planner sequence.
    pub fn verdict(&self, seq: &Sequence) -> Result<Checked> {
        let task = task_sequence(self.cell, seq, &self.pieces)?;
        match &self.under {
            Some((strategy, o)) => check_task_under(self.cell, &task, &self.planner, *strategy, o),
            None => check_task(self.cell, &task, &self.planner),
        }
    }
}

impl CollisionOracle for SequenceOracle<'_> {
    fn check(&mut self, seq: &Sequence) -> CollisionVerdict {
        match self.verdict(seq) {
            Ok(v) => {
                self.verdicts.push(v.clone());
                let collisions = || v.conflicts.iter().cloned().map(tp_collision).collect();
                match v.delayed_makespan_s {
                    _ if v.conflicts.is_empty() => CollisionVerdict::Free,
                    Some(makespan_s) => CollisionVerdict::Delayed {
                        collisions: collisions(),
                        makespan_s,
                    },
                    None => CollisionVerdict::Collision(collisions()),
                }
            }
            Err(e) => CollisionVerdict::Unavailable {
                reason: e.to_string(),
            },
        }
    }
}

#[cfg(test)]
#[path = "oracle_tests.rs"]
mod tests;
