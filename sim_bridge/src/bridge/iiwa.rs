//! drake-iiwa-driver emulation (`--iiwa-driver`): `IIWA_STATUS` out, `IIWA_COMMAND` in.
//!
//! As the real driver with N arms: one `lcmt_iiwa_status` with 7·N joints
//! (the first arm's joints 0–6, the second's 7–13) every 5 ms of the bridge
//! clock, stamped with the bridge clock in µs; `IIWA_COMMAND` carries 7·N
//! joint positions, applied as position setpoints (the latest command wins,
//! nothing is queued). The real driver aborts when a command arrives within
//! 0.25 s of its first status; this one refuses such a command and logs it
//! (it does not exit). A command with the wrong joint count, a non-finite
//! value or a value outside the joint limits is refused whole and logged.

use tma_lcmtypes::drake::{LcmtIiwaCommand, LcmtIiwaStatus};

use crate::physics::CellSim;

/// The start-up guard of drake-iiwa-driver (`--start_command_guard`), s.
pub const START_COMMAND_GUARD_S: f64 = 0.25;

/// The emulated driver's state.
#[derive(Debug, Default)]
pub struct IiwaEmu {
    first_status: Option<f64>,
    last_command: Option<f64>,
    status: LcmtIiwaStatus,
    scratch: Vec<f64>,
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
    pub fn command(&mut self, sim: &mut CellSim, msg: &LcmtIiwaCommand) -> Result<(), String> {
        let now = sim.time();
        match self.first_status {
            Some(t) if now >= t + START_COMMAND_GUARD_S => {}
            first => {
                self.refused_early += 1;
                return Err(match first {
                    Some(t) => format!(
                        "IIWA_COMMAND {:.3} s after the first IIWA_STATUS, within the driver's {START_COMMAND_GUARD_S} s start guard (the real driver aborts)",
                        now - t
                    ),
                    None => "IIWA_COMMAND before the first IIWA_STATUS (the real driver aborts)".into(),
                });
            }
        }
        let dof: usize = sim.layout().arms.iter().map(|a| a.joints.len()).sum();
        if msg.num_joints as i64 != dof as i64 || msg.joint_position.len() != dof {
            self.refused_bad += 1;
            return Err(format!(
                "IIWA_COMMAND with {} joint positions, the driver has {dof}",
                msg.joint_position.len()
            ));
        }
        // Check every arm before applying any, so a bad command moves nothing.
        let mut at = 0;
        for k in 0..sim.layout().arms.len() {
            let l = &sim.layout().arms[k];
            for (j, (&v, &(lo, hi))) in msg.joint_position[at..at + l.joints.len()]
                .iter()
                .zip(&l.limits)
                .enumerate()
            {
                if !(v >= lo && v <= hi) {
                    self.refused_bad += 1;
                    return Err(format!(
                        "IIWA_COMMAND joint {} = {v} rad outside [{lo:.4}, {hi:.4}] ({} arm joint {j})",
                        at + j,
                        l.name
                    ));
                }
            }
            at += l.joints.len();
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
