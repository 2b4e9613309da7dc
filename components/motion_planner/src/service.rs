//! The planner on the bus: LCM requests ↔ library calls, with no I/O here
//! (the binary does the transport), so every translation is unit-tested.
//!
//! * [`Service::estimate`]: `tma.estimate_request_t` → `tma.estimate_t`.
//! * [`Service::plan`]: `tma.plan_request_t` → `tma.plan_t`.
//!
//! The message ↔ type conversions are `tma_wire`'s ([`tma_wire::convert`]
//! for poses and trajectories, [`tma_wire::motion`] for the segments), shared
//! with the global motion planner.
//!
//! Request ids are echoed. A malformed request (NaN or non-unit pose, sizes that
//! disagree, unknown kind, joints out of limits, duplicate node id, wrong arm
//! name) is answered with `error` naming the field, e.g.
//! `field `nodes[2].pose.quaternion`: not a unit quaternion (norm 0)`, and
//! empty arrays. A request naming the *other* arm is not answered at all
//! ([`Service::ignores`]). In estimates, unreachable entries are `-1`.
//! Trajectories are sent with `trajectory_id = 0` and `start_utime = 0`: the
//! global motion planner assigns both when it dispatches them.

use crate::clearance::Scene;
use crate::error::PlanError;
use crate::planner::{Motion, MotionPlanner, NodeKind, NodeSpec};
use std::collections::HashSet;
use std::time::Instant;
use tma_bus::runtime::now_utime;
use tma_cell::{JointVector, DOF};
use tma_lcmtypes::channels::ARMS;
use tma_lcmtypes::tma;
use tma_wire::convert::{frame_from_pose, trajectory_to_msg};
use tma_wire::motion::{motion_from_segment, scene_from_segment};

/// Most nodes accepted in one estimate request.
pub const MAX_NODES: usize = 256;
/// Most segments accepted in one plan request.
pub const MAX_SEGMENTS: usize = 256;
/// Most obstacles one segment may list.
pub const MAX_OBSTACLES: usize = 256;

/// One arm's planner behind its messages.
#[derive(Clone, Debug)]
pub struct Service {
    planner: MotionPlanner,
    arm: String,
}

fn invalid(field: impl Into<String>, reason: impl Into<String>) -> PlanError {
    PlanError::InvalidInput {
        field: field.into(),
        reason: reason.into(),
    }
}

fn joints(q: &[f64; DOF], field: &str, planner: &MotionPlanner) -> Result<JointVector, PlanError> {
    for (i, x) in q.iter().enumerate() {
        if !x.is_finite() {
            return Err(invalid(
                format!("{field}[{i}]"),
                format!("not finite ({x})"),
            ));
        }
    }
    for (i, (j, x)) in planner.arm().model.joints.iter().zip(q).enumerate() {
        if !(j.lower..=j.upper).contains(x) {
            return Err(invalid(
                format!("{field}[{i}]"),
                format!(
                    "{x} rad is outside [{}, {}] of {}",
                    j.lower, j.upper, j.name
                ),
            ));
        }
    }
    Ok(*q)
}

impl Service {
    /// Serves `planner`'s arm.
    pub fn new(planner: MotionPlanner) -> Service {
        let arm = planner.arm().name.clone();
        Service { planner, arm }
    }

    /// The arm served.
    pub fn arm(&self) -> &str {
        &self.arm
    }

    /// The planner.
    pub fn planner(&mut self) -> &mut MotionPlanner {
        &mut self.planner
    }

    /// Whether a request naming `arm` is for another of the cell's arms and
    /// must be left unanswered.
    pub fn ignores(&self, arm: &str) -> bool {
        arm != self.arm
            && (ARMS.contains(&arm) || self.planner.cell().arms.iter().any(|a| a.name == arm))
    }

    fn check_arm(&self, arm: &str) -> Result<(), PlanError> {
        if arm == self.arm {
            Ok(())
        } else {
            Err(invalid(
                "arm",
                format!("`{arm}` (this is the `{}` planner)", self.arm),
            ))
        }
    }

    fn nodes(&self, req: &tma::EstimateRequest) -> Result<Vec<NodeSpec>, PlanError> {
        self.check_arm(&req.arm)?;
        if req.num_nodes < 0 || req.num_nodes as usize != req.nodes.len() {
            return Err(invalid(
                "num_nodes",
                format!("{} but {} nodes", req.num_nodes, req.nodes.len()),
            ));
        }
        if req.nodes.len() > MAX_NODES {
            return Err(invalid(
                "num_nodes",
                format!("{} (at most {MAX_NODES})", req.nodes.len()),
            ));
        }
        let mut ids = HashSet::new();
        let mut out = Vec::with_capacity(req.nodes.len());
        for (i, n) in req.nodes.iter().enumerate() {
            if !ids.insert(n.id) {
                return Err(invalid(
                    format!("nodes[{i}].id"),
                    format!("{} appears twice", n.id),
                ));
            }
            let kind = match n.kind {
                tma::Node::KIND_HOME => NodeKind::Home,
                tma::Node::KIND_PICK => NodeKind::Pick,
                tma::Node::KIND_PLACE => NodeKind::Place,
                k => {
                    return Err(invalid(
                        format!("nodes[{i}].kind"),
                        format!("unknown kind {k} (expected 0 home, 1 pick, 2 place)"),
                    ))
                }
            };
            let pose = frame_from_pose(&n.pose, &format!("nodes[{i}].pose"))?;
            out.push(NodeSpec { kind, pose });
        }
        Ok(out)
    }

    /// Answers an estimate request (see the module docs).
    pub fn estimate(&mut self, req: &tma::EstimateRequest) -> tma::Estimate {
        let began = Instant::now();
        let mut reply = tma::Estimate {
            utime: 0,
            request_id: req.request_id,
            arm: self.arm.clone(),
            ..Default::default()
        };
        match self.nodes(req) {
            Err(e) => reply.error = e.to_string(),
            Ok(nodes) => {
                let est = self.planner.estimate(&nodes);
                let n = nodes.len();
                reply.num_nodes = n as i32;
                reply.reach = est
                    .reach
                    .iter()
                    .map(|r| tma::NodeReach {
                        reachable: r.is_ok(),
                        reason: r.as_ref().err().map(|e| e.to_string()).unwrap_or_default(),
                    })
                    .collect();
                reply.time_s = est
                    .time_s
                    .iter()
                    .map(|row| row.iter().map(|x| x.unwrap_or(-1.0)).collect())
                    .collect();
                reply.distance_m = est.distance_m.clone();
            }
        }
        reply.compute_ms = began.elapsed().as_secs_f64() * 1e3;
        reply.utime = now_utime();
        reply
    }

    fn motions(
        &self,
        req: &tma::PlanRequest,
    ) -> Result<(JointVector, Vec<(Motion, Scene)>), PlanError> {
        self.check_arm(&req.arm)?;
        if req.num_segments < 0 || req.num_segments as usize != req.segments.len() {
            return Err(invalid(
                "num_segments",
                format!("{} but {} segments", req.num_segments, req.segments.len()),
            ));
        }
        if req.segments.len() > MAX_SEGMENTS {
            return Err(invalid(
                "num_segments",
                format!("{} (at most {MAX_SEGMENTS})", req.segments.len()),
            ));
        }
        let start = joints(&req.start_q, "start_q", &self.planner)?;
        let mut out = Vec::with_capacity(req.segments.len());
        for (i, s) in req.segments.iter().enumerate() {
            let field = format!("segments[{i}]");
            let motion = motion_from_segment(s, &field)?;
            if let Motion::ToJoints(q) = &motion {
                joints(q, &format!("{field}.target_q"), &self.planner)?;
            }
            if s.obstacles.len() > MAX_OBSTACLES {
                return Err(invalid(
                    format!("{field}.num_obstacles"),
                    format!("{} (at most {MAX_OBSTACLES})", s.obstacles.len()),
                ));
            }
            out.push((motion, scene_from_segment(s, &field)?));
        }
        Ok((start, out))
    }

    /// Answers a plan request (see the module docs).
    pub fn plan(&mut self, req: &tma::PlanRequest) -> tma::Plan {
        let began = Instant::now();
        let mut reply = tma::Plan {
            utime: 0,
            request_id: req.request_id,
            arm: self.arm.clone(),
            ..Default::default()
        };
        match self
            .motions(req)
            .and_then(|(start, motions)| self.planner.plan_in(&start, &motions))
        {
            Err(e) => reply.error = e.to_string(),
            Ok(trajs) => {
                reply.num_segments = trajs.len() as i32;
                reply.segments = trajs
                    .iter()
                    .map(|t| trajectory_to_msg(t, &self.arm))
                    .collect();
            }
        }
        reply.planning_ms = began.elapsed().as_secs_f64() * 1e3;
        reply.utime = now_utime();
        reply
    }
}

#[cfg(test)]
#[path = "service_tests.rs"]
mod tests;
