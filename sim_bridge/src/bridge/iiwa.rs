//! drake-iiwa-driver emulation (`--iiwa-driver`): `IIWA_STATUS` out, `IIWA_COMMAND` in.
//!
//! As the real driver with N arms: one `lcmt_iiwa_status` with 7·N joints
//! (the first arm's joints 0–6, the second's 7–13) every 5 ms of the bridge
//! clock, stamped with the bridge clock in µs; `IIWA_COMMAND` carries 7·N
//! joint positions, applied as position setpoints (the latest command wins,
//! nothing is queued). The rules are drake-iiwa-driver's, shared with the
//! hardware emulator (`tma_wire::drake_driver`): the real driver aborts when
//! a command arrives within [`START_COMMAND_GUARD_S`] of its first status;
//! this one refuses such a command and logs it (it does not exit). A
//! command with the wrong joint count, a non-finite value or a value
//! outside the joint limits is refused whole and logged.

use tma_lcmtypes::drake::{LcmtIiwaCommand, LcmtIiwaStatus};
pub use tma_wire::drake_driver::START_COMMAND_GUARD_S;
use tma_wire::drake_driver::{check_command, CommandChecks, DriverAbort};

use crate::physics::{CellLayout, CellSim};

/// The emulated driver's state.
#[derive(Debug, Default)]
pub struct IiwaEmu {
    first_status: Option<f64>,
    last_command: Option<f64>,
    status: LcmtIiwaStatus,
    scratch: Vec<f64>,
    /// Every arm's joint ranges in command order, rad (filled at the first command).
    limits: Vec<(f64, f64)>,
    /// Commands refused for arriving within the start-up guard.
    pub refused_early: u64,
    /// Commands refused for their content.
    pub refused_bad: u64,
}

impl IiwaEmu {
    /// Bridge time (s) of the last command applied, if any.
    pub fn last_command(&self) -> Option<f64> {
        self.last_command
    }

    /// Forgets the last command (after it went stale).
    pub fn clear_command(&mut self) {
        self.last_command = None;
    }

    /// `IIWA_STATUS` of the cell now (buffers reused; remembers the first status time).
    pub fn status(&mut self, sim: &CellSim) -> &LcmtIiwaStatus {
        let now = sim.time();
        self.first_status.get_or_insert(now);
        let arms = sim.layout().arms.len();
        let dof: usize = sim.layout().arms.iter().map(|a| a.joints.len()).sum();
        let s = &mut self.status;
        s.utime = (now * 1e6).round() as i64;
        s.num_joints = dof as i32;
        for v in [
            &mut s.joint_position_measured,
            &mut s.joint_velocity_estimated,
            &mut s.joint_position_commanded,
            &mut s.joint_position_ipo,
            &mut s.joint_torque_measured,
            &mut s.joint_torque_commanded,
            &mut s.joint_torque_external,
        ] {
            v.resize(dof, 0.0);
        }
        let mut at = 0;
        for k in 0..arms {
            let n = sim.layout().arms[k].joints.len();
            let r = at..at + n;
            let _ = sim.arm_joints_into(k, &mut s.joint_position_measured[r.clone()]);
            let _ = sim.arm_velocities_into(k, &mut s.joint_velocity_estimated[r.clone()]);
            let _ = sim.arm_setpoint_into(k, &mut s.joint_position_commanded[r.clone()]);
            let _ = sim.arm_torques_into(k, &mut s.joint_torque_measured[r.clone()]);
            at += n;
        }
        s.joint_position_ipo
            .copy_from_slice(&s.joint_position_commanded);
        s.joint_torque_commanded
            .copy_from_slice(&s.joint_torque_measured);
        s.joint_torque_external.fill(0.0);
        &self.status
    }

    /// Applies a command to the arms; `Err` says why it was refused (the arms keep their setpoints).
    /// The rules are drake-iiwa-driver's ([`check_command`]) plus the joint limits.
    pub fn command(&mut self, sim: &mut CellSim, msg: &LcmtIiwaCommand) -> Result<(), String> {
        let now = sim.time();
        let layout = sim.layout();
        let dof: usize = layout.arms.iter().map(|a| a.joints.len()).sum();
        if self.limits.len() != dof {
            self.limits = layout
                .arms
                .iter()
                .flat_map(|a| a.limits.iter().copied())
                .collect();
        }
        let checks = CommandChecks {
            limits: Some(&self.limits),
            max_step: None,
        };
        let age = self.first_status.map(|t| now - t);
        if let Err(abort) = check_command(msg, dof, age, &checks) {
            let early = matches!(
                abort,
                DriverAbort::TooEarly { .. } | DriverAbort::BeforeFirstStatus
            );
            if early {
                self.refused_early += 1;
            } else {
                self.refused_bad += 1;
            }
            return Err(refusal(&abort, layout));
        }
        let mut at = 0;
        for k in 0..sim.layout().arms.len() {
            let n = sim.layout().arms[k].joints.len();
            self.scratch.clear();
            self.scratch
                .extend_from_slice(&msg.joint_position[at..at + n]);
            sim.command_position(k, &self.scratch)
                .map_err(|e| e.to_string())?;
            at += n;
        }
        self.last_command = Some(now);
        Ok(())
    }
}

/// The log text of a refused command, naming the arm of a joint.
fn refusal(abort: &DriverAbort, layout: &CellLayout) -> String {
    // The arm and its own joint index of joint `joint` of the command.
    let arm_joint = |joint: usize| {
        let mut at = 0;
        for arm in &layout.arms {
            if joint < at + arm.joints.len() {
                return (arm.name.as_str(), joint - at);
            }
            at += arm.joints.len();
        }
        ("no", joint)
    };
    match *abort {
        DriverAbort::BeforeFirstStatus => {
            "IIWA_COMMAND before the first IIWA_STATUS (the real driver aborts)".into()
        }
        DriverAbort::TooEarly { after_s, guard_s } => format!(
            "IIWA_COMMAND {after_s:.3} s after the first IIWA_STATUS, within the driver's {guard_s} s start guard (the real driver aborts)"
        ),
        DriverAbort::JointCount {
            expected,
            positions,
            ..
        } => format!("IIWA_COMMAND with {positions} joint positions, the driver has {expected}"),
        DriverAbort::NotFinite { joint } => {
            let (name, j) = arm_joint(joint);
            format!("IIWA_COMMAND joint {joint} is not finite ({name} arm joint {j})")
        }
        DriverAbort::OutOfLimits {
            joint,
            value,
            lower,
            upper,
        } => {
            let (name, j) = arm_joint(joint);
            format!(
                "IIWA_COMMAND joint {joint} = {value} rad outside [{lower:.4}, {upper:.4}] ({name} arm joint {j})"
            )
        }
        DriverAbort::Jump { .. } => format!("IIWA_COMMAND refused: {abort}"),
    }
}
