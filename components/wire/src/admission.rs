//! [`Admission`]: the one check of an `ARM_TRAJECTORY_<ARM>` message that
//! both bridges call before an arm moves, so a plan MuJoCo runs is a plan
//! the real cell runs.
//!
//! In order ([`Admission::admit`]): the arm's name, the sizes
//! (`num_points`, `num_joints` and every array), finite values, times that
//! start at 0 or later and strictly increase, the duration, then the exact
//! position, velocity and acceleration bounds of every cubic Hermite segment
//! between the samples (`tma_cell::hermite`, the segment the curve samples)
//! against the URDF limits
//! narrowed by the position margin and with the velocities scaled by the
//! bridge's own `velocity_scale`, the first point against the measured
//! position, and last the start time on the bridge clock: 0 or a time past
//! by at most `max_age_s` starts on the next cycle (late but whole, never
//! mid-way), no more than `max_ahead_s` ahead.
//!
//! One set of defaults ([`AdmissionConfig::default`]); a bridge may tighten
//! each by flag.

use crate::limits::{JointLimits, DOF};
use tma_cell::hermite::{HermiteBasis, HermiteSegment};
pub use tma_cell::trajectory::JointTrajectory as Curve;
use tma_lcmtypes::tma::JointTrajectory;

/// Relative slack on velocity and acceleration limits, so a trajectory timed
/// exactly at a limit is not refused for rounding.
pub const LIMIT_TOLERANCE: f64 = 0.01;
/// Absolute slack on position limits, rad.
pub const POSITION_TOLERANCE: f64 = 1e-9;
/// The position margin of the defaults, deg: drake-iiwa-driver clamps
/// commands 1° inside the joint range, so a trajectory there would not be
/// followed. The planners keep at least this far inside (the cell file's
/// `[motion] joint_limit_margin_deg`, checked against this by a test).
pub const DEFAULT_POSITION_MARGIN_DEG: f64 = 1.0;

/// What a bridge admits; every field carries its unit.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct AdmissionConfig {
    /// Distance kept from both ends of each joint's URDF range, rad.
    pub position_margin_rad: f64,
    /// Fraction of the URDF velocity limits admitted (the bridge's own, not
    /// the planner's `velocity_scaling`), in (0, 1].
    pub velocity_scale: f64,
    /// Largest distance of the first point from the measured position, rad.
    pub start_tolerance_rad: f64,
    /// How long ago `start_utime` may be on the bridge clock, s.
    pub max_age_s: f64,
    /// How far ahead of the bridge clock `start_utime` may be, s.
    pub max_ahead_s: f64,
    /// The longest trajectory admitted, s.
    pub max_duration_s: f64,
}

impl Default for AdmissionConfig {
    /// 1° margin, full URDF speed, 0.02 rad start tolerance, 0.5 s age, 10 s
    /// ahead, 600 s long: what the real cell needs, for both bridges.
    fn default() -> Self {
        AdmissionConfig {
            position_margin_rad: DEFAULT_POSITION_MARGIN_DEG.to_radians(),
            velocity_scale: 1.0,
            start_tolerance_rad: 0.02,
            max_age_s: 0.5,
            max_ahead_s: 10.0,
            max_duration_s: 600.0,
        }
    }
}

/// A configuration value out of its range (a bridge's flag).
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("{field} = {value}: expected {expected}")]
pub struct ConfigError {
    /// The field (`velocity_scale`, …).
    pub field: &'static str,
    /// Its value.
    pub value: f64,
    /// What it must be.
    pub expected: &'static str,
}

/// Why a trajectory is refused; the text goes to `ARM_STATUS.message`.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum Refusal {
    /// The message names another arm (or none).
    #[error("arm {found:?} on the channel of arm {expected:?}")]
    WrongArm {
        /// This arm's name.
        expected: String,
        /// The message's `arm`.
        found: String,
    },
    /// `num_joints` is not the arm's.
    #[error("num_joints {found}: the arm has {expected} joints")]
    WrongJointCount {
        /// The arm's joints.
        expected: usize,
        /// The message's `num_joints`.
        found: i64,
    },
    /// `num_points` < 1.
    #[error("num_points {found}: a trajectory needs at least one point")]
    NoPoints {
        /// The message's `num_points`.
        found: i64,
    },
    /// An array's length disagrees with `num_points` / `num_joints`.
    #[error("{field} has {len} values, expected {expected}")]
    Shape {
        /// The array (`time_s`, `position[3]`, …).
        field: String,
        /// Its length.
        len: usize,
        /// What `num_points` / `num_joints` say.
        expected: usize,
    },
    /// A time, position or velocity is NaN or infinite.
    #[error("point {point} is not finite (NaN or infinite)")]
    NotFinite {
        /// The point.
        point: usize,
    },
    /// Times must start at 0 or later and strictly increase.
    #[error("time_s[{point}] = {t} s does not come after {previous} s")]
    TimesNotIncreasing {
        /// The point.
        point: usize,
        /// Its time, s.
        t: f64,
        /// The previous time (0 for the first point), s.
        previous: f64,
    },
    /// Longer than admitted.
    #[error("lasts {duration_s:.1} s, more than {max_s:.1} s")]
    TooLong {
        /// Its duration, s.
        duration_s: f64,
        /// The limit, s.
        max_s: f64,
    },
    /// Leaves the admitted joint range.
    #[error("breaks the position limit of joint {joint}: {value:.4} rad at t = {t:.3} s, range [{min:.4}, {max:.4}] (URDF minus the margin)")]
    PositionLimit {
        /// Joint index, 0-based.
        joint: usize,
        /// Trajectory time, s.
        t: f64,
        /// The position, rad.
        value: f64,
        /// Lower limit, rad.
        min: f64,
        /// Upper limit, rad.
        max: f64,
    },
    /// Moves a joint too fast.
    #[error("breaks the velocity limit of joint {joint}: {value:.4} rad/s at t = {t:.3} s, limit {max:.4}")]
    VelocityLimit {
        /// Joint index.
        joint: usize,
        /// Trajectory time, s.
        t: f64,
        /// The speed, rad/s.
        value: f64,
        /// The limit, rad/s.
        max: f64,
    },
    /// Accelerates a joint too hard.
    #[error("breaks the acceleration limit of joint {joint}: {value:.3} rad/s² at t = {t:.3} s, limit {max:.3}")]
    AccelerationLimit {
        /// Joint index.
        joint: usize,
        /// Trajectory time, s.
        t: f64,
        /// The acceleration, rad/s².
        value: f64,
        /// The limit, rad/s².
        max: f64,
    },
    /// The first point is not where the arm is.
    #[error("starts away from the arm: joint {joint} starts at {start:.4} rad, measured {measured:.4} rad (tolerance {tolerance:.4} rad)")]
    StartsAway {
        /// Joint index.
        joint: usize,
        /// The first point's position, rad.
        start: f64,
        /// The measured position, rad.
        measured: f64,
        /// The tolerance, rad.
        tolerance: f64,
    },
    /// `start_utime` lies too far in the past on the bridge clock.
    #[error("stale: start_utime is {age_s:.3} s before the bridge clock, more than {max_age_s:.3} s (start_utime is on the bridge clock, ARM_STATUS.bridge_time_s)")]
    Stale {
        /// How long ago it started, s.
        age_s: f64,
        /// The limit, s.
        max_age_s: f64,
    },
    /// `start_utime` lies too far in the future on the bridge clock.
    #[error("start_utime is {ahead_s:.3} s ahead of the bridge clock, more than {max_s:.3} s (start_utime is on the bridge clock, ARM_STATUS.bridge_time_s)")]
    TooFarAhead {
        /// How far ahead, s.
        ahead_s: f64,
        /// The limit, s.
        max_s: f64,
    },
}

/// A trajectory that passed every check.
#[derive(Clone, Debug, PartialEq)]
pub struct Admitted {
    /// The message's `trajectory_id`.
    pub id: i64,
    /// The samples as the planners' curve type (cubic Hermite between them).
    pub curve: Curve,
    /// Bridge time (µs) of its t = 0; `None`: the next cycle (a `start_utime`
    /// of 0, or one already past by less than `max_age_s`).
    pub start_us: Option<i64>,
    /// How late `start_utime` was, s (0 when on time or 0 = now).
    pub late_s: f64,
}

/// The admission check of one kind of arm (see the module docs).
#[derive(Clone, Debug, PartialEq)]
pub struct Admission {
    limits: JointLimits,
    config: AdmissionConfig,
}

impl Admission {
    /// Admits inside `urdf` (the arm's URDF limits) narrowed and scaled by `config`.
    pub fn new(urdf: JointLimits, config: AdmissionConfig) -> Result<Admission, ConfigError> {
        let check = |field, value: f64, ok: bool, expected| {
            if ok && value.is_finite() {
                Ok(())
            } else {
                Err(ConfigError {
                    field,
                    value,
                    expected,
                })
            }
        };
        let c = &config;
        check(
            "velocity_scale",
            c.velocity_scale,
            c.velocity_scale > 0.0 && c.velocity_scale <= 1.0,
            "a fraction in (0, 1]",
        )?;
        check(
            "position_margin_rad",
            c.position_margin_rad,
            c.position_margin_rad >= 0.0,
            "0 or more",
        )?;
        for (field, v) in [
            ("start_tolerance_rad", c.start_tolerance_rad),
            ("max_age_s", c.max_age_s),
            ("max_ahead_s", c.max_ahead_s),
            ("max_duration_s", c.max_duration_s),
        ] {
            check(field, v, v >= 0.0, "0 or more")?;
        }
        let limits = urdf
            .with_position_margin(c.position_margin_rad)
            .with_velocity_scale(c.velocity_scale);
        if (0..DOF).any(|j| limits.lower[j] >= limits.upper[j]) {
            return Err(ConfigError {
                field: "position_margin_rad",
                value: c.position_margin_rad,
                expected: "less than half of every joint's range",
            });
        }
        Ok(Admission { limits, config })
    }

    /// The iiwa 14 of `models/iiwa14.urdf` with the defaults.
    pub fn iiwa14() -> Admission {
        Admission {
            limits: JointLimits::iiwa14()
                .with_position_margin(DEFAULT_POSITION_MARGIN_DEG.to_radians()),
            config: AdmissionConfig::default(),
        }
    }

    /// The limits admitted (URDF narrowed and scaled).
    pub fn limits(&self) -> &JointLimits {
        &self.limits
    }

    /// The configuration.
    pub fn config(&self) -> &AdmissionConfig {
        &self.config
    }

    /// Checks `msg` for arm `arm`, whose measured position is `measured`, at
    /// bridge time `bridge_now_us` (µs on the bridge clock).
    pub fn admit(
        &self,
        msg: &JointTrajectory,
        arm: &str,
        measured: &[f64],
        bridge_now_us: i64,
    ) -> Result<Admitted, Refusal> {
        if msg.arm != arm {
            return Err(Refusal::WrongArm {
                expected: arm.to_string(),
                found: msg.arm.clone(),
            });
        }
        if msg.num_joints as i64 != DOF as i64 {
            return Err(Refusal::WrongJointCount {
                expected: DOF,
                found: msg.num_joints as i64,
            });
        }
        if msg.num_points < 1 {
            return Err(Refusal::NoPoints {
                found: msg.num_points as i64,
            });
        }
        let n = msg.num_points as usize;
        let shape = |field: String, len: usize, expected: usize| {
            if len == expected {
                Ok(())
            } else {
                Err(Refusal::Shape {
                    field,
                    len,
                    expected,
                })
            }
        };
        shape("time_s".into(), msg.time_s.len(), n)?;
        shape("position".into(), msg.position.len(), n)?;
        shape("velocity".into(), msg.velocity.len(), n)?;
        let mut pos = Vec::with_capacity(n);
        let mut vel = Vec::with_capacity(n);
        for i in 0..n {
            shape(format!("position[{i}]"), msg.position[i].len(), DOF)?;
            shape(format!("velocity[{i}]"), msg.velocity[i].len(), DOF)?;
            let p: [f64; DOF] = std::array::from_fn(|j| msg.position[i][j]);
            let v: [f64; DOF] = std::array::from_fn(|j| msg.velocity[i][j]);
            let t = msg.time_s[i];
            if !t.is_finite() || p.iter().chain(&v).any(|x| !x.is_finite()) {
                return Err(Refusal::NotFinite { point: i });
            }
            let previous = if i == 0 { 0.0 } else { msg.time_s[i - 1] };
            if (i == 0 && t < 0.0) || (i > 0 && t <= previous) {
                return Err(Refusal::TimesNotIncreasing {
                    point: i,
                    t,
                    previous,
                });
            }
            pos.push(p);
            vel.push(v);
        }
        let duration_s = msg.time_s[n - 1];
        if duration_s > self.config.max_duration_s {
            return Err(Refusal::TooLong {
                duration_s,
                max_s: self.config.max_duration_s,
            });
        }
        check_limits(&msg.time_s, &pos, &vel, &self.limits)?;
        let tolerance = self.config.start_tolerance_rad;
        for (j, (&start, &m)) in pos[0].iter().zip(measured).enumerate() {
            // NaN measured counts as away: nothing is known of the arm.
            let away = (start - m).abs();
            if away.is_nan() || away > tolerance {
                return Err(Refusal::StartsAway {
                    joint: j,
                    start,
                    measured: m,
                    tolerance,
                });
            }
        }
        let (start_us, late_s) = if msg.start_utime == 0 {
            (None, 0.0)
        } else {
            let ahead_s = (msg.start_utime - bridge_now_us) as f64 * 1e-6;
            if -ahead_s > self.config.max_age_s {
                return Err(Refusal::Stale {
                    age_s: -ahead_s,
                    max_age_s: self.config.max_age_s,
                });
            }
            if ahead_s > self.config.max_ahead_s {
                return Err(Refusal::TooFarAhead {
                    ahead_s,
                    max_s: self.config.max_ahead_s,
                });
            }
            if ahead_s > 0.0 {
                (Some(msg.start_utime), 0.0)
            } else {
                (None, -ahead_s)
            }
        };
        // Sizes, finiteness and times were checked above, so this cannot fail.
        let curve = Curve::from_arrays(&msg.time_s, &pos, &vel)
            .map_err(|_| Refusal::NotFinite { point: 0 })?;
        Ok(Admitted {
            id: msg.trajectory_id,
            curve,
            start_us,
            late_s,
        })
    }
}

/// The exact bounds of every cubic segment (positions at the samples and
/// the stationary points, speeds at the samples and the inflections,
/// accelerations at the segment ends, where a cubic's are largest).
fn check_limits(
    times: &[f64],
    pos: &[[f64; DOF]],
    vel: &[[f64; DOF]],
    l: &JointLimits,
) -> Result<(), Refusal> {
    let vmax = |j: usize| l.velocity[j] * (1.0 + LIMIT_TOLERANCE) + 1e-9;
    let amax = |j: usize| l.acceleration[j] * (1.0 + LIMIT_TOLERANCE) + 1e-9;
    let check_p = |j: usize, t: f64, value: f64| {
        if value < l.lower[j] - POSITION_TOLERANCE || value > l.upper[j] + POSITION_TOLERANCE {
            Err(Refusal::PositionLimit {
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
            Err(Refusal::VelocityLimit {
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
            let c = HermiteSegment::new(h, pos[i - 1][j], vel[i - 1][j], pos[i][j], vel[i][j]);
            for s in c.stationary().into_iter().flatten() {
                check_p(j, t0 + s * h, c.position(&HermiteBasis::at(s)))?;
            }
            if let Some(s) = c.speed_extreme().filter(|s| *s > 0.0 && *s < 1.0) {
                check_v(j, t0 + s * h, c.velocity_at(s))?;
            }
            for s in [0.0, 1.0] {
                let a = c.acceleration_at(s);
                if a.abs() > amax(j) {
                    return Err(Refusal::AccelerationLimit {
                        joint: j,
                        t: t0 + s * h,
                        value: a,
                        max: l.acceleration[j],
                    });
                }
            }
        }
    }
    Ok(())
}

#[cfg(test)]
#[path = "admission_tests.rs"]
mod tests;
