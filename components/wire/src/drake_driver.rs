//! The rules drake-iiwa-driver keeps for `IIWA_COMMAND`, in one place: the
//! hardware bridge times its start-up by them, and both emulations of the
//! driver (`tma-iiwa-driver-emu` in `tma-hw-bridge`, the sim bridge's
//! `--iiwa-driver`) judge every command with [`check_command`].
//!
//! The real driver aborts when a command arrives within
//! [`START_COMMAND_GUARD_S`] of its first status, or has the wrong joint
//! count or a non-finite value; the latest command wins (nothing is
//! queued). What an emulator does with a broken rule is its own: the hardware
//! emulator aborts as the driver does, the sim bridge refuses the command
//! and logs it. Two checks the driver leaves to the controller are options
//! ([`CommandChecks`]): joint limits (the sim's) and a largest setpoint step
//! (the hardware emulator's stand-in for the controller's motion
//! supervision).

use tma_lcmtypes::drake::LcmtIiwaCommand;

/// The start-up guard of drake-iiwa-driver (`--start_command_guard`), s: a
/// command this soon after the driver's first status aborts it.
pub const START_COMMAND_GUARD_S: f64 = 0.25;

/// Checks an emulator adds to the driver's own (see the module docs).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct CommandChecks<'a> {
    /// One (lower, upper) range per joint, rad: a setpoint outside is refused.
    pub limits: Option<&'a [(f64, f64)]>,
    /// The previous setpoint (one per joint) and the largest step from it
    /// accepted in one command, rad.
    pub max_step: Option<(&'a [f64], f64)>,
}

/// A command the driver does not take: why the real one would abort (or, for
/// the optional checks, why an emulator refuses it).
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum DriverAbort {
    /// A command came within the start-up guard of the first status (the
    /// hardware emulator counts one before any status as 0 s after it).
    #[error("command {after_s:.3} s after the first status, within the driver's {guard_s} s start-up window")]
    TooEarly {
        /// Time from the first status, s.
        after_s: f64,
        /// The window, s ([`START_COMMAND_GUARD_S`]).
        guard_s: f64,
    },
    /// A command before the driver sent any status.
    #[error("command before the first status")]
    BeforeFirstStatus,
    /// The command's size is not the driver's.
    #[error("command has {found} joint positions, the driver has {expected} joints")]
    JointCount {
        /// Joints of the driver.
        expected: usize,
        /// `num_joints` of the command.
        found: i32,
        /// Length of `joint_position`.
        positions: usize,
    },
    /// A NaN or infinite setpoint.
    #[error("command joint {joint} is not finite")]
    NotFinite {
        /// The joint, 0-based over all arms.
        joint: usize,
    },
    /// A setpoint outside its joint's range ([`CommandChecks::limits`]).
    #[error("command joint {joint} = {value} rad outside [{lower:.4}, {upper:.4}]")]
    OutOfLimits {
        /// The joint, 0-based over all arms.
        joint: usize,
        /// The setpoint, rad.
        value: f64,
        /// Lower limit, rad.
        lower: f64,
        /// Upper limit, rad.
        upper: f64,
    },
    /// The setpoint jumped ([`CommandChecks::max_step`]).
    #[error("setpoint of joint {joint} jumped {step:.4} rad in one command (limit {limit})")]
    Jump {
        /// The joint.
        joint: usize,
        /// The change, rad.
        step: f64,
        /// The limit, rad.
        limit: f64,
    },
}

/// Judges `cmd` for a driver of `dof` joints whose first status went out
/// `first_status_age_s` ago (`None`: no status yet), in this order: the
/// start-up guard, the joint count (`num_joints` and the array), finite
/// values, then the optional limits and step. Pure, allocation-free.
pub fn check_command(
    cmd: &LcmtIiwaCommand,
    dof: usize,
    first_status_age_s: Option<f64>,
    checks: &CommandChecks,
) -> Result<(), DriverAbort> {
    let after_s = first_status_age_s.ok_or(DriverAbort::BeforeFirstStatus)?;
    if after_s < START_COMMAND_GUARD_S {
        return Err(DriverAbort::TooEarly {
            after_s,
            guard_s: START_COMMAND_GUARD_S,
        });
    }
    let q = &cmd.joint_position;
    if cmd.num_joints as i64 != dof as i64 || q.len() != dof {
        return Err(DriverAbort::JointCount {
            expected: dof,
            found: cmd.num_joints,
            positions: q.len(),
        });
    }
    if let Some(joint) = q.iter().position(|x| !x.is_finite()) {
        return Err(DriverAbort::NotFinite { joint });
    }
    if let Some(limits) = checks.limits {
        for (joint, (&value, &(lower, upper))) in q.iter().zip(limits).enumerate() {
            if !(value >= lower && value <= upper) {
                return Err(DriverAbort::OutOfLimits {
                    joint,
                    value,
                    lower,
                    upper,
                });
            }
        }
    }
    if let Some((previous, limit)) = checks.max_step {
        for (joint, (a, b)) in previous.iter().zip(q).enumerate() {
            let step = (a - b).abs();
            if step > limit {
                return Err(DriverAbort::Jump { joint, step, limit });
            }
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn cmd(q: Vec<f64>) -> LcmtIiwaCommand {
        LcmtIiwaCommand {
            utime: 0,
            num_joints: q.len() as i32,
            joint_position: q,
            num_torques: 0,
            joint_torque: vec![],
        }
    }

    #[test]
    fn each_rule_in_order() {
        let none = CommandChecks::default();
        let ok = cmd(vec![0.1; 14]);
        assert_eq!(
            check_command(&ok, 14, None, &none),
            Err(DriverAbort::BeforeFirstStatus)
        );
        assert!(matches!(
            check_command(&ok, 14, Some(0.2), &none),
            Err(DriverAbort::TooEarly { .. })
        ));
        assert_eq!(
            check_command(&ok, 14, Some(START_COMMAND_GUARD_S), &none),
            Ok(())
        );
        assert!(matches!(
            check_command(&cmd(vec![0.1; 7]), 14, Some(1.0), &none),
            Err(DriverAbort::JointCount {
                expected: 14,
                found: 7,
                ..
            })
        ));
        let mut nan = vec![0.1; 14];
        nan[3] = f64::NAN;
        assert_eq!(
            check_command(&cmd(nan), 14, Some(1.0), &none),
            Err(DriverAbort::NotFinite { joint: 3 })
        );
        let limits = [(-0.05, 0.05); 14];
        let with_limits = CommandChecks {
            limits: Some(&limits),
            ..none
        };
        assert!(matches!(
            check_command(&ok, 14, Some(1.0), &with_limits),
            Err(DriverAbort::OutOfLimits { joint: 0, .. })
        ));
        let previous = [0.0; 14];
        let with_step = CommandChecks {
            max_step: Some((&previous, 0.05)),
            ..none
        };
        assert!(matches!(
            check_command(&ok, 14, Some(1.0), &with_step),
            Err(DriverAbort::Jump { joint: 0, .. })
        ));
    }
}
