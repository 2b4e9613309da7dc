//! Differential inverse kinematics: straight-line Cartesian motion of the TCP
//! (the descend to a grasp and the lift from it) as a sequence of small QPs.
//!
//! At each waypoint the joint step `Δq` solves
//!
//! ```text
//! minimise   ½‖J(q)·Δq − e‖² + ½λ‖Δq‖²
//! subject to q_min + m ≤ q + Δq ≤ q_max − m      (joint position limits)
//!            |Δq_j| ≤ v_j · dt                    (joint velocity limits)
//! ```
//!
//! with `J` the geometric Jacobian of the TCP (world frame), `e` the 6-D error
//! (position, rotation vector) from the current TCP to the next point on the
//! line, `λ` a small damping, `m` the limit margin and `dt` the time step the
//! planner assumes per waypoint ([`crate::PlannerConfig::cartesian_dt_s`]). The
//! QP is solved with `clarabel` whenever a bound is active (when the unconstrained
//! minimiser is within the bounds it is the QP's solution, found by Cholesky). Targets are absolute points on the line, so the
//! first-order error of one step is corrected by the next; the last waypoint is
//! iterated to convergence and then replaced by the analytic IK solution
//! nearest to it, so a descend ends exactly at the IK of the grasp pose.

use crate::config::PlannerConfig;
use crate::error::{PlanError, Result};
use clarabel::algebra::CscMatrix;
use clarabel::solver::{DefaultSettings, DefaultSolver, IPSolver, SolverStatus, SupportedConeT};
use nalgebra::{Matrix3, SMatrix, SVector, Vector3};
use tma_cell::ik::joint_distance;
use tma_cell::{Arm, Frame, JointVector, DOF};

/// The 6×7 geometric Jacobian of the TCP: rows linear (m/rad) then angular velocity.
pub type Jacobian = SMatrix<f64, 6, DOF>;

/// The TCP's world pose and geometric Jacobian at `q`.
pub fn jacobian(arm: &Arm, q: &JointVector) -> (Frame, Jacobian) {
    let frames = arm.fk(q);
    let tcp = *frames.tcp();
    let mut j = Jacobian::zeros();
    for k in 0..DOF {
        let f = &frames.0[k + 1];
        let z = f.z_axis();
        let lin = z.cross(&(tcp.p - f.p));
        for r in 0..3 {
            j[(r, k)] = lin[r];
            j[(r + 3, k)] = z[r];
        }
    }
    (tcp, j)
}

/// Position and rotation-vector error from `from` to `to`, world frame.
pub fn pose_error(from: &Frame, to: &Frame) -> SVector<f64, 6> {
    let dp = to.p - from.p;
    let w = rotation_vector(&(to.r * from.r.transpose()));
    SVector::<f64, 6>::new(dp.x, dp.y, dp.z, w.x, w.y, w.z)
}

/// The rotation vector (axis × angle) of rotation matrix `r`, precise for small
/// angles (from the skew part, not from `acos` of the trace).
pub fn rotation_vector(r: &Matrix3<f64>) -> Vector3<f64> {
    let v = 0.5
        * Vector3::new(
            r[(2, 1)] - r[(1, 2)],
            r[(0, 2)] - r[(2, 0)],
            r[(1, 0)] - r[(0, 1)],
        );
    let s = v.norm();
    let c = 0.5 * (r.trace() - 1.0);
    let angle = s.atan2(c);
    if s < 1e-12 {
        if c > 0.0 {
            return v;
        }
        // Half a turn: the axis is the column of R + I with the largest norm.
        let m = r + Matrix3::identity();
        let col = (0..3)
            .map(|i| m.column(i).into_owned())
            .max_by(|a, b| a.norm().total_cmp(&b.norm()))
            .unwrap_or_else(Vector3::x);
        return col.normalize() * angle;
    }
    v * (angle / s)
}

const DAMPING: f64 = 1e-6;
/// Iterations allowed at the final waypoint to converge.
const FINAL_ITERATIONS: usize = 4;
/// Convergence threshold at the final waypoint (m and rad).
const FINAL_TOLERANCE: f64 = 1e-9;

/// One QP step from `q` towards `target`; returns the new configuration.
fn step(arm: &Arm, q: &JointVector, target: &Frame, cfg: &PlannerConfig) -> Result<JointVector> {
    let (tcp, j) = jacobian(arm, q);
    let e = pose_error(&tcp, target);
    let h = j.transpose() * j + SMatrix::<f64, DOF, DOF>::identity() * DAMPING;
    let g = -(j.transpose() * e);
    let mut b = vec![0.0; 2 * DOF];
    let m = cfg.joint_limit_margin_rad;
    for k in 0..DOF {
        let jt = &arm.model.joints[k];
        let v = jt.velocity * cfg.cartesian_dt_s;
        let hi = (jt.upper - m - q[k]).min(v).max(0.0);
        let lo = (jt.lower + m - q[k]).max(-v).min(0.0);
        b[k] = hi;
        b[DOF + k] = -lo;
    }
    // The objective is strictly convex: when its unconstrained minimiser is within
    // the bounds it is the QP's solution, and the interior-point solve is skipped.
    if let Some(chol) = h.cholesky() {
        let x = chol.solve(&-g);
        if (0..DOF).all(|k| x[k] <= b[k] && -x[k] <= b[DOF + k]) {
            return Ok(std::array::from_fn(|k| q[k] + x[k]));
        }
    }
    // Upper triangle of H, column by column.
    let mut colptr = vec![0usize];
    let (mut rows, mut vals) = (Vec::with_capacity(28), Vec::with_capacity(28));
    for c in 0..DOF {
        for r in 0..=c {
            rows.push(r);
            vals.push(h[(r, c)]);
        }
        colptr.push(rows.len());
    }
    let p = CscMatrix::new(DOF, DOF, colptr, rows, vals);
    // [I; -I] Δq + s = [hi; -lo], s ≥ 0.
    let a = CscMatrix::new(
        2 * DOF,
        DOF,
        (0..=DOF).map(|c| 2 * c).collect(),
        (0..DOF).flat_map(|c| [c, DOF + c]).collect(),
        (0..DOF).flat_map(|_| [1.0, -1.0]).collect(),
    );
    let settings = DefaultSettings {
        verbose: false,
        max_iter: 60,
        ..DefaultSettings::default()
    };
    let cones = [SupportedConeT::NonnegativeConeT(2 * DOF)];
    let mut solver =
        DefaultSolver::new(&p, g.as_slice(), &a, &b, &cones, settings).map_err(|e| {
            PlanError::Trajectory {
                message: format!("differential-IK QP setup: {e}"),
            }
        })?;
    solver.solve();
    match solver.solution.status {
        SolverStatus::Solved | SolverStatus::AlmostSolved => {}
        other => {
            return Err(PlanError::Trajectory {
                message: format!("differential-IK QP: {other:?}"),
            });
        }
    }
    let x = &solver.solution.x;
    Ok(std::array::from_fn(|k| {
        let jt = &arm.model.joints[k];
        (q[k] + x[k]).clamp(jt.lower, jt.upper)
    }))
}

/// Joint waypoints moving the TCP from its pose at `q_start` in a straight line
/// to position `to` (orientation held at `to_r`), one waypoint per
/// `cfg.cartesian_step_m`. Fails with [`PlanError::Cartesian`] when the TCP
/// leaves the line by more than `cfg.cartesian_tolerance_m` (joint position or
/// velocity limits stop it).
pub fn straight_line(
    arm: &Arm,
    q_start: &JointVector,
    to: &Vector3<f64>,
    to_r: &Matrix3<f64>,
    what: &'static str,
    cfg: &PlannerConfig,
) -> Result<Vec<JointVector>> {
    let from = arm.fk_tcp(q_start);
    let length = (to - from.p).norm();
    let n = ((length / cfg.cartesian_step_m - 1e-6).ceil() as usize).max(1);
    let mut out = Vec::with_capacity(n + 1);
    out.push(*q_start);
    let mut q = *q_start;
    let fail = |k: usize, reason: String| PlanError::Cartesian {
        what,
        progress_m: length * k as f64 / n as f64,
        length_m: length,
        reason,
    };
    for k in 1..=n {
        let s = k as f64 / n as f64;
        let target = Frame::new(*to_r, from.p + (to - from.p) * s);
        q = step(arm, &q, &target, cfg).map_err(|e| fail(k - 1, e.to_string()))?;
        if k == n {
            for _ in 0..FINAL_ITERATIONS {
                let (dp, da) = arm.fk_tcp(&q).error_to(&target);
                if dp < FINAL_TOLERANCE && da < FINAL_TOLERANCE {
                    break;
                }
                // Near convergence the QP may stall numerically; what it has is then kept
                // (and checked against the tolerance below).
                match step(arm, &q, &target, cfg) {
                    Ok(next) => q = next,
                    Err(_) => break,
                }
            }
            // Snap to the analytic IK solution nearest the converged configuration.
            let local = arm.base.inverse().compose(&target);
            if let Ok(sol) = arm.model.ik_nearest(&local, &q) {
                if joint_distance(&sol.q, &q) < 1e-3 {
                    q = sol.q;
                }
            }
        }
        let (dp, da) = arm.fk_tcp(&q).error_to(&target);
        if dp > cfg.cartesian_tolerance_m || da > 10.0 * cfg.cartesian_tolerance_m {
            return Err(fail(
                k,
                format!("TCP {dp:.4} m / {da:.4} rad off the line (joint limits)"),
            ));
        }
        out.push(q);
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::test_cell::cell;

    #[test]
    fn jacobian_matches_finite_differences() {
        let arm = &cell().arms[0];
        let q = [0.3, 0.5, -0.2, -1.2, 0.4, 1.0, 0.2];
        let (tcp, j) = jacobian(arm, &q);
        for k in 0..DOF {
            let mut q2 = q;
            q2[k] += 1e-7;
            let e = pose_error(&tcp, &arm.fk_tcp(&q2)) / 1e-7;
            for r in 0..6 {
                assert!(
                    (e[r] - j[(r, k)]).abs() < 1e-5,
                    "row {r} col {k}: {} vs {}",
                    e[r],
                    j[(r, k)]
                );
            }
        }
    }

    #[test]
    fn straight_line_descends_within_tolerance_and_ends_at_ik() {
        let c = cell();
        let arm = &c.arms[0];
        let above = c.approach_pose(-0.05, 0.05, 0.4);
        let Ok(start) = c.reach(arm, &above, &arm.home) else {
            panic!("approach unreachable")
        };
        let grasp = c.grasp_pose(-0.05, 0.05, 0.4);
        let path = straight_line(
            arm,
            &start.q,
            &grasp.p,
            &grasp.r,
            "descend",
            &PlannerConfig::from_cell(c),
        );
        let path = path.map_err(|e| e.to_string());
        let Ok(path) = path else { panic!("{path:?}") };
        assert_eq!(path.len(), 11);
        for (i, q) in path.iter().enumerate() {
            let p = arm.fk_tcp(q).p;
            let off = ((p - grasp.p).xy()).norm();
            assert!(off < 1e-3, "waypoint {i}: {off} m off the vertical line");
            assert!(arm.model.within_limits(q));
        }
        let Some(end) = path.last() else { return };
        let (dp, da) = arm.fk_tcp(end).error_to(&grasp);
        assert!(dp < 1e-9 && da < 1e-9, "{dp} {da}");
    }

    #[test]
    fn a_line_out_of_reach_fails_with_progress() {
        let c = cell();
        let arm = &c.arms[0];
        let start = arm.home;
        let r = arm.fk_tcp(&start).r;
        let far = Vector3::new(1.5, 0.0, 0.3);
        let e = straight_line(arm, &start, &far, &r, "lift", &PlannerConfig::from_cell(c));
        assert!(
            matches!(e, Err(PlanError::Cartesian { what: "lift", progress_m, .. }) if progress_m > 0.1),
            "{e:?}"
        );
    }

    #[test]
    fn active_velocity_bounds_clip_each_step() {
        let c = cell();
        let arm = &c.arms[0];
        let cfg = PlannerConfig {
            cartesian_dt_s: 0.002,
            ..PlannerConfig::from_cell(c)
        };
        let mut target = arm.fk_tcp(&arm.home);
        target.p.z -= 0.05;
        let Ok(q) = step(arm, &arm.home, &target, &cfg) else {
            panic!("QP failed")
        };
        let bound: Vec<f64> = arm
            .model
            .joints
            .iter()
            .map(|j| j.velocity * cfg.cartesian_dt_s)
            .collect();
        let moved: Vec<f64> = (0..DOF).map(|k| (q[k] - arm.home[k]).abs()).collect();
        assert!(
            (0..DOF).all(|k| moved[k] <= bound[k] * (1.0 + 1e-6)),
            "{moved:?} vs {bound:?}"
        );
        assert!(
            (0..DOF).any(|k| moved[k] >= bound[k] * 0.99),
            "some bound is active: {moved:?}"
        );
        let before = arm.fk_tcp(&arm.home).error_to(&target).0;
        let after = arm.fk_tcp(&q).error_to(&target).0;
        assert!(after < before, "{after} < {before}");
    }
}
