//! Kinematic bounds of one arm over a time window of its trajectory: exact
//! per-joint speed and acceleration maxima of the cubic Hermite pieces, and
//! from them bounds on the speed and acceleration of any point of the arm.
//!
//! A point `p` moved by revolute joints `j` (axis `z_j` through `o_j`, both
//! carried by the joints before `j`) has `ṗ = Σ q̇_j z_j × (p − o_j)` and
//! `p̈ = Σ q̈_j z_j×(p−o_j) + Σ q̇_j (ż_j×(p−o_j) + z_j×(ṗ−ȯ_j))`. With
//! `|p − o_j| ≤ R_j` ([`crate::ArmModel::motion_radii`]), `Ω = Σ|q̇_j|`,
//! `V = Σ|q̇_j| R_j`, `|ż_j| ≤ Ω` and `|ṗ − ȯ_j| ≤ Ω R_j + V`:
//! `|ṗ| ≤ V` and `|p̈| ≤ Σ|q̈_j| R_j + 3 Ω V`.

use crate::arm_model::{JointVector, DOF};
use crate::hermite::HermiteSegment;
use crate::trajectory::JointTrajectory;

/// Largest `|q̇_j|` and `|q̈_j|` of each joint over `[t0, t1]` (exact for the
/// Hermite interpolation; zero where the trajectory holds still).
pub fn joint_bounds(traj: &JointTrajectory, t0: f64, t1: f64) -> (JointVector, JointVector) {
    let mut qd = [0.0f64; DOF];
    let mut qdd = [0.0f64; DOF];
    let samples = traj.samples();
    // First segment that can overlap [t0, t1].
    let first = samples.partition_point(|s| s.t <= t0).saturating_sub(1);
    for w in samples[first..].windows(2) {
        let (a, b) = (&w[0], &w[1]);
        if a.t >= t1 {
            break;
        }
        if b.t <= t0 {
            continue;
        }
        let h = b.t - a.t;
        let s0 = ((t0 - a.t) / h).clamp(0.0, 1.0);
        let s1 = ((t1 - a.t) / h).clamp(0.0, 1.0);
        for k in 0..DOF {
            // Speed: the window's ends or the vertex; acceleration: linear in s.
            let seg = HermiteSegment::new(h, a.q[k], a.qd[k], b.q[k], b.qd[k]);
            let ends = seg.velocity_at(s0).abs().max(seg.velocity_at(s1).abs());
            qd[k] = qd[k].max(seg.max_speed(s0, s1, ends));
            let acc = seg
                .acceleration_at(s0)
                .abs()
                .max(seg.acceleration_at(s1).abs());
            qdd[k] = qdd[k].max(acc);
        }
    }
    (qd, qdd)
}

/// Bounds on any point of an arm over a window: speed `V` and acceleration `A`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PointBounds {
    /// m/s.
    pub speed: f64,
    /// m/s².
    pub acceleration: f64,
}

/// [`PointBounds`] over `[t0, t1]` for motion radii `radii` (see the module docs).
pub fn point_bounds(traj: &JointTrajectory, radii: &JointVector, t0: f64, t1: f64) -> PointBounds {
    let (qd, qdd) = joint_bounds(traj, t0, t1);
    let omega: f64 = qd.iter().sum();
    let speed: f64 = (0..DOF).map(|k| qd[k] * radii[k]).sum();
    let acc: f64 = (0..DOF).map(|k| qdd[k] * radii[k]).sum();
    PointBounds {
        speed,
        acceleration: acc + 3.0 * omega * speed,
    }
}
