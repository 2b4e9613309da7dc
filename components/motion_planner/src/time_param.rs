//! Time parameterisation under joint velocity and acceleration limits.
//!
//! Every motion the planner makes starts and ends at rest and is one of:
//! * a straight line in joint space ([`line`]): the time-optimal rest-to-rest
//!   profile along the line is a trapezoid (or triangle) in the path parameter,
//!   limited by the joint that needs the most time. Samples sit at the profile's
//!   switch points, so the cubic Hermite interpolation of
//!   [`JointTrajectory`] reproduces the piecewise-quadratic motion exactly;
//! * a smooth path through waypoints ([`along_path`]; the differential-IK
//!   descend and lift): a Catmull–Rom spline `q(u)` through the waypoints, and
//!   the fastest trapezoid `u(t)` whose speed and acceleration respect, for
//!   every joint, `|q'(u)|·u̇ ≤ v` and `|q'(u)|·|ü| + |q''(u)|·u̇² ≤ a`. The
//!   resulting samples are checked with the exact peak velocity and acceleration
//!   of their Hermite interpolation ([`peaks`]) and slowed uniformly if the
//!   interpolation overshoots anywhere.
//!
//! The limits are the URDF's times the cell's `motion.velocity_scaling` and
//! `motion.acceleration_scaling` ([`Limits::of`]).

use crate::error::{PlanError, Result};
use tma_cell::trajectory::JointTrajectory;
use tma_cell::trajectory::TrajectorySample;
use tma_cell::{Arm, Cell, JointVector, DOF};

/// Joint velocity (rad/s) and acceleration (rad/s²) limits a trajectory must respect.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Limits {
    /// Velocity limit per joint, rad/s.
    pub velocity: JointVector,
    /// Acceleration limit per joint, rad/s².
    pub acceleration: JointVector,
}

impl Limits {
    /// The arm's URDF limits times the cell's velocity and acceleration scalings.
    pub fn of(cell: &Cell, arm: &Arm) -> Limits {
        let (vs, acs) = (
            cell.config.velocity_scaling,
            cell.config.acceleration_scaling,
        );
        let v = arm.model.velocity_limits();
        let a = arm.model.acceleration_limits();
        Limits {
            velocity: v.map(|x| x * vs),
            acceleration: a.map(|x| x * acs),
        }
    }
}

/// Time-optimal rest-to-rest motion along the straight joint line `q0 → q1`.
/// Identical endpoints give a single-sample (zero-duration) trajectory.
pub fn line(q0: &JointVector, q1: &JointVector, limits: &Limits) -> JointTrajectory {
    // Path parameter s ∈ [0, 1]; q(s) = q0 + s·Δ.
    let mut sd_max = f64::INFINITY;
    let mut sdd_max = f64::INFINITY;
    for k in 0..DOF {
        let d = (q1[k] - q0[k]).abs();
        if d > 0.0 {
            sd_max = sd_max.min(limits.velocity[k] / d);
            sdd_max = sdd_max.min(limits.acceleration[k] / d);
        }
    }
    if !sd_max.is_finite() {
        return JointTrajectory::hold(*q0, 0.0);
    }
    let at = |s: f64, sd: f64| TrajectorySample {
        t: 0.0,
        q: std::array::from_fn(|k| q0[k] + s * (q1[k] - q0[k])),
        qd: std::array::from_fn(|k| sd * (q1[k] - q0[k])),
    };
    let rest0 = TrajectorySample {
        t: 0.0,
        q: *q0,
        qd: [0.0; DOF],
    };
    let samples = if sd_max * sd_max / sdd_max >= 1.0 {
        // Triangle: accelerate to the midpoint, decelerate.
        let ta = (1.0 / sdd_max).sqrt();
        let peak = sdd_max * ta;
        vec![
            rest0,
            TrajectorySample {
                t: ta,
                ..at(0.5, peak)
            },
            TrajectorySample {
                t: 2.0 * ta,
                q: *q1,
                qd: [0.0; DOF],
            },
        ]
    } else {
        let ta = sd_max / sdd_max;
        let sa = 0.5 * sd_max * ta;
        let tc = (1.0 - 2.0 * sa) / sd_max;
        vec![
            rest0,
            TrajectorySample {
                t: ta,
                ..at(sa, sd_max)
            },
            TrajectorySample {
                t: ta + tc,
                ..at(1.0 - sa, sd_max)
            },
            TrajectorySample {
                t: ta + tc + ta,
                q: *q1,
                qd: [0.0; DOF],
            },
        ]
    };
    JointTrajectory::new(samples).unwrap_or_else(|_| JointTrajectory::hold(*q0, 0.0))
}

/// Rest-to-rest motion through `waypoints` (at least two; consecutive waypoints
/// roughly equally spaced along the path), see the module docs.
pub fn along_path(waypoints: &[JointVector], limits: &Limits) -> Result<JointTrajectory> {
    let n = waypoints.len();
    if n < 2 {
        return Ok(JointTrajectory::hold(
            waypoints.first().copied().unwrap_or([0.0; DOF]),
            0.0,
        ));
    }
    // Catmull–Rom tangents dq/du, u = waypoint index.
    let tangents: Vec<JointVector> = (0..n)
        .map(|i| {
            let (a, b, h) = match i {
                0 => (0, 1, 1.0),
                i if i == n - 1 => (n - 2, n - 1, 1.0),
                i => (i - 1, i + 1, 2.0),
            };
            std::array::from_fn(|k| (waypoints[b][k] - waypoints[a][k]) / h)
        })
        .collect();
    // Bounds on |q'(u)| and |q''(u)| per joint over the spline.
    let mut d1 = [0.0f64; DOF];
    let mut d2 = [0.0f64; DOF];
    for i in 0..n - 1 {
        for k in 0..DOF {
            let (p0, p1, m0, m1) = (
                waypoints[i][k],
                waypoints[i + 1][k],
                tangents[i][k],
                tangents[i + 1][k],
            );
            // q'(τ) = c0 + c1 τ + c2 τ², q''(τ) = c1 + 2 c2 τ.
            let c0 = m0;
            let c1 = 6.0 * (p1 - p0) - 4.0 * m0 - 2.0 * m1;
            let c2 = -6.0 * (p1 - p0) + 3.0 * m0 + 3.0 * m1;
            let mut v = m0.abs().max(m1.abs());
            if c2.abs() > 1e-15 {
                let tau = -c1 / (2.0 * c2);
                if (0.0..=1.0).contains(&tau) {
                    v = v.max((c0 + c1 * tau + c2 * tau * tau).abs());
                }
            }
            d1[k] = d1[k].max(v);
            d2[k] = d2[k].max(c1.abs().max((c1 + 2.0 * c2).abs()));
        }
    }
    let mut ud = f64::INFINITY;
    for k in 0..DOF {
        if d1[k] > 0.0 {
            ud = ud.min(limits.velocity[k] / d1[k]);
        }
        if d2[k] > 0.0 {
            ud = ud.min((0.5 * limits.acceleration[k] / d2[k]).sqrt());
        }
    }
    let mut udd = f64::INFINITY;
    for k in 0..DOF {
        if d1[k] > 0.0 {
            udd = udd.min((limits.acceleration[k] - d2[k] * ud * ud) / d1[k]);
        }
    }
    if !ud.is_finite() || !udd.is_finite() || udd <= 0.0 {
        // Every waypoint equal: no motion.
        return Ok(JointTrajectory::hold(waypoints[0], 0.0));
    }
    let profile = Trapezoid::new((n - 1) as f64, ud, udd);
    let mut samples = Vec::with_capacity(n);
    for (i, (q, m)) in waypoints.iter().zip(&tangents).enumerate() {
        let (t, speed) = profile.time_at(i as f64);
        samples.push(TrajectorySample {
            t,
            q: *q,
            qd: std::array::from_fn(|k| m[k] * speed),
        });
    }
    // Exact end conditions.
    if let Some(last) = samples.last_mut() {
        last.t = profile.duration;
        last.qd = [0.0; DOF];
    }
    samples[0].qd = [0.0; DOF];
    enforce(
        JointTrajectory::new(samples).map_err(PlanError::from)?,
        limits,
    )
}

/// A rest-to-rest trapezoidal (or triangular) profile over a length.
struct Trapezoid {
    length: f64,
    speed: f64,
    accel: f64,
    ta: f64,
    duration: f64,
}

impl Trapezoid {
    fn new(length: f64, speed: f64, accel: f64) -> Trapezoid {
        if speed * speed / accel >= length {
            let ta = (length / accel).sqrt();
            Trapezoid {
                length,
                speed: accel * ta,
                accel,
                ta,
                duration: 2.0 * ta,
            }
        } else {
            let ta = speed / accel;
            Trapezoid {
                length,
                speed,
                accel,
                ta,
                duration: length / speed + ta,
            }
        }
    }

    /// Time at which the profile passes position `u`, and its speed there.
    fn time_at(&self, u: f64) -> (f64, f64) {
        let ua = 0.5 * self.accel * self.ta * self.ta;
        if u <= ua {
            let t = (2.0 * u / self.accel).sqrt();
            (t, self.accel * t)
        } else if u <= self.length - ua {
            (self.ta + (u - ua) / self.speed, self.speed)
        } else {
            let rest = (self.length - u).max(0.0);
            let back = (2.0 * rest / self.accel).sqrt();
            (self.duration - back, self.accel * back)
        }
    }
}

/// Largest |velocity| and |acceleration| of each joint over the whole Hermite
/// interpolation of `traj` (exact: per segment the velocity is quadratic and the
/// acceleration linear in time).
pub fn peaks(traj: &JointTrajectory) -> (JointVector, JointVector) {
    let mut vel = [0.0f64; DOF];
    for b in traj.segment_speed_bounds() {
        for k in 0..DOF {
            vel[k] = vel[k].max(b[k]);
        }
    }
    let mut acc = [0.0f64; DOF];
    for w in traj.samples().windows(2) {
        let (a, b) = (&w[0], &w[1]);
        let h = b.t - a.t;
        for (k, peak) in acc.iter_mut().enumerate() {
            let start =
                (-6.0 * a.q[k] - 4.0 * h * a.qd[k] + 6.0 * b.q[k] - 2.0 * h * b.qd[k]) / (h * h);
            let end =
                (6.0 * a.q[k] + 2.0 * h * a.qd[k] - 6.0 * b.q[k] + 4.0 * h * b.qd[k]) / (h * h);
            *peak = peak.max(start.abs()).max(end.abs());
        }
    }
    (vel, acc)
}

/// `traj` if it respects `limits` everywhere; otherwise the same path slowed
/// uniformly in time by the smallest factor that makes it respect them.
pub fn enforce(traj: JointTrajectory, limits: &Limits) -> Result<JointTrajectory> {
    let (vel, acc) = peaks(&traj);
    let mut r = 1.0f64;
    for k in 0..DOF {
        r = r
            .max(vel[k] / limits.velocity[k])
            .max((acc[k] / limits.acceleration[k]).sqrt());
    }
    if r <= 1.0 {
        return Ok(traj);
    }
    let r = r * (1.0 + 1e-12);
    let samples = traj
        .samples()
        .iter()
        .map(|s| TrajectorySample {
            t: s.t * r,
            q: s.q,
            qd: s.qd.map(|v| v / r),
        })
        .collect();
    JointTrajectory::new(samples).map_err(PlanError::from)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn limits() -> Limits {
        Limits {
            velocity: [0.15, 0.15, 0.17, 0.13, 0.23, 0.24, 0.24],
            acceleration: [1.0; DOF],
        }
    }

    fn within(traj: &JointTrajectory, l: &Limits) -> bool {
        let (v, a) = peaks(traj);
        (0..DOF).all(|k| {
            v[k] <= l.velocity[k] * (1.0 + 1e-9) && a[k] <= l.acceleration[k] * (1.0 + 1e-9)
        })
    }

    #[test]
    fn line_is_time_optimal_for_the_slowest_joint() {
        let l = limits();
        let (q0, q1) = ([0.0; DOF], [1.0, -0.2, 0.0, 0.3, 0.0, 0.0, 0.5]);
        let t = line(&q0, &q1, &l);
        // Joint 0 limits: 1 rad at v = 0.15, a = 1 → T = 1/0.15 + 0.15/1.
        assert!(
            (t.duration() - (1.0 / 0.15 + 0.15)).abs() < 1e-12,
            "{}",
            t.duration()
        );
        assert!(within(&t, &l));
        assert_eq!(t.end(), q1);
        let (v, a) = peaks(&t);
        assert!(
            (v[0] - 0.15).abs() < 1e-12 && (a[0] - 1.0).abs() < 1e-9,
            "reaches the limits: {v:?} {a:?}"
        );
        // Short move: triangle.
        let tri = line(&q0, &[0.01, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0], &l);
        assert!((tri.duration() - 2.0 * 0.01f64.sqrt()).abs() < 1e-12);
        assert!(within(&tri, &l));
    }

    #[test]
    fn along_path_respects_limits_and_passes_every_waypoint() {
        let l = limits();
        let w: Vec<JointVector> = (0..11)
            .map(|i| {
                let s = i as f64 / 10.0;
                [
                    0.3 * s,
                    0.1 * (3.0 * s).sin(),
                    -0.2 * s * s,
                    0.4 * s,
                    0.0,
                    0.05 * s,
                    -0.1 * s,
                ]
            })
            .collect();
        let t = along_path(&w, &l).map_err(|e| e.to_string());
        let Ok(t) = t else { panic!("{t:?}") };
        assert!(within(&t, &l));
        assert_eq!(t.samples().len(), w.len());
        for (s, q) in t.samples().iter().zip(&w) {
            assert_eq!(&s.q, q);
        }
        assert_eq!(t.samples()[0].qd, [0.0; DOF]);
        assert_eq!(t.samples()[10].qd, [0.0; DOF]);
        // Not a constant-speed guess: some joint reaches its velocity or acceleration limit.
        let (v, a) = peaks(&t);
        let tight = (0..DOF)
            .map(|k| (v[k] / l.velocity[k]).max(a[k] / l.acceleration[k]))
            .fold(0.0, f64::max);
        assert!(tight > 0.5, "{tight}");
    }

    #[test]
    fn enforce_slows_an_overshooting_trajectory_just_enough() {
        let l = limits();
        let s = |t: f64, q: f64, qd: f64| TrajectorySample {
            t,
            q: [q; DOF],
            qd: [qd; DOF],
        };
        let fast = JointTrajectory::new(vec![s(0.0, 0.0, 0.0), s(1.0, 1.0, 0.0)])
            .map_err(|e| e.to_string());
        let Ok(fast) = fast else { panic!() };
        let slow = enforce(fast, &l).map_err(|e| e.to_string());
        let Ok(slow) = slow else { panic!() };
        assert!(within(&slow, &l));
        let (v, a) = peaks(&slow);
        let tight = (0..DOF)
            .map(|k| (v[k] / l.velocity[k]).max((a[k] / l.acceleration[k]).sqrt()))
            .fold(0.0, f64::max);
        assert!((tight - 1.0).abs() < 1e-9, "{tight}");
    }
}
