//! The task planner on the bus: message ↔ library translation, no I/O.
//!
//! * [`parse_request`]: `tma.task_request_t` → [`TaskSpec`] (validated; the
//!   error names the field).
//! * [`estimate_request`] / [`matrices_from_estimate`]: what the TP asks each
//!   motion planner (`TMA_ESTIMATE_REQUEST_<ARM>`) and how the answer
//!   (`TMA_ESTIMATE_<ARM>`) becomes [`NodeMatrices`].
//! * [`sequence_message`] / [`verdict_from_feedback`]: one CR-BILP iteration
//!   over `TMA_SEQUENCE` / `TMA_SEQUENCE_FEEDBACK`.
//! * [`status`]: `TMA_TASK_STATUS` with the plan as JSON.

use crate::matrices::{node_count, node_index, NodeMatrices, NodeSlot};
use crate::oracle::{Collision, CollisionVerdict, PieceCondition, RoundMotionKey};
use crate::planner::{Algorithm, Options, Plan};
use crate::problem::{Metric, Objective};
use crate::sequence::Sequence;
use crate::space::BalanceRule;
use std::collections::HashSet;
use tma_lcmtypes::tma;

/// A request that cannot be planned: which field, and why.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
#[error("task request {request_id}: field `{field}`: {reason}")]
pub struct RequestError {
    /// The request's id.
    pub request_id: i64,
    /// The offending field, e.g. `pieces[2].pick.position[0]`.
    pub field: String,
    /// What was expected.
    pub reason: String,
}

/// A validated task request.
#[derive(Clone, Debug)]
pub struct TaskSpec {
    /// The request's id, echoed in every reply.
    pub request_id: i64,
    /// The pieces, in request order.
    pub pieces: Vec<tma::Piece>,
    /// The algorithm.
    pub algorithm: Algorithm,
    /// Planner options (objective, balance, limits, seed).
    pub options: Options,
}

fn finite(request_id: i64, field: String, xs: &[f64]) -> Result<(), RequestError> {
    match xs.iter().position(|x| !x.is_finite()) {
        Some(i) => Err(RequestError {
            request_id,
            field: format!("{field}[{i}]"),
            reason: "not a finite number".into(),
        }),
        None => Ok(()),
    }
}

/// Validates a task request and maps its enumerations onto the library's.
pub fn parse_request(req: &tma::TaskRequest) -> Result<TaskSpec, RequestError> {
    let id = req.request_id;
    let err = |field: &str, reason: String| RequestError {
        request_id: id,
        field: field.into(),
        reason,
    };
    if req.num_pieces < 0 || req.num_pieces as usize != req.pieces.len() {
        return Err(err(
            "num_pieces",
            format!("{} but {} pieces", req.num_pieces, req.pieces.len()),
        ));
    }
    if req.pieces.is_empty() {
        return Err(err(
            "pieces",
            "empty: a task needs at least one piece".into(),
        ));
    }
    let mut ids = HashSet::new();
    for (i, p) in req.pieces.iter().enumerate() {
        if p.id < 0 {
            return Err(err(
                &format!("pieces[{i}].id"),
                format!("{} is negative", p.id),
            ));
        }
        if !ids.insert(p.id) {
            return Err(err(
                &format!("pieces[{i}].id"),
                format!("{} appears twice", p.id),
            ));
        }
        for (which, pose) in [("pick", &p.pick), ("place", &p.place)] {
            finite(id, format!("pieces[{i}].{which}.position"), &pose.position)?;
            finite(
                id,
                format!("pieces[{i}].{which}.quaternion"),
                &pose.quaternion,
            )?;
        }
    }
    let algorithm = match req.algorithm {
        tma::TaskRequest::ALGORITHM_BILP => Algorithm::Bilp,
        tma::TaskRequest::ALGORITHM_R_BILP => Algorithm::RBilp,
        tma::TaskRequest::ALGORITHM_CR_BILP => Algorithm::CrBilp,
        tma::TaskRequest::ALGORITHM_BSEQ => Algorithm::Bseq,
        tma::TaskRequest::ALGORITHM_WSEQ => Algorithm::Wseq,
        tma::TaskRequest::ALGORITHM_RSEQ => Algorithm::Rseq,
        a => {
            return Err(err(
                "algorithm",
                format!("unknown value {a} (expected 0..=5)"),
            ))
        }
    };
    let mut options = Options {
        seed: req.seed as u64,
        ..Options::default()
    };
    options.objective = match req.objective {
        tma::TaskRequest::OBJECTIVE_DEFAULT | tma::TaskRequest::OBJECTIVE_TIME => Objective::Total,
        tma::TaskRequest::OBJECTIVE_DISTANCE => {
            options.metric = Some(Metric::Distance);
            Objective::Total
        }
        tma::TaskRequest::OBJECTIVE_MAKESPAN => Objective::Makespan,
        tma::TaskRequest::OBJECTIVE_ASYNC => Objective::Async,
        o => {
            return Err(err(
                "objective",
                format!("unknown value {o} (expected 0..=4)"),
            ))
        }
    };
    if req.objective == tma::TaskRequest::OBJECTIVE_TIME {
        options.metric = Some(Metric::Time);
    }
    options.balance = match req.balance {
        tma::TaskRequest::BALANCE_AUTO => BalanceRule::Auto,
        tma::TaskRequest::BALANCE_OFF => BalanceRule::Off,
        tma::TaskRequest::BALANCE_STRICT => BalanceRule::Strict,
        b => {
            return Err(err(
                "balance",
                format!("unknown value {b} (expected 0..=2)"),
            ))
        }
    };
    if req.max_iterations < 0 {
        return Err(err(
            "max_iterations",
            format!("{} is negative", req.max_iterations),
        ));
    }
    if req.max_iterations > 0 {
        options.limits.max_iterations = req.max_iterations as usize;
    }
    if !(req.time_limit_s.is_finite() && req.time_limit_s >= 0.0) {
        return Err(err(
            "time_limit_s",
            format!("{} is not a non-negative number", req.time_limit_s),
        ));
    }
    if req.time_limit_s > 0.0 {
        options.limits.max_wall_s = req.time_limit_s;
    }
    Ok(TaskSpec {
        request_id: id,
        pieces: req.pieces.clone(),
        algorithm,
        options,
    })
}

/// The pose every home node carries (the motion planner uses its home configuration).
fn identity_pose() -> tma::Pose {
    tma::Pose {
        position: [0.0; 3],
        quaternion: [1.0, 0.0, 0.0, 0.0],
    }
}

/// The estimate request for one arm: home, then pick and place of each piece ([`node_index`]).
pub fn estimate_request(
    utime: i64,
    request_id: i64,
    arm: &str,
    pieces: &[tma::Piece],
) -> tma::EstimateRequest {
    let mut nodes = vec![tma::Node {
        id: 0,
        kind: tma::Node::KIND_HOME,
        piece_id: -1,
        pose: identity_pose(),
    }];
    for (i, p) in pieces.iter().enumerate() {
        for (slot, kind, pose) in [
            (NodeSlot::Pick(i), tma::Node::KIND_PICK, &p.pick),
            (NodeSlot::Place(i), tma::Node::KIND_PLACE, &p.place),
        ] {
            nodes.push(tma::Node {
                id: node_index(slot) as i32,
                kind,
                piece_id: p.id,
                pose: pose.clone(),
            });
        }
    }
    tma::EstimateRequest {
        utime,
        request_id,
        arm: arm.into(),
        num_nodes: nodes.len() as i32,
        nodes,
    }
}

/// An estimate reply as matrices; negative entries are motions the arm cannot make.
pub fn matrices_from_estimate(est: &tma::Estimate, pieces: usize) -> Result<NodeMatrices, String> {
    if !est.error.is_empty() {
        return Err(format!(
            "motion planner {} refused the estimate request: {}",
            est.arm, est.error
        ));
    }
    let n = node_count(pieces);
    if est.num_nodes as usize != n
        || est.reach.len() != n
        || est.time_s.len() != n
        || est.distance_m.len() != n
    {
        return Err(format!(
            "motion planner {} answered for {} nodes, {n} were asked",
            est.arm, est.num_nodes
        ));
    }
    let opt = |m: &Vec<Vec<f64>>| -> Result<Vec<Vec<Option<f64>>>, String> {
        m.iter()
            .map(|row| {
                if row.len() != n {
                    return Err(format!(
                        "motion planner {}: a matrix row has {} entries, {n} expected",
                        est.arm,
                        row.len()
                    ));
                }
                Ok(row
                    .iter()
                    .map(|&x| (x.is_finite() && x >= 0.0).then_some(x))
                    .collect())
            })
            .collect()
    };
    Ok(NodeMatrices {
        arm: est.arm.clone(),
        reachable: est.reach.iter().map(|r| r.reachable).collect(),
        time_s: opt(&est.time_s)?,
        distance_m: opt(&est.distance_m)?,
    })
}

/// A sequence on `TMA_SEQUENCE`: per arm the piece ids, each piece's move
/// time (reaching it + its pick-and-place) and the return home.
pub fn sequence_message(
    utime: i64,
    request_id: i64,
    iteration: i32,
    kind: i8,
    seq: &Sequence,
    solve_ms: f64,
) -> tma::Sequence {
    let arms: Vec<tma::ArmSequence> = seq
        .arms
        .iter()
        .map(|a| {
            // Moves alternate: reach P_i, P_i → D_i, …, then D → H (when the arm works).
            let mut move_time_s = Vec::with_capacity(a.pieces.len());
            for pair in a.moves.chunks(2).take(a.pieces.len()) {
                move_time_s.push(pair.iter().map(|m| m.time_s).sum());
            }
            let home_time_s = if a.pieces.is_empty() {
                0.0
            } else {
                a.moves.last().map_or(0.0, |m| m.time_s)
            };
            tma::ArmSequence {
                arm: a.arm.clone(),
                num_pieces: a.pieces.len() as i32,
                piece_ids: a.pieces.iter().map(|&p| p as i32).collect(),
                move_time_s,
                home_time_s,
            }
        })
        .collect();
    tma::Sequence {
        utime,
        request_id,
        iteration,
        kind,
        num_arms: arms.len() as i32,
        arms,
        num_rounds: seq.rounds.len() as i32,
        estimated_total_s: seq.estimated_total_s,
        makespan_s: seq.makespan_s,
        solve_ms,
    }
}

/// The GMP's feedback on one candidate as the oracle's verdict: every
/// `conflicts` entry with its key, or (from a GMP that sends none) the first
/// collision's fields without one, which CR-BILP cuts as its sequence only;
/// with a positive finite `delayed_makespan_s`, those collisions as
/// [`CollisionVerdict::Delayed`].
pub fn verdict_from_feedback(fb: &tma::SequenceFeedback) -> CollisionVerdict {
    if !fb.error.is_empty() {
        return CollisionVerdict::Unavailable {
            reason: format!("global motion planner: {}", fb.error),
        };
    }
    if fb.collision_free {
        return CollisionVerdict::Free;
    }
    let collisions = if fb.conflicts.is_empty() {
        vec![Collision::unkeyed(
            fb.round.max(0) as usize,
            (fb.arm_a.clone(), fb.arm_b.clone()),
            fb.time_s,
            fb.min_distance_m,
            (fb.link_a.clone(), fb.link_b.clone()),
        )]
    } else {
        fb.conflicts.iter().map(collision_of).collect()
    };
    let m = fb.delayed_makespan_s;
    if m.is_finite() && m > 0.0 {
        CollisionVerdict::Delayed {
            collisions,
            makespan_s: m,
        }
    } else {
        CollisionVerdict::Collision(collisions)
    }
}

/// One `conflict_t` as a keyed collision. A piece id below 0 is "none"
/// (home, standing still); a conflict naming fewer than two motions, or a
/// condition on a piece below 0, keeps its record but loses its key
/// (CR-BILP then cuts only the sequence).
fn collision_of(c: &tma::Conflict) -> Collision {
    let id = |x: i32| u32::try_from(x).ok();
    let arm = |j: usize| c.motions.get(j).map(|m| m.arm.clone()).unwrap_or_default();
    // A dropped condition would widen the cut: a bad id drops the key.
    let keyed = c.motions.len() >= 2 && c.conditions.iter().all(|x| x.piece >= 0);
    Collision {
        round: c.round.max(0) as usize,
        arms: (arm(0), arm(1)),
        time_s: c.time_s,
        min_distance_m: c.min_distance_m,
        links: (c.link_a.clone(), c.link_b.clone()),
        motions: c
            .motions
            .iter()
            .filter(|_| keyed)
            .map(|m| RoundMotionKey {
                arm: m.arm.clone(),
                from: id(m.from_piece),
                piece: id(m.piece),
                home: m.home,
            })
            .collect(),
        context: c
            .conditions
            .iter()
            .filter(|_| keyed)
            .filter_map(|x| {
                id(x.piece).map(|piece| PieceCondition {
                    piece,
                    placed: x.placed,
                })
            })
            .collect(),
    }
}

/// A task status from the task planner.
pub fn status(
    utime: i64,
    request_id: i64,
    state: i8,
    message: &str,
    error: &str,
    plan: Option<&Plan>,
) -> tma::TaskStatus {
    tma::TaskStatus {
        utime,
        request_id,
        state,
        progress: if plan.is_some() { 0.3 } else { 0.0 },
        message: message.into(),
        error: error.into(),
        planning_ms: plan.map_or(0.0, |p| {
            p.timings.sequence_ms + p.timings.collision_check_ms
        }),
        executed_s: 0.0,
        pieces_placed: 0,
        pieces_total: plan.map_or(0, |p| {
            p.sequence.arms.iter().map(|a| a.pieces.len() as i32).sum()
        }),
        result_json: plan
            .and_then(|p| serde_json::to_string(p).ok())
            .unwrap_or_default(),
    }
}

#[cfg(test)]
#[path = "service_tests.rs"]
mod tests;
