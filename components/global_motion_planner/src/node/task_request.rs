//! What the GMP process learns from the bus: a task from `TMA_TASK_REQUEST`
//! ([`parse_task`]: pieces as [`PieceTask`]s, strategy, safe point,
//! plan_only) and a sequence of it from `TMA_SEQUENCE` ([`sequence_of`]).
//!
//! A piece's grasp poses (`pose_t`) must be top-down grasps at the cell's
//! grasp height ([`Cell::grasp_pose`]), which is what the task planner and
//! the motion planners assume; the planar pose is their x, y and yaw. Every
//! error names the field, e.g. `pieces[1].pick.orientation`.

use crate::strategy::plan_sequence::StrategyOptions;
use crate::strategy::safe_point::SafePointSearch;
use crate::strategy::Strategy;
use crate::task::{PieceId, PieceTask, TaskSequence};
use std::collections::{HashMap, HashSet};
use tma_cell::error::ProblemKind;
use tma_cell::scenario::{Scenario, ScenarioPiece};
use tma_cell::Cell;
use tma_lcmtypes::tma;
use tma_wire::grasp::planar_grasp;

/// A task as the GMP keeps it.
#[derive(Clone, Debug, PartialEq)]
pub struct TaskSpec {
    /// The request's id.
    pub request_id: i64,
    /// The pieces by id.
    pub pieces: HashMap<PieceId, PieceTask>,
    /// The execution strategy.
    pub strategy: Strategy,
    /// Its options (the safe-point search).
    pub options: StrategyOptions,
    /// Plan and report, but do not move.
    pub plan_only: bool,
}

/// Why a request or sequence cannot be used: the field and what was expected.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
#[error("{what} {request_id}: field `{field}`: {reason}")]
pub struct InputError {
    /// `task request` or `sequence`.
    pub what: &'static str,
    /// The request's id.
    pub request_id: i64,
    /// The field, e.g. `pieces[1].pick.orientation`.
    pub field: String,
    /// What was wrong.
    pub reason: String,
}

/// The complaint when an array's size field disagrees with its length.
fn size_mismatch(count: i32, len: usize, what: &str) -> Option<String> {
    (count < 0 || count as usize != len).then(|| format!("{count} but {len} {what}"))
}

/// Every problem of the task's layout at once ([`Scenario::problems`]:
/// overlaps at pick or place, a place on another piece's pick, a pose off
/// the table or beyond ±10 m), so nothing moves; an unreachable piece is the
/// planners' to report (BILP plans such tasks to show it).
fn check_layout(
    cell: &Cell,
    req: &tma::TaskRequest,
    pieces: &HashMap<PieceId, PieceTask>,
) -> Result<(), String> {
    let scenario = Scenario {
        pieces: req
            .pieces
            .iter()
            .filter_map(|p| {
                let t = pieces.get(&(p.id as PieceId))?;
                let id = if p.name.is_empty() {
                    p.id.to_string()
                } else {
                    p.name.clone()
                };
                Some(ScenarioPiece {
                    id,
                    pick: t.pick,
                    place: t.place,
                })
            })
            .collect(),
    };
    let (problems, _) = scenario.problems(cell);
    let bad: Vec<String> = problems
        .iter()
        .filter(|p| p.kind != ProblemKind::Unreachable)
        .map(ToString::to_string)
        .collect();
    if bad.is_empty() {
        Ok(())
    } else {
        Err(format!(
            "{} problem(s), nothing was planned or moved: {}",
            bad.len(),
            bad.join("; ")
        ))
    }
}

/// Validates a task request (see the module docs).
pub fn parse_task(cell: &Cell, req: &tma::TaskRequest) -> Result<TaskSpec, InputError> {
    let err = |field: String, reason: String| InputError {
        what: "task request",
        request_id: req.request_id,
        field,
        reason,
    };
    if let Some(r) = size_mismatch(req.num_pieces, req.pieces.len(), "pieces") {
        return Err(err("num_pieces".into(), r));
    }
    if req.pieces.is_empty() {
        return Err(err(
            "pieces".into(),
            "empty: a task needs at least one piece".into(),
        ));
    }
    let mut pieces = HashMap::new();
    for (i, p) in req.pieces.iter().enumerate() {
        if p.id < 0 {
            return Err(err(
                format!("pieces[{i}].id"),
                format!("{} is negative", p.id),
            ));
        }
        let pose = |which: &str, pose: &tma::Pose| {
            planar_grasp(cell, pose, &format!("pieces[{i}].{which}"))
                .map_err(|e| err(e.field, e.reason))
        };
        let task = PieceTask {
            id: p.id as PieceId,
            pick: pose("pick", &p.pick)?,
            place: pose("place", &p.place)?,
        };
        if pieces.insert(task.id, task).is_some() {
            return Err(err(
                format!("pieces[{i}].id"),
                format!("{} appears twice", p.id),
            ));
        }
    }
    check_layout(cell, req, &pieces).map_err(|reason| err("pieces".into(), reason))?;
    let strategy = match req.strategy {
        tma::TaskRequest::STRATEGY_SEQUENTIAL => Strategy::Sequential,
        tma::TaskRequest::STRATEGY_HYBRID => Strategy::Hybrid,
        tma::TaskRequest::STRATEGY_PARALLEL => Strategy::Parallel,
        tma::TaskRequest::STRATEGY_COORDINATED => Strategy::Coordinated,
        tma::TaskRequest::STRATEGY_ASYNC => Strategy::Async,
        s => {
            return Err(err(
                "strategy".into(),
                format!("unknown value {s} (expected 0..=4)"),
            ))
        }
    };
    let mut options = StrategyOptions::default();
    options.safe_point.search = match req.safe_point {
        tma::TaskRequest::SAFE_POINT_BINARY => SafePointSearch::Binary,
        tma::TaskRequest::SAFE_POINT_LINEAR => SafePointSearch::Linear,
        tma::TaskRequest::SAFE_POINT_EXPONENTIAL => SafePointSearch::Exponential,
        s => {
            return Err(err(
                "safe_point".into(),
                format!("unknown value {s} (expected 0..=2)"),
            ))
        }
    };
    Ok(TaskSpec {
        request_id: req.request_id,
        pieces,
        strategy,
        options,
        plan_only: req.plan_only,
    })
}

/// The sequence's pieces with their geometry, per cell arm.
pub fn sequence_of(
    cell: &Cell,
    task: &TaskSpec,
    seq: &tma::Sequence,
) -> Result<TaskSequence, InputError> {
    let err = |field: String, reason: String| InputError {
        what: "sequence",
        request_id: seq.request_id,
        field,
        reason,
    };
    if let Some(r) = size_mismatch(seq.num_arms, seq.arms.len(), "arms") {
        return Err(err("num_arms".into(), r));
    }
    let mut per_arm = vec![Vec::new(); cell.arms.len()];
    let mut seen = HashSet::new();
    for (a, arm) in seq.arms.iter().enumerate() {
        let k = cell
            .arms
            .iter()
            .position(|c| c.name == arm.arm)
            .ok_or_else(|| {
                err(
                    format!("arms[{a}].arm"),
                    format!("`{}` is not an arm of the cell", arm.arm),
                )
            })?;
        if !per_arm[k].is_empty() {
            return Err(err(
                format!("arms[{a}].arm"),
                format!("`{}` appears twice", arm.arm),
            ));
        }
        if let Some(r) = size_mismatch(arm.num_pieces, arm.piece_ids.len(), "piece ids") {
            return Err(err(format!("arms[{a}].num_pieces"), r));
        }
        for (j, &id) in arm.piece_ids.iter().enumerate() {
            let field = || format!("arms[{a}].piece_ids[{j}]");
            let p = u32::try_from(id)
                .ok()
                .and_then(|id| task.pieces.get(&id))
                .ok_or_else(|| err(field(), format!("piece {id} is not in the task")))?;
            if !seen.insert(id) {
                return Err(err(field(), format!("piece {id} appears twice")));
            }
            per_arm[k].push(*p);
        }
    }
    Ok(TaskSequence { per_arm })
}

#[cfg(test)]
#[path = "task_request_tests.rs"]
mod tests;
