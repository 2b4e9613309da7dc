//! [`Trajectory`]: a validated `ARM_TRAJECTORY_<ARM>` message as
//! `tma-cell`'s [`Curve`] (the project's shared trajectory type: cubic
//! Hermite through the samples, the first position held before the first
//! sample and the last after the last), so the bridge executes exactly the
//! curve the planners checked.
//!
//! Entry points: [`Trajectory::from_msg`] (shape, finiteness, times, then the
//! exact position, velocity and acceleration bounds of every cubic segment
//! against [`JointLimits`]) and [`Trajectory::sample`] (no allocation).

use crate::error::{Error, Result};
use crate::limits::{JointLimits, DOF};
pub use tma_cell::trajectory::JointTrajectory as Curve;
use tma_lcmtypes::tma::JointTrajectory;

/// Relative slack on velocity and acceleration limits, so a planner that
/// times a trajectory exactly at the limit is not refused for rounding.
pub const LIMIT_TOLERANCE: f64 = 0.01;
/// Absolute slack on position limits, rad.
pub const POSITION_TOLERANCE: f64 = 1e-9;

/// A trajectory that passed every check of [`Trajectory::from_msg`].
#[derive(Clone, Debug, PartialEq)]
pub struct Trajectory {
    /// The message's `trajectory_id`.
    pub id: i64,
    /// The message's `start_utime` (0 = on receipt).
    pub start_utime: i64,
    curve: Curve,
}

/// Coefficients of one joint on one segment: p(τ) = p0 + v0 τ + c2 τ² + c3 τ³.
#[derive(Clone, Copy, Debug)]
struct Cubic {
    p0: f64,
    v0: f64,
    c2: f64,
    c3: f64,
}

impl Cubic {
    fn new(h: f64, p0: f64, v0: f64, p1: f64, v1: f64) -> Cubic {
        let d = (p1 - p0) / h;
        Cubic {
            p0,
            v0,
            c2: (3.0 * d - 2.0 * v0 - v1) / h,
            c3: (v0 + v1 - 2.0 * d) / (h * h),
        }
    }
    fn p(&self, t: f64) -> f64 {
        self.p0 + t * (self.v0 + t * (self.c2 + t * self.c3))
    }
    fn v(&self, t: f64) -> f64 {
        self.v0 + t * (2.0 * self.c2 + 3.0 * t * self.c3)
    }
    fn a(&self, t: f64) -> f64 {
        2.0 * self.c2 + 6.0 * self.c3 * t
    }
    /// Interior times where the velocity is 0 (position extremes).
    fn stationary(&self, h: f64) -> [Option<f64>; 2] {
        let (a, b, c) = (3.0 * self.c3, 2.0 * self.c2, self.v0);
        let inside = |t: f64| (t > 0.0 && t < h).then_some(t);
        if a.abs() < 1e-300 {
            if b.abs() < 1e-300 {
                return [None, None];
            }
            return [inside(-c / b), None];
        }
        let disc = b * b - 4.0 * a * c;
        if disc < 0.0 {
            return [None, None];
        }
        let s = disc.sqrt();
        [inside((-b - s) / (2.0 * a)), inside((-b + s) / (2.0 * a))]
    }
    /// The interior time where the acceleration is 0 (a velocity extreme).
    fn inflection(&self, h: f64) -> Option<f64> {
        if self.c3.abs() < 1e-300 {
            return None;
        }
        let t = -self.c2 / (3.0 * self.c3);
        (t > 0.0 && t < h).then_some(t)
    }
}

impl Trajectory {
    /// Checks a trajectory message for `arm` (an empty `arm` field is taken as
    /// this arm) and builds the curve. Refuses malformed messages and any
    /// curve that leaves `limits` anywhere between the samples.
    pub fn from_msg(
        msg: &JointTrajectory,
        arm: &str,
        limits: &JointLimits,
        max_duration_s: f64,
    ) -> Result<Trajectory> {
        if !msg.arm.is_empty() && msg.arm != arm {
            return Err(Error::WrongArm {
                expected: arm.to_string(),
                found: msg.arm.clone(),
            });
        }
        if msg.num_joints as i64 != DOF as i64 {
            return Err(Error::WrongJointCount {
                expected: DOF,
                found: msg.num_joints as i64,
            });
        }
        if msg.time_s.is_empty() {
            return Err(Error::NoPoints);
        }
        let n = msg.time_s.len();
        let mut pos = Vec::with_capacity(n);
        let mut vel = Vec::with_capacity(n);
        for i in 0..n {
            let row = |field: &'static str, rows: &[Vec<f64>]| -> Result<[f64; DOF]> {
                let r = rows.get(i).map(Vec::as_slice).unwrap_or(&[]);
                <[f64; DOF]>::try_from(r).map_err(|_| Error::Shape {
                    field,
                    point: i,
                    len: r.len(),
                })
            };
            let p = row("position", &msg.position)?;
            let v = row("velocity", &msg.velocity)?;
            let t = msg.time_s[i];
            if !t.is_finite() || p.iter().chain(&v).any(|x| !x.is_finite()) {
                return Err(Error::NotFinite { point: i });
            }
            let previous = if i == 0 { 0.0 } else { msg.time_s[i - 1] };
            if (i == 0 && t < 0.0) || (i > 0 && t <= previous) {
                return Err(Error::TimesNotIncreasing {
                    point: i,
                    t,
                    previous,
                });
            }
            pos.push(p);
            vel.push(v);
        }
        let duration_s = msg.time_s[n - 1];
        if duration_s > max_duration_s {
            return Err(Error::TooLong {
                duration_s,
                max_s: max_duration_s,
            });
        }
        check_limits(&msg.time_s, &pos, &vel, limits)?;
        let curve = Curve::from_arrays(&msg.time_s, &pos, &vel).map_err(|e| Error::Curve {
            reason: e.to_string(),
        })?;
        Ok(Trajectory {
            id: msg.trajectory_id,
            start_utime: msg.start_utime,
            curve,
        })
    }
}

/// The exact bounds of every cubic segment (positions at the stationary
/// points, speeds at the inflections, accelerations at the ends).
fn check_limits(
    times: &[f64],
    pos: &[[f64; DOF]],
    vel: &[[f64; DOF]],
    l: &JointLimits,
) -> Result<()> {
    let vmax = |j: usize| l.velocity[j] * (1.0 + LIMIT_TOLERANCE) + 1e-9;
    let amax = |j: usize| l.acceleration[j] * (1.0 + LIMIT_TOLERANCE) + 1e-9;
    let check_p = |j: usize, t: f64, value: f64| {
        if value < l.lower[j] - POSITION_TOLERANCE || value > l.upper[j] + POSITION_TOLERANCE {
            Err(Error::PositionLimit {
                joint: j,
                t,
                value,
                min: l.lower[j],
                max: l.upper[j],
            })
        } else {
            Ok(())
        }
    };
    let check_v = |j: usize, t: f64, value: f64| {
        if value.abs() > vmax(j) {
            Err(Error::VelocityLimit {
                joint: j,
                t,
                value,
                max: l.velocity[j],
            })
        } else {
            Ok(())
        }
    };
    for (i, (p, v)) in pos.iter().zip(vel).enumerate() {
        for j in 0..DOF {
            check_p(j, times[i], p[j])?;
            check_v(j, times[i], v[j])?;
        }
    }
    for i in 1..times.len() {
        let (t0, h) = (times[i - 1], times[i] - times[i - 1]);
        for j in 0..DOF {
            let c = Cubic::new(h, pos[i - 1][j], vel[i - 1][j], pos[i][j], vel[i][j]);
            for t in c.stationary(h).into_iter().flatten() {
                check_p(j, t0 + t, c.p(t))?;
            }
            if let Some(t) = c.inflection(h) {
                check_v(j, t0 + t, c.v(t))?;
            }
            for t in [0.0, h] {
                let a = c.a(t);
                if a.abs() > amax(j) {
                    return Err(Error::AccelerationLimit {
                        joint: j,
                        t: t0 + t,
                        value: a,
                        max: l.acceleration[j],
                    });
                }
            }
        }
    }
    Ok(())
}

impl Trajectory {
    /// Time of the last sample, s (0 for a single point).
    pub fn duration_s(&self) -> f64 {
        self.curve.end_time()
    }

    /// The first sample's positions, rad.
    pub fn start(&self) -> [f64; DOF] {
        self.curve.start()
    }

    /// The curve, as the planners see it.
    pub fn curve(&self) -> &Curve {
        &self.curve
    }

    /// Positions and velocities at trajectory time `t` (s) into `q`, `qd`;
    /// holds the first sample before it and the last after it (NaN: the
    /// first). Allocates nothing.
    pub fn sample(&self, t: f64, q: &mut [f64; DOF], qd: &mut [f64; DOF]) {
        let t = if t.is_nan() { f64::NEG_INFINITY } else { t };
        (*q, *qd) = self.curve.sample(t);
    }
}

#[cfg(test)]
#[path = "trajectory_tests.rs"]
mod tests;
