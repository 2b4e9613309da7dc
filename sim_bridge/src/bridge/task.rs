//! A task on the bus (`TMA_TASK_REQUEST`) as the sim bridge sees it: which
//! pieces its model must hold and where they must lie ([`task_pieces`]), and
//! whether the model it has is that ([`mismatch`]).
//!
//! A piece's grasp poses must be top-down grasps at the cell's grasp height
//! (`tma_wire::grasp::planar_grasp`, as the global motion planner reads them); the piece
//! lies at the pick grasp's x, y and yaw. The pieces must make a sound
//! scenario of the cell (`Scenario::check`: no overlaps, each handled by an
//! arm), or the bridge would build a model that cannot settle. Every error
//! names the field and what was expected; nothing here panics on bus input.

use std::path::PathBuf;

use tma_cell::scenario::{Scenario, ScenarioPiece};
use tma_cell::Cell;
use tma_lcmtypes::tma::{Pose, TaskRequest};
use tma_wire::grasp::planar_grasp;

use super::translate::BusPiece;
use crate::physics::CellSim;

/// A model piece lies at the task's pick when its centre is this near, m (the judge's start tolerance).
pub const PICK_TOLERANCE_M: f64 = 0.02;
/// … and its yaw this near, modulo the piece's symmetry, rad.
pub const PICK_TOLERANCE_YAW_RAD: f64 = 10.0 * std::f64::consts::PI / 180.0;
/// Longest piece name taken, bytes.
pub const MAX_NAME_LEN: usize = 64;

/// A bad field of a task request: logged, and the request ignored.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
#[error("TMA_TASK_REQUEST {request_id}: field `{field}`: {reason}")]
pub struct TaskError {
    /// The request's id.
    pub request_id: i64,
    /// The field, e.g. `pieces[2].pick.position[2]`.
    pub field: String,
    /// What was wrong and what was expected.
    pub reason: String,
}

/// The pieces of one task: its scenario (names as ids) and each piece's bus id.
#[derive(Clone, Debug, PartialEq)]
pub struct TaskPieces {
    /// The request's id.
    pub request_id: i64,
    /// Whether the request only plans (the bridge then keeps its model).
    pub plan_only: bool,
    /// The pieces, in request order, named by `piece_t.name`.
    pub scenario: Scenario,
    /// `piece_t.id` of each, in the same order.
    pub ids: Vec<i32>,
}

impl TaskPieces {
    /// The piece names, in request order.
    pub fn names(&self) -> Vec<&str> {
        self.scenario.pieces.iter().map(|p| p.id.as_str()).collect()
    }
}

/// The pieces of `req` in `cell` (see the module doc).
pub fn task_pieces(cell: &Cell, req: &TaskRequest) -> Result<TaskPieces, TaskError> {
    let err = |field: String, reason: String| TaskError {
        request_id: req.request_id,
        field,
        reason,
    };
    if req.num_pieces < 0 || req.num_pieces as usize != req.pieces.len() {
        return Err(err(
            "num_pieces".into(),
            format!("{} but {} pieces", req.num_pieces, req.pieces.len()),
        ));
    }
    if req.pieces.is_empty() {
        return Err(err("pieces".into(), "empty: a task needs a piece".into()));
    }
    let mut pieces: Vec<ScenarioPiece> = Vec::with_capacity(req.pieces.len());
    let mut ids = Vec::with_capacity(req.pieces.len());
    for (i, p) in req.pieces.iter().enumerate() {
        if p.id < 1 {
            return Err(err(
                format!("pieces[{i}].id"),
                format!("{}, expected a bus piece id of 1 or more", p.id),
            ));
        }
        if ids.contains(&p.id) {
            return Err(err(
                format!("pieces[{i}].id"),
                format!("{} appears twice", p.id),
            ));
        }
        let name_ok = !p.name.is_empty()
            && p.name.len() <= MAX_NAME_LEN
            && !p.name.chars().any(char::is_control);
        if !name_ok {
            return Err(err(
                format!("pieces[{i}].name"),
                format!(
                    "{:?}, expected 1 to {MAX_NAME_LEN} bytes without control characters",
                    p.name
                ),
            ));
        }
        if pieces.iter().any(|q| q.id == p.name) {
            return Err(err(
                format!("pieces[{i}].name"),
                format!("{:?} appears twice", p.name),
            ));
        }
        let pose = |which: &str, pose: &Pose| {
            planar_grasp(cell, pose, &format!("pieces[{i}].{which}"))
                .map_err(|e| err(e.field, e.reason))
        };
        pieces.push(ScenarioPiece {
            id: p.name.clone(),
            pick: pose("pick", &p.pick)?,
            place: pose("place", &p.place)?,
        });
        ids.push(p.id);
    }
    let scenario = Scenario { pieces };
    let source = PathBuf::from(format!("TMA_TASK_REQUEST {}", req.request_id));
    scenario
        .check(cell, &source)
        .map_err(|e| err("pieces".into(), e.to_string()))?;
    Ok(TaskPieces {
        request_id: req.request_id,
        plan_only: req.plan_only,
        scenario,
        ids,
    })
}

/// The names of the model's pieces (`piece_<name>` bodies), in model order.
pub fn model_names(sim: &CellSim, pieces: &[BusPiece]) -> Vec<String> {
    pieces
        .iter()
        .filter_map(|p| sim.layout().pieces.get(p.index))
        .map(|p| p.name.strip_prefix("piece_").unwrap_or(&p.name).to_string())
        .collect()
}

/// How far yaw `a` is from `b` for a piece alike after every 2π / `symmetry`, rad.
fn yaw_error(a: f64, b: f64, symmetry: usize) -> f64 {
    let period = 2.0 * std::f64::consts::PI / symmetry.max(1) as f64;
    let r = (a - b).rem_euclid(period);
    r.min(period - r)
}

/// Why the model of `sim` (its `pieces`) is not `task`'s: other piece names,
/// or a piece away from the task's pick pose (a piece alike after every
/// 2π / `symmetry` of yaw); `None` when it is.
pub fn mismatch(
    sim: &CellSim,
    pieces: &[BusPiece],
    task: &TaskPieces,
    symmetry: usize,
) -> Option<String> {
    let names = model_names(sim, pieces);
    let mut have: Vec<&str> = names.iter().map(String::as_str).collect();
    let mut want = task.names();
    have.sort_unstable();
    want.sort_unstable();
    if have != want {
        return Some(format!(
            "the model's pieces {names:?} are not task {}'s {:?}",
            task.request_id,
            task.names()
        ));
    }
    for p in &task.scenario.pieces {
        let Some(index) = names.iter().position(|n| *n == p.id) else {
            continue;
        };
        let Ok((pos, q)) = sim.piece_pose(pieces[index].index) else {
            continue;
        };
        let yaw =
            (2.0 * (q[0] * q[3] + q[1] * q[2])).atan2(1.0 - 2.0 * (q[2] * q[2] + q[3] * q[3]));
        let d = (pos[0] - p.pick.x).hypot(pos[1] - p.pick.y);
        if d > PICK_TOLERANCE_M || yaw_error(yaw, p.pick.yaw, symmetry) > PICK_TOLERANCE_YAW_RAD {
            return Some(format!(
                "piece {:?} lies at ({:.3}, {:.3}, yaw {:.2}), not at task {}'s pick ({:.3}, {:.3}, yaw {:.2})",
                p.id, pos[0], pos[1], yaw, task.request_id, p.pick.x, p.pick.y, p.pick.yaw
            ));
        }
    }
    None
}
