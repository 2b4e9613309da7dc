//! [`SimBridge`]: the cell behind the bridge channels, driven by whoever owns the clock.
//!
//! No I/O: bytes in ([`SimBridge::on_message`]), one physics step at a time
//! ([`SimBridge::step`]), encoded messages out through a sink
//! `(channel, bytes)`. The transport loop (`tma-sim-bridge`) decides when to
//! step; tests and benchmarks call it directly.
//!
//! Time: the bridge clock is the simulated time, s from the bridge's start
//! (`ARM_STATUS.bridge_time_s`, `CELL_STATE.sim_time_s`, `IIWA_STATUS.utime`
//! in µs). A trajectory's `start_utime` is read on that clock in µs; 0 means
//! now, a time past means now (late but whole), more than
//! [`BridgeOptions::max_ahead_s`] ahead is refused.
//!
//! Due times, in simulated time: `ARM_STATUS_<ARM>` every 5 ms (200 Hz),
//! `GRIPPER_STATUS_<ARM>` every 20 ms and at once after a command,
//! `CELL_STATE` every 20 ms (50 Hz), `IIWA_STATUS` every 5 ms with
//! `--iiwa-driver`; each at the first physics step at or after its mark,
//! stamped with that step's true time (with the cell's 2 ms step the 5 ms
//! messages come alternately 4 and 6 ms apart, 5 ms on average).
//!
//! Startup and bad input: the arms start at their home position and hold it;
//! a refused trajectory stops a running one and the arm holds where it is
//! (state `REFUSED`, the reason in `message`, the refused id in
//! `trajectory_id`); undecodable bytes are logged and dropped.

use tma_lcmtypes::channels;
use tma_lcmtypes::drake::LcmtIiwaCommand;
use tma_lcmtypes::tma::{ArmStatus, GripperCommand as GripperMsg, JointTrajectory};
use tma_lcmtypes::Message;

use super::iiwa::IiwaEmu;
use super::translate::{self, ArmReport, BusPiece, TrajectoryLimits};
use crate::physics::{CellContact, CellSim, PhysicsError};

/// What the bridge speaks and how strictly it checks.
#[derive(Debug, Clone, PartialEq)]
pub struct BridgeOptions {
    /// Speak `ARM_TRAJECTORY_`/`ARM_STATUS_`/`GRIPPER_*_<ARM>` (off when rehearsing
    /// `tma-hw-bridge`, which speaks them itself, against `--iiwa-driver`).
    pub bridge_channels: bool,
    /// Also speak drake-iiwa-driver's `IIWA_STATUS` / `IIWA_COMMAND`.
    pub iiwa_driver: bool,
    /// How far ahead of the bridge clock a `start_utime` may be, s.
    pub max_ahead_s: f64,
    /// `IIWA_COMMAND` silent this long (bridge clock, s) hands the arms back to `ARM_TRAJECTORY`.
    pub iiwa_command_timeout_s: f64,
    /// Velocity limit of each joint of each arm (cell order), rad/s; empty: unchecked.
    pub max_velocity: Vec<Vec<f64>>,
}

impl Default for BridgeOptions {
    fn default() -> Self {
        BridgeOptions {
            bridge_channels: true,
            iiwa_driver: false,
            max_ahead_s: 600.0,
            iiwa_command_timeout_s: 1.0,
            max_velocity: Vec::new(),
        }
    }
}

/// Period of `ARM_STATUS_<ARM>` and `IIWA_STATUS`, simulated s.
pub const ARM_STATUS_PERIOD_S: f64 = 0.005;
/// Period of `CELL_STATE` and `GRIPPER_STATUS_<ARM>`, simulated s.
pub const CELL_STATE_PERIOD_S: f64 = 0.02;

struct ArmChannels {
    name: String,
    trajectory: String,
    status: String,
    gripper_command: String,
    gripper_status: String,
}

/// The simulation bridge (see the module doc).
pub struct SimBridge {
    sim: CellSim,
    options: BridgeOptions,
    arms: Vec<ArmChannels>,
    names: Vec<String>,
    reports: Vec<ArmReport>,
    gripper_ids: Vec<i64>,
    gripper_faults: Vec<Option<String>>,
    gripper_due_now: Vec<bool>,
    pieces: Vec<BusPiece>,
    iiwa: IiwaEmu,
    following_iiwa: bool,
    next_status: f64,
    next_cell: f64,
    status_msg: ArmStatus,
    contacts: Vec<CellContact>,
    buf: Vec<u8>,
}

impl SimBridge {
    /// A bridge over `sim`, whose arms are named as in its layout; `pieces` says which are on the bus.
    pub fn new(sim: CellSim, pieces: Vec<BusPiece>, options: BridgeOptions) -> Self {
        let names: Vec<String> = sim.layout().arms.iter().map(|a| a.name.clone()).collect();
        let arms = names
            .iter()
            .map(|n| ArmChannels {
                name: n.clone(),
                trajectory: channels::arm_trajectory(n),
                status: channels::arm_status(n),
                gripper_command: channels::gripper_command(n),
                gripper_status: channels::gripper_status(n),
            })
            .collect();
        let k = names.len();
        SimBridge {
            sim,
            options,
            arms,
            reports: vec![
                ArmReport {
                    state: ArmStatus::STATE_IDLE,
                    trajectory_id: 0,
                    message: "holding the start position".into(),
                };
                k
            ],
            names,
            gripper_ids: vec![0; k],
            gripper_faults: vec![None; k],
            gripper_due_now: vec![false; k],
            pieces,
            iiwa: IiwaEmu::default(),
            following_iiwa: false,
            next_status: 0.0,
            next_cell: 0.0,
            status_msg: ArmStatus::default(),
            contacts: Vec::new(),
            buf: Vec::new(),
        }
    }

    /// The simulated cell.
    pub fn sim(&self) -> &CellSim {
        &self.sim
    }

    /// The simulated cell, mutably (benchmarks and tests drive it directly).
    pub fn sim_mut(&mut self) -> &mut CellSim {
        &mut self.sim
    }

    /// The bridge clock (simulated time), s.
    pub fn time(&self) -> f64 {
        self.sim.time()
    }

    /// Whether some arm is moving along a trajectory now (started, not
    /// finished): the pace rule of `--speed max` races only then.
    pub fn busy(&self) -> bool {
        (0..self.arms.len()).any(|k| {
            self.sim
                .progress(k)
                .is_some_and(|p| p.elapsed >= 0.0 && !p.finished)
        })
    }

    /// Every channel the bridge listens to, as one LCM regex.
    pub fn listen_pattern(&self) -> String {
        let mut names: Vec<String> = Vec::new();
        if self.options.bridge_channels {
            for a in &self.arms {
                names.push(a.trajectory.clone());
                names.push(a.gripper_command.clone());
            }
        }
        if self.options.iiwa_driver {
            names.push(channels::IIWA_COMMAND.to_string());
        }
        format!("({})", names.join("|"))
    }

    /// Handles one received message; bad bytes and bad content are logged, never fatal.
    pub fn on_message(&mut self, channel: &str, bytes: &[u8]) {
        if self.options.iiwa_driver && channel == channels::IIWA_COMMAND {
            match LcmtIiwaCommand::decode(bytes) {
                Ok(m) => self.on_iiwa_command(&m),
                Err(e) => tracing::warn!(%channel, "undecodable: {e}"),
            }
            return;
        }
        if !self.options.bridge_channels {
            return;
        }
        for k in 0..self.arms.len() {
            if channel == self.arms[k].trajectory {
                match JointTrajectory::decode(bytes) {
                    Ok(m) => self.on_trajectory(k, &m),
                    Err(e) => tracing::warn!(%channel, "undecodable: {e}"),
                }
                return;
            }
            if channel == self.arms[k].gripper_command {
                match GripperMsg::decode(bytes) {
                    Ok(m) => self.on_gripper(k, &m),
                    Err(e) => tracing::warn!(%channel, "undecodable: {e}"),
                }
                return;
            }
        }
        tracing::debug!(%channel, "not ours");
    }

    fn refuse(&mut self, k: usize, id: i64, reason: &str) {
        if let Err(e) = self.sim.hold_here(k) {
            tracing::error!("cannot hold {}: {e}", self.names[k]);
        }
        let r = &mut self.reports[k];
        r.state = ArmStatus::STATE_REFUSED;
        r.trajectory_id = id;
        r.message = format!("refused trajectory {id}: {reason}");
        tracing::warn!(arm = %self.names[k], "{}", r.message);
    }

    /// A trajectory for arm `k` (what `ARM_TRAJECTORY_<ARM>` carries).
    pub fn on_trajectory(&mut self, k: usize, msg: &JointTrajectory) {
        if k >= self.arms.len() {
            return;
        }
        if self.following_iiwa {
            return self.refuse(k, msg.trajectory_id, "the arms follow IIWA_COMMAND (--iiwa-driver); ARM_TRAJECTORY is taken again once IIWA_COMMAND has been silent for its timeout");
        }
        let limits = TrajectoryLimits {
            dof: self.sim.layout().arms[k].joints.len(),
            max_velocity: self
                .options
                .max_velocity
                .get(k)
                .cloned()
                .unwrap_or_default(),
            max_ahead_s: self.options.max_ahead_s,
        };
        let now = self.sim.time();
        let admitted = match translate::trajectory(msg, &self.names[k], &limits, now) {
            Ok(a) => a,
            Err(e) => return self.refuse(k, msg.trajectory_id, &e.0),
        };
        let (late, start) = (admitted.late_s, admitted.start_time);
        match self
            .sim
            .execute(k, admitted.trajectory, start, msg.trajectory_id)
        {
            Ok(()) => {
                let r = &mut self.reports[k];
                r.state = ArmStatus::STATE_EXECUTING;
                r.trajectory_id = msg.trajectory_id;
                r.message = if late > 0.0 {
                    format!("executing; started {late:.3} s after its start_utime")
                } else {
                    "executing".into()
                };
                tracing::info!(arm = %self.names[k], id = msg.trajectory_id, start, "trajectory accepted");
            }
            Err(e) => self.refuse(k, msg.trajectory_id, &refusal_text(&e)),
        }
    }

    /// A gripper command for arm `k`.
    pub fn on_gripper(&mut self, k: usize, msg: &GripperMsg) {
        if k >= self.arms.len() {
            return;
        }
        self.gripper_ids[k] = msg.command_id;
        self.gripper_due_now[k] = true;
        match translate::gripper(msg, &self.names[k]) {
            Ok(cmd) => {
                self.gripper_faults[k] = None;
                match self.sim.gripper(k, cmd) {
                    Ok(held) => {
                        tracing::info!(arm = %self.names[k], ?cmd, ?held, "gripper")
                    }
                    Err(e) => self.gripper_faults[k] = Some(e.to_string()),
                }
            }
            Err(e) => {
                tracing::warn!(arm = %self.names[k], "gripper command {} refused: {e}", msg.command_id);
                self.gripper_faults[k] = Some(format!("refused command {}: {e}", msg.command_id));
            }
        }
    }

    /// An `IIWA_COMMAND` (with `--iiwa-driver`): the arms follow its setpoints.
    pub fn on_iiwa_command(&mut self, msg: &LcmtIiwaCommand) {
        match self.iiwa.command(&mut self.sim, msg) {
            Ok(()) => {
                if !self.following_iiwa {
                    tracing::info!("following IIWA_COMMAND");
                }
                self.following_iiwa = true;
                for r in &mut self.reports {
                    if r.state != ArmStatus::STATE_HOLDING {
                        r.state = ArmStatus::STATE_HOLDING;
                        r.message = "following IIWA_COMMAND (--iiwa-driver)".into();
                    }
                }
            }
            Err(e) => tracing::warn!("{e}"),
        }
    }

    /// The `IIWA_COMMAND` start-guard and content refusals so far.
    pub fn iiwa_refusals(&self) -> (u64, u64) {
        (self.iiwa.refused_early, self.iiwa.refused_bad)
    }

    /// One physics step, then every message that has come due, through `sink(channel, bytes)`.
    /// `utime` stamps the messages (wall clock, µs since the epoch).
    pub fn step(
        &mut self,
        utime: i64,
        sink: &mut dyn FnMut(&str, &[u8]),
    ) -> Result<(), PhysicsError> {
        self.sim.step()?;
        let now = self.sim.time();
        if self.following_iiwa
            && self
                .iiwa
                .last_command()
                .is_none_or(|t| now - t > self.options.iiwa_command_timeout_s)
        {
            self.following_iiwa = false;
            self.iiwa.clear_command();
            tracing::info!("IIWA_COMMAND silent; taking ARM_TRAJECTORY again");
            for r in &mut self.reports {
                r.state = ArmStatus::STATE_IDLE;
                r.message = "IIWA_COMMAND stopped; holding its last setpoint".into();
            }
        }
        // At the first step at or after each mark (stamped with the step's true time).
        let eps = 1e-9;
        if now + eps >= self.next_status {
            self.next_status = next_due(self.next_status, now, ARM_STATUS_PERIOD_S);
            if self.options.bridge_channels {
                for k in 0..self.arms.len() {
                    translate::arm_status(
                        &self.sim,
                        k,
                        &self.arms[k].name,
                        &mut self.reports[k],
                        utime,
                        &mut self.status_msg,
                    );
                    encode_send(&self.status_msg, &self.arms[k].status, &mut self.buf, sink);
                }
            }
            if self.options.iiwa_driver {
                let s = self.iiwa.status(&self.sim);
                encode_send(s, channels::IIWA_STATUS, &mut self.buf, sink);
            }
        }
        let cell_due = now + eps >= self.next_cell;
        if cell_due {
            self.next_cell = next_due(self.next_cell, now, CELL_STATE_PERIOD_S);
            self.sim.contacts_into(&mut self.contacts);
            let msg =
                translate::cell_state(&self.sim, &self.names, &self.pieces, &self.contacts, utime);
            encode_send(&msg, channels::CELL_STATE, &mut self.buf, sink);
        }
        if self.options.bridge_channels {
            for k in 0..self.arms.len() {
                if cell_due || self.gripper_due_now[k] {
                    self.gripper_due_now[k] = false;
                    let msg = translate::gripper_status(
                        &self.sim,
                        k,
                        &self.arms[k].name,
                        self.gripper_ids[k],
                        self.gripper_faults[k].as_deref(),
                        utime,
                    );
                    encode_send(&msg, &self.arms[k].gripper_status, &mut self.buf, sink);
                }
            }
        }
        Ok(())
    }
}

/// The next multiple of `period` after `now` (never behind `now`, never repeating `prev`).
fn next_due(prev: f64, now: f64, period: f64) -> f64 {
    let mut next = prev + period;
    if next <= now {
        next = ((now / period).floor() + 1.0) * period;
    }
    next
}

fn encode_send<M: Message>(
    msg: &M,
    channel: &str,
    buf: &mut Vec<u8>,
    sink: &mut dyn FnMut(&str, &[u8]),
) {
    buf.clear();
    match msg.encode_into(buf) {
        Ok(()) => sink(channel, buf),
        Err(e) => tracing::error!(%channel, "not encoded: {e:?}"),
    }
}

/// The reason of a physics refusal, in the words `ARM_STATUS.message` carries.
fn refusal_text(e: &PhysicsError) -> String {
    match e {
        PhysicsError::OutOfLimit {
            joint,
            time,
            value,
            min,
            max,
            ..
        } => format!(
            "outside the limits: joint {joint} = {value:.4} rad at t = {time:.3} s, range [{min:.4}, {max:.4}]"
        ),
        PhysicsError::StartsAway {
            joint,
            distance,
            tolerance,
            ..
        } => format!(
            "starts away from the measured position: joint {joint} is {distance:.4} rad off (tolerance {tolerance} rad)"
        ),
        other => other.to_string(),
    }
}

#[cfg(test)]
mod tests {
    use super::next_due;

    #[test]
    fn due_times_step_by_the_period_and_skip_ahead_after_a_gap() {
        assert!((next_due(0.0, 0.002, 0.005) - 0.005).abs() < 1e-12);
        assert!((next_due(0.005, 0.006, 0.005) - 0.010).abs() < 1e-12);
        assert!((next_due(0.005, 0.0231, 0.005) - 0.025).abs() < 1e-12);
    }
}
