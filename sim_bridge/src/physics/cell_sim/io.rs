//! What the bridge reads from and writes to a [`CellSim`] beyond trajectories:
//! an arm's status, velocities, setpoints, torques, fingers, fixed position
//! setpoints (a driver's command), braking stops and holding where it is.

use super::super::braking::Braking;
use super::super::error::PhysicsError;
use super::super::status::{ArmStatus, GripperCommand};
use super::super::trajectory::Setpoint;
use super::CellSim;

/// Joints of the largest arm whose setpoint is read without allocating.
const MAX_DOF: usize = 16;

impl CellSim {
    /// Measured joint velocities of an arm into `out` (no allocation).
    pub fn arm_velocities_into(&self, arm: usize, out: &mut [f64]) -> Result<(), PhysicsError> {
        self.arm_checked(arm)?;
        for (o, &i) in out.iter_mut().zip(&self.layout.arms[arm].dofs) {
            *o = self.data.qvel()[i];
        }
        Ok(())
    }

    /// Everything the cell reports about an arm (allocates its vectors).
    pub fn arm_status(&self, arm: usize) -> Result<ArmStatus, PhysicsError> {
        self.arm_checked(arm)?;
        let l = &self.layout.arms[arm];
        let rt = &self.arms[arm];
        let mut s = vec![Setpoint::default(); l.joints.len()];
        rt.setpoint_at(self.data.time(), &mut s);
        let q_setpoint = s.iter().map(|s| s.q).collect();
        Ok(ArmStatus {
            time: self.data.time(),
            q: l.qpos.iter().map(|&i| self.data.qpos()[i]).collect(),
            qd: l.dofs.iter().map(|&i| self.data.qvel()[i]).collect(),
            q_setpoint,
            trajectory: self.progress(arm),
            gripper: rt.gripper,
            holding: self.holding(arm),
        })
    }

    /// The servo's current position setpoint of an arm into `out` (no allocation).
    pub fn arm_setpoint_into(&self, arm: usize, out: &mut [f64]) -> Result<(), PhysicsError> {
        self.arm_checked(arm)?;
        let rt = &self.arms[arm];
        let mut sp = [Setpoint::default(); MAX_DOF];
        let n = rt.hold.len().min(MAX_DOF);
        rt.setpoint_at(self.data.time(), &mut sp[..n]);
        for (o, s) in out.iter_mut().zip(&sp[..n]) {
            *o = s.q;
        }
        Ok(())
    }

    /// The last gripper command of an arm.
    pub fn gripper_command(&self, arm: usize) -> Option<GripperCommand> {
        self.arms.get(arm).map(|a| a.gripper)
    }

    /// Joint torques of an arm into `out`, N·m: what its servo applies (actuator
    /// force plus the gravity and feed-forward terms, and the joint damping,
    /// which holds the servo's damping in the generated model), as of the last step.
    pub fn arm_torques_into(&self, arm: usize, out: &mut [f64]) -> Result<(), PhysicsError> {
        self.arm_checked(arm)?;
        let (act, app) = (self.data.qfrc_actuator(), self.data.qfrc_applied());
        let passive = self.data.qfrc_passive();
        for (o, &d) in out.iter_mut().zip(&self.layout.arms[arm].dofs) {
            *o = act[d] + app[d] + passive[d];
        }
        Ok(())
    }

    /// Makes an arm servo to the fixed position `q` from the next step on
    /// (drops any trajectory): a joint setpoint, as a driver applies it.
    /// Refused when the length differs, a value is not finite or breaks a limit.
    pub fn command_position(&mut self, arm: usize, q: &[f64]) -> Result<(), PhysicsError> {
        self.joint_count_checked(arm, q.len())?;
        let l = &self.layout.arms[arm];
        for (j, (&v, &(min, max))) in q.iter().zip(&l.limits).enumerate() {
            if !(v >= min && v <= max) {
                return Err(PhysicsError::OutOfLimit {
                    arm: l.name.clone(),
                    joint: j,
                    time: self.data.time(),
                    value: v,
                    min,
                    max,
                });
            }
        }
        let rt = &mut self.arms[arm];
        rt.hold.copy_from_slice(q);
        rt.stop_motion();
        Ok(())
    }

    /// Stops an arm where it is: it servos to its measured position from now on.
    pub fn hold_here(&mut self, arm: usize) -> Result<(), PhysicsError> {
        self.arm_checked(arm)?;
        let rt = &mut self.arms[arm];
        for (h, &i) in rt.hold.iter_mut().zip(&self.layout.arms[arm].qpos) {
            *h = self.data.qpos()[i];
        }
        rt.stop_motion();
        Ok(())
    }

    /// Ends an arm's trajectory with a braking stop ([`Braking`]): from the
    /// setpoint the next step would use (position and velocity of the running
    /// trajectory, or of a braking stop already under way), every joint
    /// decelerates at `accel[j]` (rad/s², the URDF's acceleration limits) to
    /// rest and then holds there. No setpoint jump; an arm at rest holds its
    /// setpoint. Refused when the length differs or a limit is not positive.
    pub fn brake(&mut self, arm: usize, accel: &[f64]) -> Result<(), PhysicsError> {
        self.joint_count_checked(arm, accel.len())?;
        let t = self.data.time();
        let rt = &mut self.arms[arm];
        let mut from = vec![Setpoint::default(); rt.hold.len()];
        rt.setpoint_at(t, &mut from);
        let braking = Braking::new(t, &from, accel)?;
        rt.stop_motion();
        if braking.end_time() > t {
            rt.braking = Some(braking);
        } else {
            braking.rest_into(&mut rt.hold);
        }
        Ok(())
    }

    /// When an arm's braking stop comes to rest (simulated time, s); `None`
    /// when none is under way.
    pub fn braking_until(&self, arm: usize) -> Option<f64> {
        self.arms.get(arm)?.braking.as_ref().map(Braking::end_time)
    }

    /// Finger openings of an arm's gripper into `out` (one per finger actuator):
    /// 0 at the open end of its control range, 1 at the closed end. Returns how
    /// many were written and the fastest finger's speed (joint units per s).
    pub fn fingers_into(&self, arm: usize, out: &mut [f64]) -> Result<(usize, f64), PhysicsError> {
        self.arm_checked(arm)?;
        let (trn, qadr, dadr) = (
            self.model.actuator_trnid(),
            self.model.jnt_qposadr(),
            self.model.jnt_dofadr(),
        );
        let mut speed: f64 = 0.0;
        let mut n = 0;
        for (o, &(a, open, closed)) in out.iter_mut().zip(&self.layout.arms[arm].fingers) {
            let j = trn.get(2 * a).map_or(0, |&j| j.max(0) as usize);
            let q = qadr
                .get(j)
                .map_or(0.0, |&i| self.data.qpos()[i.max(0) as usize]);
            let v = dadr
                .get(j)
                .map_or(0.0, |&i| self.data.qvel()[i.max(0) as usize]);
            let span = closed - open;
            *o = if span != 0.0 {
                ((q - open) / span).clamp(0.0, 1.0)
            } else {
                0.0
            };
            speed = speed.max(v.abs());
            n += 1;
        }
        Ok((n, speed))
    }

    /// Sets the simulated time, s (non-finite values are refused): a model
    /// rebuilt for a new task continues the bridge clock of the old one.
    pub fn set_time(&mut self, time: f64) -> Result<(), PhysicsError> {
        if !time.is_finite() {
            return Err(PhysicsError::Malformed {
                reason: format!("time {time}"),
            });
        }
        self.data.set_time(time);
        Ok(())
    }

    /// Whether `piece` lies within grasp reach of `arm` ([`super::SimOptions::grasp_radius_m`]
    /// of its TCP site, else of the gripper body of its weld): the piece a
    /// close there grasps or an open there has just released. Positions of
    /// the last step's kinematics; false for an unknown arm or piece.
    pub fn in_grasp_reach(&self, arm: usize, piece: usize) -> bool {
        let (Some(l), Some(p)) = (self.layout.arms.get(arm), self.layout.pieces.get(piece)) else {
            return false;
        };
        let g = match (l.tcp_site, l.grasp_welds.iter().find(|w| w.0 == piece)) {
            (Some(site), _) => self.data.site_xpos(site),
            (None, Some(&(_, _, body))) => self.data.xpos(body),
            (None, None) => return false,
        };
        match (g, self.data.xpos(p.body)) {
            (Ok(g), Ok(c)) => {
                let d =
                    ((g[0] - c[0]).powi(2) + (g[1] - c[1]).powi(2) + (g[2] - c[2]).powi(2)).sqrt();
                d <= self.options.grasp_radius_m
            }
            _ => false,
        }
    }

    /// Whether every arm is at rest now: no trajectory started or waiting to
    /// start and unfinished, no braking stop under way, no piece held, every
    /// joint slower than `speed` (rad/s or m/s).
    pub fn at_rest(&self, speed: f64) -> bool {
        (0..self.arms.len()).all(|k| {
            let moving = self.progress(k).is_some_and(|p| !p.finished)
                || self.braking_until(k).is_some()
                || self.holding(k).is_some();
            let slow = self.layout.arms[k]
                .dofs
                .iter()
                .all(|&d| self.data.qvel().get(d).is_some_and(|v| v.abs() < speed));
            !moving && slow
        })
    }
}
