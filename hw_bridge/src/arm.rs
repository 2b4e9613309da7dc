//! [`ArmController`]: one arm's side of the bridge, pure (no I/O, no clock of
//! its own): takes the measured joints of each driver cycle, admits or refuses
//! trajectories, and produces the next setpoint through the [`StepLimiter`].
//!
//! States, as `ARM_STATUS_<ARM>.state` reports them:
//! * `IDLE`: holding the last setpoint (at start: the measured position, never
//!   zero); also after a trajectory finished (progress 1).
//! * `EXECUTING`: following a trajectory at the driver's clock; before its
//!   start time it holds the first point. A start time already past (by
//!   less than `max_age_s`) starts the trajectory on the next cycle, late but
//!   whole, instead of jumping into its middle. Start times are on the
//!   driver's clock (`IIWA_STATUS.utime`, the KUKA controller's), the clock
//!   `ARM_STATUS.bridge_time_s` reports; the host's clock plays no part.
//! * `HOLDING`: a hold (e-stop, lost heartbeat, stale status) ended the
//!   trajectory; the setpoint brakes to rest within the acceleration limits
//!   ([`ArmController::hold`]) or stays where it was ([`ArmController::freeze`],
//!   for a driver that was silent and so has not moved). Trajectories are
//!   refused until the bridge releases the hold.
//! * `REFUSED`: the last trajectory was refused (the message says why); a
//!   refusal also ends a running trajectory with a braking stop, since the
//!   planner that sent it is out of step with the arm.

use crate::error::{Error, Result};
use crate::limiter::StepLimiter;
use crate::limits::DOF;
use crate::trajectory::Trajectory;
use tma_lcmtypes::tma::{ArmStatus, JointTrajectory};
use tma_wire::Admission;

/// What one arm accepts.
#[derive(Clone, Debug, PartialEq)]
pub struct ArmConfig {
    /// The arm's name in messages (`left`, `right`).
    pub name: String,
    /// The admission check both bridges share (limits, start tolerance, age,
    /// ahead and duration limits).
    pub admission: Admission,
    /// The largest setpoint change per command, as time at the velocity limit, s
    /// (the driver's 5 ms period plus slack for a late cycle).
    pub step_s: f64,
}

impl ArmConfig {
    /// The iiwa 14 under drake-iiwa-driver: the shared admission defaults
    /// ([`tma_wire::AdmissionConfig::default`]) and a 7.5 ms step.
    pub fn iiwa14(name: &str) -> ArmConfig {
        ArmConfig {
            name: name.to_string(),
            admission: Admission::iiwa14(),
            step_s: 0.0075,
        }
    }
}

struct Active {
    traj: Trajectory,
    /// Driver time (µs) of the trajectory's t = 0; `None` until the next cycle.
    start: Option<i64>,
}

/// One arm (see the module docs).
pub struct ArmController {
    cfg: ArmConfig,
    limiter: StepLimiter,
    measured: [f64; DOF],
    setpoint: [f64; DOF],
    /// Setpoint velocity of the last cycle, rad/s (braking starts from it).
    velocity: [f64; DOF],
    initialized: bool,
    last_utime: Option<i64>,
    active: Option<Active>,
    braking: bool,
    /// Inside a hold (the state may say REFUSED for a trajectory sent meanwhile).
    held: bool,
    state: i8,
    trajectory_id: i64,
    progress: f64,
    message: String,
}

impl ArmController {
    /// An arm that knows nothing yet; it commands nothing until [`ArmController::init`].
    pub fn new(cfg: ArmConfig) -> ArmController {
        let limiter = StepLimiter::new(cfg.admission.limits(), cfg.step_s);
        let mut message = String::with_capacity(512);
        message.push_str("waiting for IIWA_STATUS");
        ArmController {
            cfg,
            limiter,
            measured: [0.0; DOF],
            setpoint: [0.0; DOF],
            velocity: [0.0; DOF],
            initialized: false,
            last_utime: None,
            active: None,
            braking: false,
            held: false,
            state: ArmStatus::STATE_IDLE,
            trajectory_id: 0,
            progress: 0.0,
            message,
        }
    }

    /// The arm's configuration.
    pub fn config(&self) -> &ArmConfig {
        &self.cfg
    }

    /// Takes the measured position as the setpoint (before the first command,
    /// and on every status while the driver's start-up window lasts).
    pub fn init(&mut self, measured: &[f64], utime: i64) {
        self.measured.copy_from_slice(&measured[..DOF]);
        self.setpoint = self.measured;
        self.velocity = [0.0; DOF];
        self.last_utime = Some(utime);
        if !self.initialized {
            self.initialized = true;
            self.set_message("holding the measured position");
        }
    }

    /// Admits `msg` or says why not. `bridge_now_us` is the driver's clock
    /// now (µs: the last `IIWA_STATUS.utime` advanced by the time since, the
    /// clock of `start_utime`); `blocked` is the bridge's current hold reason, if any.
    pub fn accept(
        &mut self,
        msg: &JointTrajectory,
        bridge_now_us: i64,
        blocked: Option<&str>,
    ) -> Result<()> {
        let res = self.admit(msg, bridge_now_us, blocked);
        match &res {
            Ok(()) => {}
            Err(e) => {
                if self.active.take().is_some() {
                    self.braking = true;
                }
                self.state = ArmStatus::STATE_REFUSED;
                self.trajectory_id = msg.trajectory_id;
                self.progress = 0.0;
                let text = format!("refused trajectory {}: {e}", msg.trajectory_id);
                self.set_message(&text);
            }
        }
        res
    }

    fn admit(
        &mut self,
        msg: &JointTrajectory,
        bridge_now_us: i64,
        blocked: Option<&str>,
    ) -> Result<()> {
        if let Some(reason) = blocked {
            return Err(Error::Holding {
                reason: reason.to_string(),
            });
        }
        if !self.initialized || self.last_utime.is_none() {
            return Err(Error::NoStatus);
        }
        let admitted =
            self.cfg
                .admission
                .admit(msg, &self.cfg.name, &self.measured, bridge_now_us)?;
        let traj = Trajectory::from(admitted);
        self.trajectory_id = traj.id;
        self.progress = 0.0;
        self.state = ArmStatus::STATE_EXECUTING;
        self.braking = false;
        self.active = Some(Active {
            start: traj.start_us,
            traj,
        });
        self.set_message("executing");
        Ok(())
    }

    /// One driver cycle: the measured joints at driver time `utime` (µs) in,
    /// the setpoint to command out. Allocates nothing.
    pub fn step(&mut self, measured: &[f64], utime: i64) -> &[f64; DOF] {
        self.measured.copy_from_slice(&measured[..DOF]);
        if !self.initialized {
            self.init(measured, utime);
            return &self.setpoint;
        }
        let dt = self
            .last_utime
            .map(|t| (utime - t) as f64 * 1e-6)
            .unwrap_or(0.0)
            .clamp(0.0, 0.1);
        self.last_utime = Some(utime);
        let mut target = self.setpoint;
        let mut finished = false;
        if let Some(a) = &mut self.active {
            let start = *a.start.get_or_insert(utime);
            let t = (utime - start) as f64 * 1e-6;
            let mut qd = [0.0; DOF];
            a.traj.sample(t, &mut target, &mut qd);
            let d = a.traj.duration_s();
            self.progress = if d > 0.0 {
                (t / d).clamp(0.0, 1.0)
            } else {
                1.0
            };
            finished = t >= d;
        } else if self.braking {
            let mut moving = false;
            let accel = &self.cfg.admission.limits().acceleration;
            for (j, t) in target.iter_mut().enumerate() {
                let v = self.velocity[j];
                let v = (v.abs() - accel[j] * dt).max(0.0).copysign(v);
                *t = self.setpoint[j] + v * dt;
                moving |= v != 0.0;
            }
            self.braking = moving;
        }
        let mut out = [0.0; DOF];
        self.limiter.limit(&self.setpoint, &target, &mut out);
        for ((v, o), s) in self.velocity.iter_mut().zip(&out).zip(&self.setpoint) {
            *v = if dt > 0.0 { (o - s) / dt } else { 0.0 };
        }
        self.setpoint = out;
        if finished {
            self.active = None;
            self.state = ArmStatus::STATE_IDLE;
            self.progress = 1.0;
            self.set_message("trajectory done");
        }
        &self.setpoint
    }

    /// Ends any trajectory and brakes to rest: state `HOLDING` with `reason`.
    pub fn hold(&mut self, reason: &str) {
        self.stop(reason, true);
    }

    /// Ends any trajectory and keeps the setpoint where it is: state `HOLDING`.
    pub fn freeze(&mut self, reason: &str) {
        self.stop(reason, false);
    }

    fn stop(&mut self, reason: &str, brake: bool) {
        self.active = None;
        self.braking = brake && self.velocity.iter().any(|v| *v != 0.0);
        if !brake {
            self.velocity = [0.0; DOF];
        }
        self.held = true;
        self.state = ArmStatus::STATE_HOLDING;
        self.set_message(reason);
    }

    /// Ends a hold: `IDLE` (the setpoint stays), saying why; also when a
    /// trajectory refused during the hold made the state `REFUSED`.
    pub fn release(&mut self, why: &str) {
        if self.held {
            self.held = false;
            self.state = ArmStatus::STATE_IDLE;
            self.set_message(why);
        }
    }

    fn set_message(&mut self, text: &str) {
        if self.message != text {
            self.message.clear();
            self.message.push_str(text);
        }
    }

    /// Whether a first status has been seen.
    pub fn initialized(&self) -> bool {
        self.initialized
    }
    /// The current setpoint, rad.
    pub fn setpoint(&self) -> &[f64; DOF] {
        &self.setpoint
    }
    /// The last measured position, rad.
    pub fn measured(&self) -> &[f64; DOF] {
        &self.measured
    }
    /// One of `ArmStatus::STATE_*`.
    pub fn state(&self) -> i8 {
        self.state
    }
    /// The trajectory executing or last executed (or refused); 0 for none.
    pub fn trajectory_id(&self) -> i64 {
        self.trajectory_id
    }
    /// Fraction of that trajectory done.
    pub fn progress(&self) -> f64 {
        self.progress
    }
    /// Why the arm is in its state.
    pub fn message(&self) -> &str {
        &self.message
    }
    /// True while a braking stop is still slowing the setpoint.
    pub fn braking(&self) -> bool {
        self.braking
    }
}

#[cfg(test)]
#[path = "arm_tests.rs"]
mod tests;
