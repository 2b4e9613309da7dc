//! [`Braking`]: a braking stop of one arm's setpoint, as the hardware bridge
//! brakes on a hold (`tma-hw-bridge`'s `ArmController::hold`).
//!
//! From the setpoint's position and velocity at the start, every joint
//! decelerates independently at its own acceleration limit to rest and then
//! stays there: joint `j` stops after `|v_j| / a_j` s, `v_j² / (2 a_j)` rad
//! further on. The profile is exact (not integrated step by step), so the
//! setpoint is continuous in position and velocity, whatever the step.

use super::error::PhysicsError;
use super::trajectory::Setpoint;

#[derive(Debug, Clone, Copy, PartialEq)]
struct Joint {
    q0: f64,
    v0: f64,
    /// Signed deceleration, −sign(v0)·a, rad/s².
    a: f64,
    /// Time to rest, s.
    stop_s: f64,
}

/// A braking stop (see the module doc).
#[derive(Debug, Clone, PartialEq)]
pub struct Braking {
    start: f64,
    end: f64,
    joints: Vec<Joint>,
}

impl Braking {
    /// Brakes from `from` (each joint's position and velocity) at simulated
    /// time `start` with the acceleration limits `accel` (rad/s², one per
    /// joint, positive and finite; else [`PhysicsError::BadLimit`]).
    pub fn new(start: f64, from: &[Setpoint], accel: &[f64]) -> Result<Braking, PhysicsError> {
        if let Some((joint, &value)) = accel
            .iter()
            .enumerate()
            .find(|(_, a)| !(a.is_finite() && **a > 0.0))
        {
            return Err(PhysicsError::BadLimit { joint, value });
        }
        let joints: Vec<Joint> = from
            .iter()
            .zip(accel)
            .map(|(s, &a)| Joint {
                q0: s.q,
                v0: s.qd,
                a: -a.copysign(s.qd),
                stop_s: s.qd.abs() / a,
            })
            .collect();
        let end = start + joints.iter().map(|j| j.stop_s).fold(0.0, f64::max);
        Ok(Braking { start, end, joints })
    }

    /// Simulated time at which the last joint is at rest, s.
    pub fn end_time(&self) -> f64 {
        self.end
    }

    /// The setpoint of every joint at simulated time `t` into `out`
    /// (before the start: the start's). Allocates nothing.
    pub fn sample_into(&self, t: f64, out: &mut [Setpoint]) {
        let dt = (t - self.start).max(0.0);
        for (o, j) in out.iter_mut().zip(&self.joints) {
            *o = if dt < j.stop_s {
                Setpoint {
                    q: j.q0 + j.v0 * dt + 0.5 * j.a * dt * dt,
                    qd: j.v0 + j.a * dt,
                    qdd: j.a,
                }
            } else {
                Setpoint {
                    q: j.q0 + 0.5 * j.v0 * j.stop_s,
                    qd: 0.0,
                    qdd: 0.0,
                }
            };
        }
    }

    /// Where every joint comes to rest, rad, into `out`.
    pub fn rest_into(&self, out: &mut [f64]) {
        for (o, j) in out.iter_mut().zip(&self.joints) {
            *o = j.q0 + 0.5 * j.v0 * j.stop_s;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn sp(q: f64, qd: f64) -> Setpoint {
        Setpoint { q, qd, qdd: 0.0 }
    }

    #[test]
    fn each_joint_stops_at_its_own_limit_continuously_and_stays() {
        let from = [sp(0.0, 1.0), sp(1.0, -0.5), sp(2.0, 0.0)];
        let b = Braking::new(3.0, &from, &[8.0, 10.0, 20.0]).expect("valid");
        assert!((b.end_time() - 3.125).abs() < 1e-12, "1 rad/s at 8 rad/s²");
        let mut out = [Setpoint::default(); 3];
        b.sample_into(3.0, &mut out);
        assert_eq!((out[0].q, out[0].qd, out[0].qdd), (0.0, 1.0, -8.0));
        assert_eq!((out[1].qd, out[1].qdd), (-0.5, 10.0));
        assert_eq!(out[2], sp(2.0, 0.0));
        // Joint 1 is at rest after 0.05 s, joint 0 after 0.125 s.
        b.sample_into(3.06, &mut out);
        assert!(out[0].qd > 0.0 && out[1].qd == 0.0);
        assert!((out[1].q - (1.0 - 0.25 * 0.05)).abs() < 1e-12);
        let mut rest = [0.0; 3];
        b.rest_into(&mut rest);
        for t in [3.125, 3.2, 100.0] {
            b.sample_into(t, &mut out);
            for j in 0..3 {
                assert_eq!(out[j], sp(rest[j], 0.0), "t {t} joint {j}");
            }
        }
        assert!((rest[0] - 1.0 / 16.0).abs() < 1e-12, "v²/2a");
        // Position is the integral of velocity (no jump anywhere).
        let (mut a, mut c) = ([Setpoint::default(); 3], [Setpoint::default(); 3]);
        for t in [3.01, 3.049, 3.051, 3.1, 3.124] {
            let e = 1e-7;
            b.sample_into(t - e, &mut a);
            b.sample_into(t + e, &mut c);
            b.sample_into(t, &mut out);
            for j in 0..3 {
                assert!(((c[j].q - a[j].q) / (2.0 * e) - out[j].qd).abs() < 1e-6);
            }
        }
    }

    #[test]
    fn a_limit_that_is_not_positive_is_refused() {
        let from = [sp(0.0, 1.0), sp(0.0, 1.0)];
        for bad in [0.0, -1.0, f64::NAN, f64::INFINITY] {
            let e = Braking::new(0.0, &from, &[8.0, bad]);
            assert!(
                matches!(e, Err(PhysicsError::BadLimit { joint: 1, .. })),
                "{e:?}"
            );
        }
    }
}
