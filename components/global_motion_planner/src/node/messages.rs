//! What the GMP process publishes, built from the library's results with no
//! I/O: [`feedback`] (`TMA_SEQUENCE_FEEDBACK` from a sequence's
//! [`Checked`] conflicts: the first collision through its bus form,
//! `From<&PredictedCollision>`, and every conflict as `conflict_t`,
//! `From<&Conflict>`),
//! [`execution_plan`] (`TMA_EXECUTION_PLAN`) and [`status`]
//! (`TMA_TASK_STATUS`); [`publish_logged`] sends one and logs a failure
//! instead of ending the node.

use crate::error::Result;
use crate::plan::motion::{GripperAction, Motion};
use crate::plan::ExecutionPlan;
use crate::strategy::Strategy;
use crate::verify::conflicts::{Checked, Conflict, RoundKey};
use crate::verify::PredictedCollision;
use tma_bus::runtime::now_utime;
use tma_bus::{BusError, Lcm};
use tma_lcmtypes::{tma, Message};
use tma_wire::convert::trajectory_to_msg;

/// Publishes `msg` on `channel`; a failure is logged (channel and error) and
/// returned, so the node goes on and the caller decides what it means.
pub fn publish_logged<M: Message>(
    lcm: &Lcm,
    channel: &str,
    msg: &M,
) -> std::result::Result<(), BusError> {
    lcm.publish(channel, msg).inspect_err(|e| {
        tracing::warn!(%channel, error = %e, "publish failed; going on");
    })
}

/// The bus form of a collision, `sequence_feedback_t`'s collision fields:
/// round, arms, links, time, and the distance **clamped at 0** — on the bus
/// `min_distance_m` is ≥ 0, while in process (a [`PredictedCollision`], the
/// TP's record of it, every report) it is negative when the capsules
/// overlap. The other fields are left at their defaults.
impl From<&PredictedCollision> for tma::SequenceFeedback {
    fn from(c: &PredictedCollision) -> Self {
        tma::SequenceFeedback {
            round: c.round as i32,
            arm_a: c.arms.0.clone(),
            arm_b: c.arms.1.clone(),
            link_a: c.links.0.clone(),
            link_b: c.links.1.clone(),
            time_s: c.time_s,
            min_distance_m: c.min_distance_m.max(0.0),
            ..Default::default()
        }
    }
}

/// The bus form of a piece id, `-1` for none (home, standing still).
fn piece_code(p: Option<crate::task::PieceId>) -> i32 {
    p.map_or(-1, |p| p as i32)
}

impl From<&RoundKey> for tma::RoundMotion {
    fn from(k: &RoundKey) -> Self {
        tma::RoundMotion {
            arm: k.arm.clone(),
            from_piece: piece_code(k.from),
            piece: piece_code(k.piece),
            home: k.home,
        }
    }
}

/// The bus form of a conflict: its round motions (arms in round plan
/// order, the colliding pair), its context as conditions, and its collision
/// (distance clamped at 0, as `From<&PredictedCollision>`).
impl From<&Conflict> for tma::Conflict {
    fn from(c: &Conflict) -> Self {
        let motions: Vec<tma::RoundMotion> = c.motions.iter().map(Into::into).collect();
        let conditions: Vec<tma::PieceCondition> = c
            .context
            .iter()
            .map(|s| tma::PieceCondition {
                piece: s.piece as i32,
                placed: s.placed,
            })
            .collect();
        let hit = &c.collision;
        tma::Conflict {
            round: hit.round as i32,
            num_motions: motions.len() as i32,
            motions,
            num_conditions: conditions.len() as i32,
            conditions,
            link_a: hit.links.0.clone(),
            link_b: hit.links.1.clone(),
            time_s: hit.time_s,
            min_distance_m: hit.min_distance_m.max(0.0),
        }
    }
}

/// The feedback on candidate `iteration` of `request_id`: the first
/// conflict's collision (or the closest approach when there is none), every
/// conflict and the delayed makespan under async, or `error` when
/// verification could not run.
pub fn feedback(
    request_id: i64,
    iteration: i32,
    checked: &Result<Checked>,
    check_ms: f64,
) -> tma::SequenceFeedback {
    let fb = match checked {
        Err(e) => tma::SequenceFeedback {
            round: -1,
            error: e.to_string(),
            ..Default::default()
        },
        Ok(c) => {
            let conflicts: Vec<tma::Conflict> = c.conflicts.iter().map(Into::into).collect();
            let first = match c.conflicts.first() {
                Some(first) => (&first.collision).into(),
                None => tma::SequenceFeedback {
                    round: -1,
                    collision_free: true,
                    min_distance_m: c.closest_m,
                    ..Default::default()
                },
            };
            tma::SequenceFeedback {
                num_conflicts: conflicts.len() as i32,
                conflicts,
                delayed_makespan_s: c.delayed_makespan_s.unwrap_or(0.0),
                ..first
            }
        }
    };
    tma::SequenceFeedback {
        utime: now_utime(),
        request_id,
        iteration,
        check_ms,
        ..fb
    }
}

/// A task-request error as feedback (the request is unknown or its sequence bad).
pub fn feedback_error(request_id: i64, iteration: i32, error: &str) -> tma::SequenceFeedback {
    tma::SequenceFeedback {
        utime: now_utime(),
        request_id,
        iteration,
        round: -1,
        error: error.to_string(),
        ..Default::default()
    }
}

/// The wire value of a strategy (`task_request_t.STRATEGY_*`).
pub fn strategy_code(s: Strategy) -> i8 {
    match s {
        Strategy::Sequential => tma::ExecutionPlan::STRATEGY_SEQUENTIAL,
        Strategy::Hybrid => tma::ExecutionPlan::STRATEGY_HYBRID,
        Strategy::Parallel => tma::ExecutionPlan::STRATEGY_PARALLEL,
        Strategy::Coordinated => tma::ExecutionPlan::STRATEGY_COORDINATED,
        Strategy::Async => tma::ExecutionPlan::STRATEGY_ASYNC,
    }
}

/// The plan as `TMA_EXECUTION_PLAN`: every segment (waits as `KIND_WAIT`
/// without a trajectory) and gripper event of both arms, sorted by start.
/// `round` is the arm's piece index (opens before the step). `start_utime`
/// is on the bridge clock (as the dispatched trajectories'), 0 when not executed.
pub fn execution_plan(
    request_id: i64,
    plan: &ExecutionPlan,
    start_utime: i64,
) -> tma::ExecutionPlan {
    let mut steps = Vec::new();
    for arm in &plan.arms {
        let round = |t: f64| {
            let opens = arm
                .gripper
                .iter()
                .filter(|e| e.action == GripperAction::Open && e.time_s < t - 1e-9);
            (opens.count() as i32)
                .min(arm.gripper.len() as i32 / 2 - 1)
                .max(0)
        };
        for s in &arm.segments {
            let (kind, piece_id) = match &s.motion {
                Motion::Wait { .. } => (tma::ExecutionStep::KIND_WAIT, -1),
                Motion::ToPick { piece } | Motion::ToPlace { piece } => {
                    (tma::ExecutionStep::KIND_TRAJECTORY, *piece as i32)
                }
                _ => (tma::ExecutionStep::KIND_TRAJECTORY, -1),
            };
            let trajectory = if kind == tma::ExecutionStep::KIND_TRAJECTORY {
                trajectory_to_msg(&s.trajectory, &arm.arm)
            } else {
                tma::JointTrajectory {
                    arm: arm.arm.clone(),
                    num_joints: 7,
                    ..Default::default()
                }
            };
            steps.push(tma::ExecutionStep {
                arm: arm.arm.clone(),
                kind,
                start_s: s.start_s,
                duration_s: s.trajectory.duration(),
                piece_id,
                round: round(s.start_s),
                trajectory,
            });
        }
        for e in &arm.gripper {
            steps.push(tma::ExecutionStep {
                arm: arm.arm.clone(),
                kind: match e.action {
                    GripperAction::Close => tma::ExecutionStep::KIND_GRIPPER_CLOSE,
                    GripperAction::Open => tma::ExecutionStep::KIND_GRIPPER_OPEN,
                },
                start_s: e.time_s,
                duration_s: 0.0,
                piece_id: e.piece as i32,
                round: round(e.time_s),
                trajectory: tma::JointTrajectory {
                    arm: arm.arm.clone(),
                    num_joints: 7,
                    ..Default::default()
                },
            });
        }
    }
    steps.sort_by(|a, b| a.start_s.total_cmp(&b.start_s));
    tma::ExecutionPlan {
        utime: now_utime(),
        request_id,
        strategy: strategy_code(plan.strategy),
        start_utime,
        makespan_s: plan.makespan_s(),
        num_steps: steps.len() as i32,
        steps,
    }
}

/// Progress of a task as the GMP reports it.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Progress {
    /// Planning so far, ms.
    pub planning_ms: f64,
    /// Executed so far, s of the bridge clock.
    pub executed_s: f64,
    /// Opens confirmed by the grippers.
    pub pieces_placed: i32,
    /// Pieces of the task.
    pub pieces_total: i32,
}

/// A `TMA_TASK_STATUS` of the GMP.
pub fn status(
    request_id: i64,
    state: i8,
    progress: f64,
    message: &str,
    error: &str,
    p: &Progress,
    result_json: &str,
) -> tma::TaskStatus {
    tma::TaskStatus {
        utime: now_utime(),
        request_id,
        state,
        progress,
        message: message.to_string(),
        error: error.to_string(),
        planning_ms: p.planning_ms,
        executed_s: p.executed_s,
        pieces_placed: p.pieces_placed,
        pieces_total: p.pieces_total,
        result_json: result_json.to_string(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::error::GmpError;
    use crate::verify::conflicts::PieceState;

    fn conflict(round: usize, distance: f64, context: Vec<PieceState>) -> Conflict {
        let key = |arm: &str, from, piece, home| RoundKey {
            arm: arm.into(),
            from,
            piece,
            home,
        };
        Conflict {
            collision: PredictedCollision {
                round,
                arms: ("left".into(), "right".into()),
                time_s: 2.5,
                min_distance_m: distance,
                links: ("link4".into(), "carried_piece".into()),
            },
            motions: [
                key("left", Some(3), Some(5), true),
                key("right", None, None, false),
            ],
            context,
        }
    }

    #[test]
    fn feedback_carries_every_conflict_the_first_collision_or_the_error() {
        let placed = PieceState {
            piece: 2,
            placed: true,
        };
        let checked = Checked {
            conflicts: vec![conflict(1, -0.03, vec![placed]), conflict(3, 0.01, vec![])],
            closest_m: 0.3,
            delayed_makespan_s: None,
        };
        let delayed = Checked {
            delayed_makespan_s: Some(48.5),
            ..checked.clone()
        };
        assert_eq!(feedback(7, 3, &Ok(delayed), 1.5).delayed_makespan_s, 48.5);
        let fb = feedback(7, 3, &Ok(checked), 1.5);
        assert_eq!(fb.delayed_makespan_s, 0.0, "not delayed");
        assert_eq!((fb.request_id, fb.iteration, fb.round), (7, 3, 1));
        assert!(!fb.collision_free && fb.error.is_empty());
        assert_eq!(
            (fb.arm_a.as_str(), fb.link_b.as_str()),
            ("left", "carried_piece")
        );
        assert_eq!((fb.time_s, fb.min_distance_m, fb.check_ms), (2.5, 0.0, 1.5));
        assert_eq!(fb.num_conflicts, 2);
        let rounds: Vec<i32> = fb.conflicts.iter().map(|c| c.round).collect();
        assert_eq!(rounds, vec![1, 3]);
        let c = &fb.conflicts[0];
        assert_eq!((c.num_motions, c.num_conditions), (2, 1));
        let m: Vec<_> = c
            .motions
            .iter()
            .map(|m| (m.arm.as_str(), m.from_piece, m.piece, m.home))
            .collect();
        assert_eq!(m, vec![("left", 3, 5, true), ("right", -1, -1, false)]);
        assert_eq!((c.conditions[0].piece, c.conditions[0].placed), (2, true));
        assert_eq!(
            (c.link_a.as_str(), c.time_s, c.min_distance_m),
            ("link4", 2.5, 0.0)
        );
        assert_eq!(
            (
                fb.conflicts[1].num_conditions,
                fb.conflicts[1].min_distance_m
            ),
            (0, 0.01)
        );
        // It encodes: every array's length matches its count.
        assert!(tma_lcmtypes::Message::encode(&fb).is_ok());

        let free = Checked {
            conflicts: vec![],
            closest_m: 0.2,
            delayed_makespan_s: None,
        };
        let fb = feedback(7, 4, &Ok(free), 1.0);
        assert!(fb.collision_free && fb.round == -1 && fb.min_distance_m == 0.2);
        assert_eq!((fb.num_conflicts, fb.conflicts.len()), (0, 0));

        let e = GmpError::Planning {
            arm: "left".into(),
            motion: "the motion home".into(),
            reason: "motion planner of arm left did not answer".into(),
        };
        let fb = feedback(7, 5, &Err(e), 0.0);
        assert!(
            !fb.collision_free && fb.error.contains("did not answer"),
            "{}",
            fb.error
        );
    }
}
