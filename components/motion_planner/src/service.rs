//! The planner on the bus: LCM requests ↔ library calls, with no I/O here
//! (the binary does the transport), so every translation is unit-tested.
//!
//! * [`Service::estimate`]: `tma.estimate_request_t` → `tma.estimate_t`.
//! * [`Service::plan`]: `tma.plan_request_t` → `tma.plan_t`.
//!
//! Request ids are echoed. A malformed request (NaN or non-unit pose, sizes that
//! disagree, unknown kind, joints out of limits, duplicate node id, wrong arm
//! name) is answered with `error` naming the field, e.g.
//! `field `nodes[2].pose.quaternion`: not a unit quaternion (norm 0)`, and
//! empty arrays. A request naming the *other* arm is not answered at all
//! ([`Service::ignores`]). In estimates, unreachable entries are `-1`.
//! Trajectories are sent with `trajectory_id = 0` and `start_utime = 0`: the
//! global motion planner assigns both when it dispatches them.

use crate::error::PlanError;
use crate::planner::{Motion, MotionPlanner, NodeKind, NodeSpec};
use nalgebra::{Quaternion, Rotation3, UnitQuaternion, Vector3};
use std::collections::HashSet;
use std::time::Instant;
use tma_bus::runtime::now_utime;
use tma_cell::trajectory::{JointTrajectory, TrajectorySample};
use tma_cell::{Frame, JointVector, DOF};
use tma_lcmtypes::channels::ARMS;
use tma_lcmtypes::tma;

/// Most nodes accepted in one estimate request.
pub const MAX_NODES: usize = 256;
/// Most segments accepted in one plan request.
pub const MAX_SEGMENTS: usize = 256;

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

/// A world frame from a message pose; `field` names it in errors.
pub fn frame_from_pose(p: &tma::Pose, field: &str) -> Result<Frame, PlanError> {
    for (i, x) in p.position.iter().enumerate() {
        if !x.is_finite() {
            return Err(invalid(
                format!("{field}.position[{i}]"),
                format!("not finite ({x})"),
            ));
        }
    }
    for (i, x) in p.quaternion.iter().enumerate() {
        if !x.is_finite() {
            return Err(invalid(
                format!("{field}.quaternion[{i}]"),
                format!("not finite ({x})"),
            ));
        }
    }
    let [w, x, y, z] = p.quaternion;
    let norm = (w * w + x * x + y * y + z * z).sqrt();
    if (norm - 1.0).abs() > 1e-3 {
        return Err(invalid(
            format!("{field}.quaternion"),
            format!("not a unit quaternion (norm {norm})"),
        ));
    }
    let r = UnitQuaternion::from_quaternion(Quaternion::new(w, x, y, z))
        .to_rotation_matrix()
        .into_inner();
    Ok(Frame::new(r, Vector3::from(p.position)))
}

/// A message pose from a world frame. (Shepperd's closed form: the
/// iterative `UnitQuaternion::from_matrix` can miss half-turns such as the
/// top-down grasps, `Rz(yaw)·Rx(π)`.)
pub fn pose_from_frame(f: &Frame) -> tma::Pose {
    let q = UnitQuaternion::from_rotation_matrix(&Rotation3::from_matrix_unchecked(f.r));
    tma::Pose {
        position: [f.p.x, f.p.y, f.p.z],
        quaternion: [q.w, q.i, q.j, q.k],
    }
}

/// The message form of a trajectory of `arm` (`trajectory_id`, `start_utime` 0).
pub fn trajectory_to_msg(traj: &JointTrajectory, arm: &str) -> tma::JointTrajectory {
    let s = traj.samples();
    tma::JointTrajectory {
        utime: now_utime(),
        trajectory_id: 0,
        arm: arm.to_string(),
        start_utime: 0,
        num_points: s.len() as i32,
        num_joints: DOF as i32,
        time_s: s.iter().map(|x| x.t).collect(),
        position: s.iter().map(|x| x.q.to_vec()).collect(),
        velocity: s.iter().map(|x| x.qd.to_vec()).collect(),
    }
}

/// A trajectory from its message form; `field` names it in errors.
pub fn trajectory_from_msg(
    m: &tma::JointTrajectory,
    field: &str,
) -> Result<JointTrajectory, PlanError> {
    if m.num_joints != DOF as i32 {
        return Err(invalid(
            format!("{field}.num_joints"),
            format!("{} (expected {DOF})", m.num_joints),
        ));
    }
    let n = m.time_s.len();
    if m.num_points < 0
        || m.num_points as usize != n
        || m.position.len() != n
        || m.velocity.len() != n
    {
        return Err(invalid(
            format!("{field}.num_points"),
            "disagrees with the arrays",
        ));
    }
    let row = |v: &Vec<f64>, what: &str, i: usize| -> Result<JointVector, PlanError> {
        v.as_slice().try_into().map_err(|_| {
            invalid(
                format!("{field}.{what}[{i}]"),
                format!("{} values (expected {DOF})", v.len()),
            )
        })
    };
    let mut samples = Vec::with_capacity(n);
    for i in 0..n {
        samples.push(TrajectorySample {
            t: m.time_s[i],
            q: row(&m.position[i], "position", i)?,
            qd: row(&m.velocity[i], "velocity", i)?,
        });
    }
    JointTrajectory::new(samples).map_err(|e| invalid(field, e.to_string()))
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

    fn motions(&self, req: &tma::PlanRequest) -> Result<(JointVector, Vec<Motion>), PlanError> {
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
            let target = || frame_from_pose(&s.target, &format!("segments[{i}].target"));
            out.push(match s.kind {
                tma::MotionSegment::KIND_TO_PICK => Motion::ToPick(target()?),
                tma::MotionSegment::KIND_TO_PLACE => Motion::ToPlace(target()?),
                tma::MotionSegment::KIND_TO_HOME => Motion::ToHome,
                tma::MotionSegment::KIND_TO_JOINTS => Motion::ToJoints(joints(
                    &s.target_q,
                    &format!("segments[{i}].target_q"),
                    &self.planner,
                )?),
                k => {
                    return Err(invalid(
                        format!("segments[{i}].kind"),
                        format!(
                        "unknown kind {k} (expected 0 to pick, 1 to place, 2 to home, 3 to joints)"
                    ),
                    ))
                }
            });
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
            .and_then(|(start, motions)| self.planner.plan(&start, &motions))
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
