//! Analytic inverse kinematics of the iiwa over its arm angle.
//!
//! The iiwa is a spherical–revolute–spherical arm: joints 1–3 meet at the
//! shoulder `S`, joints 5–7 at the wrist `W`, joint 4 is the elbow. For a flange
//! pose, `W` is fixed, the elbow angle follows from `|SW|`, and the elbow `E`
//! may lie anywhere on a circle around `SW`: the *arm angle* ψ picks the point
//! (ψ = 0: the elbow in the vertical plane through `SW`, above it). For each ψ
//! there are eight solutions (elbow, shoulder and wrist signs, [`Branch`]);
//! joints 1–3 follow from the upper-arm frame, joints 5–7 from the wrist
//! rotation. Every returned solution is checked with forward kinematics.
//!
//! * [`ArmModel::ik_at`]: the solutions at one arm angle.
//! * [`ArmModel::ik_all`]: solutions over a grid of arm angles.
//! * [`ArmModel::ik_nearest`]: the solution nearest a seed configuration,
//!   refined over ψ.
//!
//! Poses are of the TCP, in the arm's base frame (see [`crate::Arm`] for world
//! poses and reachability with collision checks).

use crate::arm_model::{ArmModel, JointVector, DOF};
use crate::frame::Frame;
use nalgebra::{Matrix3, Vector3};
use std::f64::consts::{PI, TAU};

/// Tolerance of the FK check every solution passes.
pub const IK_TOLERANCE: f64 = 1e-9;

/// Sign choices of one IK solution.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct Branch {
    /// Sign of joint 4.
    pub elbow: bool,
    /// Sign of joint 2.
    pub shoulder: bool,
    /// Sign of joint 6.
    pub wrist: bool,
}

impl Branch {
    /// All eight branches.
    pub const ALL: [Branch; 8] = {
        let mut out = [Branch {
            elbow: false,
            shoulder: false,
            wrist: false,
        }; 8];
        let mut i = 0;
        while i < 8 {
            out[i] = Branch {
                elbow: i & 1 != 0,
                shoulder: i & 2 != 0,
                wrist: i & 4 != 0,
            };
            i += 1;
        }
        out
    };
}

/// One IK solution.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct IkSolution {
    /// Joint angles, rad, within limits.
    pub q: JointVector,
    /// Arm angle, rad.
    pub psi: f64,
    /// Branch.
    pub branch: Branch,
}

/// Why a pose has no IK solution (before any collision check).
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum IkFailure {
    /// The wrist centre is farther from (or nearer to) the shoulder than the arm allows.
    OutOfReach {
        /// Shoulder–wrist distance asked for, m.
        distance: f64,
        /// Smallest reachable, m (elbow at its limit).
        min: f64,
        /// Largest reachable, m (arm straight).
        max: f64,
    },
    /// Geometrically possible, but every solution breaks a joint limit.
    JointLimits,
}

impl std::fmt::Display for IkFailure {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            IkFailure::OutOfReach { distance, min, max } => {
                write!(f, "out of reach: shoulder–wrist {distance:.3} m, arm spans [{min:.3}, {max:.3}] m")
            }
            IkFailure::JointLimits => write!(f, "every IK solution breaks a joint limit"),
        }
    }
}

/// Geometry of the pose that does not depend on ψ.
struct Prepared {
    flange_r: Matrix3<f64>,
    w: Vector3<f64>,
    c4: f64,
    center: Vector3<f64>,
    radius: f64,
    n0: Vector3<f64>,
    n1: Vector3<f64>,
}

impl ArmModel {
    fn lengths(&self) -> (f64, f64, f64, f64) {
        let j = &self.joints;
        let d_bs = j[0].origin.p.z + j[1].origin.p.z;
        let d_se = j[2].origin.p.y + j[3].origin.p.z;
        let d_ew = j[4].origin.p.y + j[5].origin.p.z;
        let d_wf = j[6].origin.p.y + self.flange.p.z;
        (d_bs, d_se, d_ew, d_wf)
    }

    /// Shoulder–wrist distance range `[min, max]`, m, given joint 4's limits.
    pub fn reach_range(&self) -> (f64, f64) {
        let (_, d3, d5, _) = self.lengths();
        let q4 = self.joints[3]
            .upper
            .abs()
            .max(self.joints[3].lower.abs())
            .min(PI);
        (
            (d3 * d3 + d5 * d5 + 2.0 * d3 * d5 * q4.cos()).sqrt(),
            d3 + d5,
        )
    }

    fn prepare(&self, tcp: &Frame) -> Result<Prepared, IkFailure> {
        let (d_bs, d3, d5, d_wf) = self.lengths();
        let flange = tcp.compose(&self.tool.inverse());
        let wrist = flange.p - flange.z_axis() * d_wf;
        let w = wrist - Vector3::new(0.0, 0.0, d_bs);
        let len = w.norm();
        let (min, max) = self.reach_range();
        if len > max + 1e-12 || len < min - 1e-12 || len < 1e-9 {
            return Err(IkFailure::OutOfReach {
                distance: len,
                min,
                max,
            });
        }
        let c4 = ((len * len - d3 * d3 - d5 * d5) / (2.0 * d3 * d5)).clamp(-1.0, 1.0);
        let wn = w / len;
        let cos_a = ((d3 * d3 + len * len - d5 * d5) / (2.0 * d3 * len)).clamp(-1.0, 1.0);
        let center = wn * (d3 * cos_a);
        let radius = d3 * (1.0 - cos_a * cos_a).max(0.0).sqrt();
        let up = Vector3::z();
        let mut n0 = up - wn * up.dot(&wn);
        if n0.norm() < 1e-9 {
            n0 = Vector3::x() - wn * wn.x;
        }
        let n0 = n0.normalize();
        let n1 = wn.cross(&n0);
        Ok(Prepared {
            flange_r: flange.r,
            w,
            c4,
            center,
            radius,
            n0,
            n1,
        })
    }

    /// The solutions (up to eight) for TCP pose `tcp` (base frame) at arm angle `psi`,
    /// within joint limits. `seed` resolves the free angle at singularities.
    pub fn ik_at(
        &self,
        tcp: &Frame,
        psi: f64,
        seed: &JointVector,
    ) -> Result<Vec<IkSolution>, IkFailure> {
        let prep = self.prepare(tcp)?;
        let mut out = Vec::with_capacity(8);
        for branch in Branch::ALL {
            if let Some(q) = self.solve(&prep, psi, branch, seed) {
                if self.within_limits(&q) && self.verify(tcp, &q) {
                    out.push(IkSolution { q, psi, branch });
                }
            }
        }
        Ok(out)
    }

    /// Solutions over `steps` arm angles evenly spread over a full turn.
    /// `Err` when the pose is out of reach or no solution respects the limits.
    pub fn ik_all(
        &self,
        tcp: &Frame,
        steps: usize,
        seed: &JointVector,
    ) -> Result<Vec<IkSolution>, IkFailure> {
        let prep = self.prepare(tcp)?;
        let mut out = Vec::new();
        for i in 0..steps.max(1) {
            let psi = -PI + TAU * i as f64 / steps.max(1) as f64;
            for branch in Branch::ALL {
                if let Some(q) = self.solve(&prep, psi, branch, seed) {
                    if self.within_limits(&q) && self.verify(tcp, &q) {
                        out.push(IkSolution { q, psi, branch });
                    }
                }
            }
        }
        if out.is_empty() {
            return Err(IkFailure::JointLimits);
        }
        Ok(out)
    }

    /// The solution nearest `seed` (Euclidean in joint space): candidates at the
    /// seed's own arm angle (its elbow projected on this pose's elbow circle) and on
    /// a 24-step grid over ψ, all branches, then a golden-section refinement of ψ on
    /// the best branch. When the coarse grid finds nothing within limits, a
    /// 1440-step grid (0.25°) is tried before reporting [`IkFailure::JointLimits`].
    pub fn ik_nearest(&self, tcp: &Frame, seed: &JointVector) -> Result<IkSolution, IkFailure> {
        let prep = self.prepare(tcp)?;
        let dist = |q: &JointVector| {
            q.iter()
                .zip(seed)
                .map(|(a, b)| (a - b) * (a - b))
                .sum::<f64>()
        };
        let eval = |psi: f64, branch: Branch| -> Option<(f64, IkSolution)> {
            let q = self.solve(&prep, psi, branch, seed)?;
            self.within_limits(&q)
                .then(|| (dist(&q), IkSolution { q, psi, branch }))
        };
        let mut best: Option<(f64, IkSolution)> = None;
        let consider = |psi: f64, best: &mut Option<(f64, IkSolution)>| {
            for branch in Branch::ALL {
                if let Some(c) = eval(psi, branch) {
                    if best.as_ref().is_none_or(|b| c.0 < b.0) {
                        *best = Some(c);
                    }
                }
            }
        };
        let seed_elbow = self.fk(&Frame::IDENTITY, seed).0[4].p
            - Vector3::new(0.0, 0.0, self.lengths().0)
            - prep.center;
        consider(
            seed_elbow.dot(&prep.n1).atan2(seed_elbow.dot(&prep.n0)),
            &mut best,
        );
        let mut step = TAU / 24.0;
        for steps in [24usize, 1440] {
            step = TAU / steps as f64;
            for i in 0..steps {
                consider(-PI + step * i as f64, &mut best);
            }
            if best.is_some() {
                break;
            }
        }
        let Some((mut best_d, mut sol)) = best else {
            return Err(IkFailure::JointLimits);
        };
        // Golden-section search over ψ within one grid step on each side.
        let score = |psi: f64| eval(psi, sol.branch).map_or(f64::INFINITY, |c| c.0);
        let g = 0.5 * (5f64.sqrt() - 1.0);
        let (mut lo, mut hi) = (sol.psi - step, sol.psi + step);
        let mut x1 = hi - g * (hi - lo);
        let mut x2 = lo + g * (hi - lo);
        let mut f1 = score(x1);
        let mut f2 = score(x2);
        for _ in 0..32 {
            if f1 < f2 {
                hi = x2;
                x2 = x1;
                f2 = f1;
                x1 = hi - g * (hi - lo);
                f1 = score(x1);
            } else {
                lo = x1;
                x1 = x2;
                f1 = f2;
                x2 = lo + g * (hi - lo);
                f2 = score(x2);
            }
        }
        for psi in [x1, x2] {
            if let Some((d, c)) = eval(psi, sol.branch) {
                if d < best_d {
                    (best_d, sol) = (d, c);
                }
            }
        }
        if self.verify(tcp, &sol.q) {
            Ok(sol)
        } else {
            Err(IkFailure::JointLimits)
        }
    }

    /// The arm angle ψ of configuration `q` (the inverse of the elbow-circle
    /// parameterisation used by IK); `None` when the arm is straight.
    pub fn arm_angle(&self, q: &JointVector) -> Option<f64> {
        let f = self.fk(&Frame::IDENTITY, q);
        let p = self.prepare(f.tcp()).ok()?;
        let e = f.0[4].p - f.0[2].p - p.center;
        (p.radius > 1e-9).then(|| e.dot(&p.n1).atan2(e.dot(&p.n0)))
    }

    fn verify(&self, tcp: &Frame, q: &JointVector) -> bool {
        let (dp, da) = self.fk_tcp(&Frame::IDENTITY, q).error_to(tcp);
        dp < IK_TOLERANCE && da < IK_TOLERANCE
    }

    /// Closed-form joint angles for one arm angle and branch (limits not checked
    /// except joint 7, which is wrapped into its range nearest the seed).
    fn solve(
        &self,
        p: &Prepared,
        psi: f64,
        branch: Branch,
        seed: &JointVector,
    ) -> Option<JointVector> {
        let (_, d3, d5, _) = self.lengths();
        let elbow = p.center + (p.n0 * psi.cos() + p.n1 * psi.sin()) * p.radius;
        let u = elbow / d3;
        let v = (p.w - elbow) / d5;
        let c4 = p.c4;
        let mut s4 = (1.0 - c4 * c4).max(0.0).sqrt();
        if branch.elbow {
            s4 = -s4;
        }
        let q4 = s4.atan2(c4);
        // Upper-arm frame: z = u, forearm = -s4·x + c4·u (joint 4 convention).
        let x3 = if s4.abs() > 1e-9 {
            (u * c4 - v) / s4
        } else {
            // Straight arm: x3 is free; take it perpendicular to u in the ψ plane.
            let t = p.n0 * (-psi.sin()) + p.n1 * psi.cos();
            (t - u * t.dot(&u)).normalize()
        };
        let x3 = (x3 - u * x3.dot(&u)).normalize();
        let y3 = u.cross(&x3);
        let r03 = Matrix3::from_columns(&[x3, y3, u]);
        // Joints 1, 2: u = (c1 s2, s1 s2, c2).
        let mut s2 = (u.x * u.x + u.y * u.y).sqrt();
        let (q1, q2);
        if s2 < 1e-10 {
            q1 = seed[0];
            q2 = if u.z > 0.0 { 0.0 } else { PI };
        } else {
            if branch.shoulder {
                s2 = -s2;
            }
            q1 = (u.y / s2).atan2(u.x / s2);
            q2 = s2.atan2(u.z);
        }
        let j = &self.joints;
        let r02 = j[0]
            .origin
            .rotated_z(q1)
            .compose(&j[1].origin)
            .rotated_z(q2)
            .compose(&j[2].origin)
            .r;
        let m3 = r02.transpose() * r03;
        let q3 = m3[(1, 0)].atan2(m3[(0, 0)]);
        // Wrist: flange axis a in link-4 coordinates is (c5 s6, c6, -s5 s6).
        let r04 = r03 * j[3].origin.rotated_z(q4).r;
        let a = r04.transpose() * p.flange_r.column(2);
        let c6 = a.y.clamp(-1.0, 1.0);
        let mut s6 = (1.0 - c6 * c6).max(0.0).sqrt();
        if branch.wrist {
            s6 = -s6;
        }
        let q6 = s6.atan2(c6);
        let q5 = if s6.abs() < 1e-10 {
            seed[4]
        } else {
            (-a.z / s6).atan2(a.x / s6)
        };
        let r06 = Frame::new(r04, Vector3::zeros())
            .compose(&j[4].origin)
            .rotated_z(q5)
            .compose(&j[5].origin)
            .rotated_z(q6);
        let r07_0 = r06.compose(&j[6].origin).r;
        let m7 = r07_0.transpose() * p.flange_r;
        let mut q7 = m7[(1, 0)].atan2(m7[(0, 0)]);
        // Joint 7 spans more than a half turn each way: take the wrap nearest the seed.
        for alt in [q7 - TAU, q7 + TAU] {
            if (j[6].lower..=j[6].upper).contains(&alt)
                && (alt - seed[6]).abs() < (q7 - seed[6]).abs()
            {
                q7 = alt;
            }
        }
        let q: JointVector = [q1, q2, q3, q4, q5, q6, q7];
        q.iter().all(|x| x.is_finite()).then_some(q)
    }
}

/// Joint-space distance used to pick solutions (Euclidean, rad).
pub fn joint_distance(a: &JointVector, b: &JointVector) -> f64 {
    (0..DOF).map(|k| (a[k] - b[k]).powi(2)).sum::<f64>().sqrt()
}

#[cfg(test)]
mod tests;
