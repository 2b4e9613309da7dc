//! Message ↔ type conversions every process shares: poses (`tma.pose_t` ↔
//! [`Frame`]) and joint trajectories (`tma.joint_trajectory_t` ↔
//! [`JointTrajectory`]).
//!
//! A message that does not convert is a [`FieldError`] naming the field
//! (`segments[0].num_points`), so an error reply tells the sender what to
//! fix. Trajectories are sent with `trajectory_id = 0` and `start_utime = 0`:
//! the global motion planner assigns both when it dispatches them.

use nalgebra::{Quaternion, Rotation3, UnitQuaternion, Vector3};
use tma_bus::runtime::now_utime;
use tma_cell::trajectory::{JointTrajectory, TrajectorySample};
use tma_cell::{Frame, JointVector, DOF};
use tma_lcmtypes::tma;

/// A message field that does not convert: which field, and what is wrong.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
#[error("field `{field}`: {reason}")]
pub struct FieldError {
    /// Dotted path of the field in the message, e.g. `segments[1].target.position[2]`.
    pub field: String,
    /// What is wrong with it.
    pub reason: String,
}

impl FieldError {
    /// The error of `field`, with `reason`.
    pub fn new(field: impl Into<String>, reason: impl Into<String>) -> FieldError {
        FieldError {
            field: field.into(),
            reason: reason.into(),
        }
    }
}

/// A world frame from a message pose (finite, unit quaternion `[w, x, y, z]`);
/// `field` names the pose in errors.
pub fn frame_from_pose(p: &tma::Pose, field: &str) -> Result<Frame, FieldError> {
    for (i, x) in p.position.iter().enumerate() {
        if !x.is_finite() {
            return Err(FieldError::new(
                format!("{field}.position[{i}]"),
                format!("not finite ({x})"),
            ));
        }
    }
    for (i, x) in p.quaternion.iter().enumerate() {
        if !x.is_finite() {
            return Err(FieldError::new(
                format!("{field}.quaternion[{i}]"),
                format!("not finite ({x})"),
            ));
        }
    }
    let [w, x, y, z] = p.quaternion;
    let norm = (w * w + x * x + y * y + z * z).sqrt();
    if (norm - 1.0).abs() > 1e-3 {
        return Err(FieldError::new(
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

/// The message form of a trajectory of `arm`, stamped now (`trajectory_id`
/// and `start_utime` 0).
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
        ..Default::default()
    }
}

/// A trajectory from its message form (sizes that agree, seven joints, a
/// valid [`JointTrajectory`]); `field` names it in errors.
pub fn trajectory_from_msg(
    m: &tma::JointTrajectory,
    field: &str,
) -> Result<JointTrajectory, FieldError> {
    if m.num_joints != DOF as i32 {
        return Err(FieldError::new(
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
        return Err(FieldError::new(
            format!("{field}.num_points"),
            "disagrees with the arrays",
        ));
    }
    let row = |v: &Vec<f64>, what: &str, i: usize| -> Result<JointVector, FieldError> {
        v.as_slice().try_into().map_err(|_| {
            FieldError::new(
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
    JointTrajectory::new(samples).map_err(|e| FieldError::new(field, e.to_string()))
}

#[cfg(test)]
mod tests {
    use super::*;

    use tma_cell::top_down;

    #[test]
    fn poses_round_trip_including_top_down_half_turns() {
        for yaw in [-3.0, -1.2, 0.0, 0.4, std::f64::consts::FRAC_PI_2, 3.1] {
            let f = top_down(0.1, -0.2, 0.3, yaw);
            let back = frame_from_pose(&pose_from_frame(&f), "p").expect("a unit quaternion");
            assert!(
                (back.r - f.r).norm() < 1e-12 && (back.p - f.p).norm() < 1e-15,
                "yaw {yaw}"
            );
        }
    }

    #[test]
    fn a_bad_pose_names_its_field() {
        let mut p = pose_from_frame(&top_down(0.0, 0.0, 0.0, 0.0));
        p.position[2] = f64::NAN;
        let e = frame_from_pose(&p, "nodes[3].pose").unwrap_err();
        assert_eq!(
            e.to_string(),
            "field `nodes[3].pose.position[2]`: not finite (NaN)"
        );
        p.position[2] = 0.0;
        p.quaternion = [0.0; 4];
        let e = frame_from_pose(&p, "t").unwrap_err();
        assert_eq!(e.field, "t.quaternion");
    }

    #[test]
    fn trajectories_round_trip_and_bad_sizes_name_the_field() {
        let q = |x: f64| [x; DOF];
        let t = JointTrajectory::new(vec![
            TrajectorySample {
                t: 0.0,
                q: q(0.0),
                qd: q(0.0),
            },
            TrajectorySample {
                t: 0.7,
                q: q(0.3),
                qd: q(0.1),
            },
            TrajectorySample {
                t: 1.5,
                q: q(0.5),
                qd: q(0.0),
            },
        ])
        .expect("a valid trajectory");
        let m = trajectory_to_msg(&t, "left");
        assert_eq!(
            (m.arm.as_str(), m.trajectory_id, m.start_utime),
            ("left", 0, 0)
        );
        assert!(m.utime > 0);
        let back = trajectory_from_msg(&m, "segments[0]").expect("converts back");
        assert_eq!(back.samples(), t.samples());
        let mut bad = m.clone();
        bad.num_points = 2;
        let e = trajectory_from_msg(&bad, "segments[0]").unwrap_err();
        assert_eq!(e.field, "segments[0].num_points");
        let mut bad = m;
        bad.position[1].pop();
        let e = trajectory_from_msg(&bad, "s").unwrap_err();
        assert_eq!(
            e.to_string(),
            "field `s.position[1]`: 6 values (expected 7)"
        );
    }
}
