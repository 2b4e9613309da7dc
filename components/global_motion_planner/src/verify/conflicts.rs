//! Every conflict of a sequence, each with the key that tells in which other
//! sequences the same conflict must recur — what CR-BILP cuts.
//!
//! A colliding round's collision depends only on the two arms' round
//! trajectories (pieces lying on the table are not in the pair check). A
//! round motion is fixed by its [`RoundKey`] (where the arm comes from, the
//! piece it picks and places, whether it then goes home) and by the scenes
//! its segments are planned in ([`PlannedSegment::scene`]): planners give
//! the same trajectory for the same start, goal and scene, and their grasp
//! configurations depend on the pose only. The scene of a segment in round
//! `r` holds the round-`r` pieces of both arms the same way in every
//! sequence with the same keys, and every other piece `q` at its place
//! (placed in an earlier round) or at its pick (picked in a later round).
//! The conflict's *context* ([`PieceState`]s) names the pieces whose state
//! the motions may depend on, per segment:
//!
//! * no pieces in its scene: none;
//! * else the segment is planned again without pieces (the same
//!   `carrying`). When that gives the same trajectory, the scene contract
//!   of [`ArmPlanner`] says the segment is the same in every scene it is
//!   clear of: only the pieces whose *other* pose comes within the cell's
//!   piece margin plus [`CONTEXT_SLACK_M`] of the segment (links, gripper,
//!   carried piece; the cell's conservative check,
//!   [`Cell::check_trajectory_pieces`]) must keep their state. Otherwise a
//!   piece made the planner go around it, and every piece must keep its
//!   state (the exact scene).
//!
//! Idle arms (no piece in the round) stand at home and depend on nothing.
//! The context is conservative: a sequence with the same keys in the same
//! round that satisfies it has the same two round trajectories, so the same
//! collision.

use crate::error::Result;
use crate::plan::motion::Motion;
use crate::plan::rounds::{plan_rounds, PlannedSegment, RoundMotion, RoundPlan};
use crate::plan::table::TablePlan;
use crate::planner::{ArmPlanner, Goal};
use crate::strategy::asynchronous::interference_free_s;
use crate::strategy::plan_sequence::{plan_sequence, plan_strategy, StrategyOptions};
use crate::strategy::Strategy;
use crate::task::{PieceId, TaskSequence};
use crate::verify::{check_round, PredictedCollision};
use serde::Serialize;
use std::collections::BTreeMap;
use tma_cell::table_pieces::Scene;
use tma_cell::trajectory::JointTrajectory;
use tma_cell::trajectory_pair::ArmMotion;
use tma_cell::trajectory_pieces::PieceWindow;
use tma_cell::{Cell, JointVector, TablePiece};

/// How much nearer than the cell's piece margin a piece's other pose may
/// come to a segment before the segment depends on that piece, m: covers
/// the difference between the planner's piece check and the cell's.
pub const CONTEXT_SLACK_M: f64 = 0.03;

/// Two trajectories are the same when every sample agrees this closely
/// (time, rad, rad/s): a planner repeats itself exactly; this only absorbs
/// a bus round trip.
const SAME_TRAJECTORY_TOL: f64 = 1e-12;

/// Shortest step of the context's piece check, s (as the plan's piece check).
const MIN_STEP_S: f64 = 1e-4;

/// One arm's whole motion in one round, as the task planner's variables
/// name it.
#[derive(Clone, Debug, PartialEq, Eq, Serialize)]
pub struct RoundKey {
    /// The arm's name.
    pub arm: String,
    /// The arm's piece of the previous round, whose place it starts from
    /// (`None`: round 0, or no piece in the previous round: at home).
    pub from: Option<PieceId>,
    /// The piece it picks and places (`None`: it stands still at home).
    pub piece: Option<PieceId>,
    /// Whether the round ends with the motion home (its last piece).
    pub home: bool,
}

/// Where a piece must be during a conflict's round.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
pub struct PieceState {
    /// The piece.
    pub piece: PieceId,
    /// `true`: placed in an earlier round; `false`: picked in a later round.
    pub placed: bool,
}

/// One colliding round, with what makes it recur.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Conflict {
    /// The round's first collision.
    pub collision: PredictedCollision,
    /// Both arms' round motions, arms in [`RoundPlan`] order.
    pub motions: [RoundKey; 2],
    /// The pieces whose state the two motions depend on, by piece id.
    pub context: Vec<PieceState>,
}

/// Every conflict of a sequence.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Checked {
    /// Every colliding round's first collision, rounds in order.
    pub conflicts: Vec<Conflict>,
    /// Closest approach over the clear rounds, m (as [`super::Verdict::Free`]).
    pub closest_m: f64,
    /// Checked for the asynchronous strategy and not free: the makespan of
    /// its plan with the delays, s.
    pub delayed_makespan_s: Option<f64>,
}

impl Checked {
    /// Whether simultaneous execution is collision-free.
    pub fn is_free(&self) -> bool {
        self.conflicts.is_empty()
    }
}

/// Every conflict of `plan` with its keys and context (see the module
/// docs); `planner` plans the segments of colliding rounds again without
/// pieces (it should be the one `plan` was planned with).
pub fn check_sequence(cell: &Cell, plan: &RoundPlan, planner: &dyn ArmPlanner) -> Result<Checked> {
    let mut conflicts = Vec::new();
    let mut closest = f64::INFINITY;
    let mut wide: Option<Cell> = None;
    for (r, pair) in plan.rounds.iter().enumerate() {
        let (report, hit) = check_round(cell, r, pair);
        let Some(collision) = hit else {
            closest = closest.min(report.closest.distance);
            continue;
        };
        let key = |j: usize| {
            let m = &pair[j];
            RoundKey {
                arm: cell.arms[m.arm].name.clone(),
                from: r
                    .checked_sub(1)
                    .and_then(|p| plan.rounds[p][j].piece.map(|x| x.id)),
                piece: m.piece.map(|x| x.id),
                home: m.segments.iter().any(|s| s.motion == Motion::ToHome),
            }
        };
        let wide = wide.get_or_insert_with(|| widened(cell));
        let others = others(&plan.table, r);
        let mut context = BTreeMap::new();
        for m in pair.iter().filter(|_| !others.is_empty()) {
            motion_context(cell, wide, planner, m, &others, &mut context);
        }
        conflicts.push(Conflict {
            collision,
            motions: [key(0), key(1)],
            context: context
                .into_iter()
                .map(|(piece, placed)| PieceState { piece, placed })
                .collect(),
        });
    }
    Ok(Checked {
        conflicts,
        closest_m: closest,
        delayed_makespan_s: None,
    })
}

/// Plans the rounds of `seq` with `planner`, then [`check_sequence`].
pub fn check_task(cell: &Cell, seq: &TaskSequence, planner: &dyn ArmPlanner) -> Result<Checked> {
    check_sequence(cell, &plan_rounds(cell, seq, planner)?, planner)
}

/// How much longer than its arms' own totals an asynchronous plan may be and
/// still count as free for CR-BILP (delays that cost at most this fraction).
pub const ASYNC_FREE_SLACK: f64 = 0.01;

/// CR-BILP's check of `seq` for the strategy it will be executed by. The
/// simultaneous strategies move both arms in each round: [`check_task`].
/// Under the sequential strategy the arms never move together (the paper:
/// CR-BILP's and R-BILP's sequences are then the same), so the check is the
/// sequential plan itself: free when it plans and verifies (the waiting arm
/// parked where it is in the way), an error when it cannot. Under the
/// asynchronous strategy rounds do not exist, so a sequence is free when its
/// asynchronous plan is at most [`ASYNC_FREE_SLACK`] longer than the longer
/// arm's own total (its delays cost next to nothing); otherwise its round
/// conflicts are what CR-BILP learns (the arms' motions of one round run at
/// about the same time), with the delayed plan's makespan, and a sequence
/// without any is free (nothing to cut).
pub fn check_task_under(
    cell: &Cell,
    seq: &TaskSequence,
    planner: &dyn ArmPlanner,
    strategy: Strategy,
    opts: &StrategyOptions,
) -> Result<Checked> {
    match strategy {
        Strategy::Sequential => {
            let planned = plan_sequence(cell, planner, seq, strategy, opts)?;
            Ok(Checked {
                conflicts: Vec::new(),
                closest_m: planned.plan.check.closest_m,
                delayed_makespan_s: None,
            })
        }
        Strategy::Async => {
            let rounds = plan_rounds(cell, seq, planner)?;
            let plan = plan_strategy(cell, planner, &rounds, strategy, opts)?;
            let free = Checked {
                conflicts: Vec::new(),
                closest_m: plan.check.closest_m,
                delayed_makespan_s: None,
            };
            if plan.makespan_s() <= interference_free_s(&rounds) * (1.0 + ASYNC_FREE_SLACK) {
                return Ok(free);
            }
            let checked = check_sequence(cell, &rounds, planner)?;
            Ok(if checked.conflicts.is_empty() {
                free
            } else {
                Checked {
                    delayed_makespan_s: Some(plan.makespan_s()),
                    ..checked
                }
            })
        }
        _ => check_task(cell, seq, planner),
    }
}

/// The cell with its piece margin widened by [`CONTEXT_SLACK_M`].
fn widened(cell: &Cell) -> Cell {
    let mut c = cell.clone();
    c.config.environment_margin += CONTEXT_SLACK_M;
    c
}

/// A piece not handled in the round: its state then, and its pose in the
/// other state.
struct Other {
    state: PieceState,
    there: TablePiece,
}

/// The pieces of `table` but those of round `r` (handled in it by either
/// arm), with their state in round `r`.
fn others(table: &TablePlan, r: usize) -> Vec<Other> {
    let mut out = Vec::new();
    for own in &table.per_arm {
        for (i, p) in own.iter().enumerate().filter(|(i, _)| *i != r) {
            let placed = i < r;
            out.push(Other {
                state: PieceState {
                    piece: p.id,
                    placed,
                },
                there: if placed { p.pick } else { p.place },
            });
        }
    }
    out
}

/// Adds to `context` the states of `others` that the segments of `m` depend on.
fn motion_context(
    cell: &Cell,
    wide: &Cell,
    planner: &dyn ArmPlanner,
    m: &RoundMotion,
    others: &[Other],
    context: &mut BTreeMap<PieceId, bool>,
) {
    let arm = &cell.arms[m.arm];
    let mut start = m.trajectory.start();
    for (goal, s) in m.goals().iter().zip(&m.segments) {
        let from = start;
        start = s.trajectory.end();
        if s.scene.pieces.is_empty() {
            continue;
        }
        let depends = if same_without_pieces(planner, arm, &from, goal, s) {
            near(wide, m.arm, s, others)
        } else {
            others.iter().map(|o| o.state).collect()
        };
        for d in depends {
            context.insert(d.piece, d.placed);
        }
    }
}

/// Whether `s` is what `planner` plans from `from` to `goal` without pieces.
fn same_without_pieces(
    planner: &dyn ArmPlanner,
    arm: &tma_cell::Arm,
    from: &JointVector,
    goal: &Goal,
    s: &PlannedSegment,
) -> bool {
    let bare = Scene {
        pieces: Vec::new(),
        carrying: s.scene.carrying,
    };
    planner
        .plan(arm, from, goal, &bare)
        .is_ok_and(|t| same_trajectory(&t, &s.trajectory))
}

/// Whether two trajectories agree sample by sample.
fn same_trajectory(a: &JointTrajectory, b: &JointTrajectory) -> bool {
    let close = |x: &[f64], y: &[f64]| {
        x.iter()
            .zip(y)
            .all(|(u, v)| (u - v).abs() <= SAME_TRAJECTORY_TOL)
    };
    a.samples().len() == b.samples().len()
        && a.samples().iter().zip(b.samples()).all(|(u, v)| {
            (u.t - v.t).abs() <= SAME_TRAJECTORY_TOL && close(&u.q, &v.q) && close(&u.qd, &v.qd)
        })
}

/// The states of the pieces of `others` whose other pose comes within the
/// widened piece margin of segment `s` of cell arm `arm` (checked by `wide`).
fn near(wide: &Cell, arm: usize, s: &PlannedSegment, others: &[Other]) -> Vec<PieceState> {
    let carrying = if matches!(s.motion, Motion::ToPlace { .. }) {
        vec![(0.0, s.trajectory.end_time())]
    } else {
        Vec::new()
    };
    let motion = ArmMotion {
        arm: &wide.arms[arm],
        trajectory: &s.trajectory,
        carrying: &carrying,
        piece: wide.carried_piece(),
    };
    let mut windows: Vec<(PieceState, PieceWindow)> = others
        .iter()
        .map(|o| {
            let w = PieceWindow {
                piece: o.there,
                from: 0.0,
                to: f64::INFINITY,
                handled_by: None,
            };
            (o.state, w)
        })
        .collect();
    let mut out = Vec::new();
    // The check stops at the first contact: drop that piece and go on.
    loop {
        let only: Vec<PieceWindow> = windows.iter().map(|w| w.1).collect();
        let report = wide.check_trajectory_pieces(&motion, &only, MIN_STEP_S);
        let Some(hit) = report.contact else {
            return out;
        };
        match windows.iter().position(|w| w.1.piece.id == hit.piece) {
            Some(i) => out.push(windows.swap_remove(i).0),
            // Not one of them (ids are unique): depend on them all.
            None => return others.iter().map(|o| o.state).collect(),
        }
    }
}

#[cfg(test)]
#[path = "conflicts_tests.rs"]
mod tests;
