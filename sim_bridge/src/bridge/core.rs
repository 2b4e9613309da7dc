//! [`SimBridge`]: the cell behind the bridge channels, driven by whoever owns the clock.
//!
//! No I/O: bytes in ([`SimBridge::on_message`]), one physics step at a time
//! ([`SimBridge::step`]), encoded messages out through a sink
//! `(channel, bytes)`. The transport loop (`tma-sim-bridge`) decides when to
//! step; tests and benchmarks call it directly.
//!
//! Time: the bridge clock is the simulated time, s from the bridge's start
//! (`ARM_STATUS.bridge_time_s`, `CELL_STATE.sim_time_s`, `IIWA_STATUS.utime`
//! in µs). A trajectory's `start_utime` is read on that clock in µs. Every
//! trajectory passes the one admission check both bridges call
//! ([`tma_wire::Admission`], [`BridgeOptions::admission`]): shape, limits
//! between the samples, start near the measured position, `start_utime` 0 or
//! past by at most `max_age_s` = now (late but whole), at most `max_ahead_s`
//! ahead. The wall clock (`utime` of [`SimBridge::on_message_at`] and
//! [`SimBridge::step`]) stamps messages and measures silences only.
//!
//! Due times, in simulated time: `ARM_STATUS_<ARM>` every 5 ms (200 Hz),
//! `GRIPPER_STATUS_<ARM>` every 20 ms and at once after a command,
//! `CELL_STATE` every 20 ms (50 Hz), `IIWA_STATUS` every 5 ms with
//! `--iiwa-driver`; each at the first physics step at or after its mark,
//! stamped with that step's true time (the cell's step is 5 ms, so every step
//! carries `ARM_STATUS` and every fourth `CELL_STATE`; at a 2 ms step the 5 ms
//! messages would come alternately 4 and 6 ms apart, 5 ms on average).
//!
//! Startup and bad input: the arms start at their home position and hold it;
//! a refused trajectory ends a running one with a braking stop
//! ([`CellSim::brake`] at the URDF's acceleration limits, as the hardware
//! bridge brakes) and the arm holds where it came to rest (state `REFUSED`,
//! the reason in `message`, the refused id in `trajectory_id`); undecodable
//! bytes are logged and dropped.
//!
//! Pace: [`SimBridge::busy`] tells `--speed max` when to race; not while a
//! gripper command the last executed `TMA_EXECUTION_PLAN` announces is
//! due (`awaited.rs`), so the planner keeps the cell's margins.
//!
//! Holds, as the hardware bridge's ([`super::safety`]): `TMA_ESTOP` engaged,
//! or the global motion planner's `TMA_HEARTBEAT` silent for
//! [`BridgeOptions::gmp_timeout_s`] of wall time once it has been seen (or
//! saying `stopped`), brakes every arm from the next physics step on, state
//! `HOLDING` with the reason in `message`, and refuses trajectories
//! ("refused while holding: …") until the cause is gone; then `IDLE`,
//! waiting for a new trajectory. The e-stop outranks the lost planner. The
//! holds are re-evaluated at every step, so silence is noticed without a
//! message. Readiness for the heartbeat: [`SimBridge::heartbeat_state`].
//!
//! The model follows the task ([`SimBridge::follow_tasks`], `rebuild.rs`):
//! a `TMA_TASK_REQUEST` whose pieces the model does not hold rebuilds it
//! from the cell file when the arms are idle, and makes the bridge `waiting`
//! until they are.

use crate::bridge::follow::Follow;
use tma_lcmtypes::channels;
use tma_lcmtypes::drake::LcmtIiwaCommand;
use tma_lcmtypes::tma::{ArmStatus, Estop, GripperCommand as GripperMsg, JointTrajectory};
use tma_lcmtypes::Message;
use tma_wire::{readiness, Admission};

use super::auth::CommandAuth;
use super::awaited::Awaited;
use super::iiwa::IiwaEmu;
use super::safety::{HoldCause, HoldChange, Holds};
use super::translate::{self, ArmReport, BusPiece};
use crate::physics::{ArmTrajectory, CellContact, CellSim, PhysicsError};

pub use tma_wire::bridge_args::{GMP_NAME, GMP_TIMEOUT_S};

/// What the bridge speaks and how strictly it checks.
#[derive(Debug, Clone, PartialEq)]
pub struct BridgeOptions {
    /// Speak `ARM_TRAJECTORY_`/`ARM_STATUS_`/`GRIPPER_*_<ARM>` and obey
    /// `TMA_ESTOP` and the planner's heartbeat (off when rehearsing
    /// `tma-hw-bridge`, which does all that itself, against `--iiwa-driver`).
    pub bridge_channels: bool,
    /// Also speak drake-iiwa-driver's `IIWA_STATUS` / `IIWA_COMMAND`.
    pub iiwa_driver: bool,
    /// The admission check of every trajectory, and the acceleration limits
    /// braking stops use (built from the raw URDF: [`super::setup::admission`]).
    pub admission: Admission,
    /// `IIWA_COMMAND` silent this long (bridge clock, s) hands the arms back to `ARM_TRAJECTORY`.
    pub iiwa_command_timeout_s: f64,
    /// The process whose `TMA_HEARTBEAT` must keep coming once it was seen.
    pub gmp_name: String,
    /// Its silence (wall clock, s) after which the bridge holds.
    pub gmp_timeout_s: f64,
    /// How long before a planned gripper event its command may come (half
    /// the cell's longer dwell, and a status period), bridge clock, s; from
    /// then until it came the bridge is not [`SimBridge::busy`] (`awaited.rs`).
    pub command_lead_s: f64,
}

impl BridgeOptions {
    /// [`BridgeOptions::command_lead_s`] for a cell with these grasp and
    /// release dwells, s: the planner sends a command half a dwell before
    /// its event, and sees the bridge clock on a status at most one period late.
    pub fn command_lead_s(grasp_dwell_s: f64, release_dwell_s: f64) -> f64 {
        0.5 * grasp_dwell_s.max(release_dwell_s) + ARM_STATUS_PERIOD_S
    }
}

impl Default for BridgeOptions {
    /// Bridge channels on, no driver emulation, [`Admission::iiwa14`] (the
    /// embedded URDF, the shared defaults), [`GMP_NAME`] lost after [`GMP_TIMEOUT_S`].
    fn default() -> Self {
        BridgeOptions {
            bridge_channels: true,
            iiwa_driver: false,
            admission: Admission::iiwa14(),
            iiwa_command_timeout_s: 1.0,
            gmp_name: GMP_NAME.to_string(),
            gmp_timeout_s: GMP_TIMEOUT_S,
            command_lead_s: BridgeOptions::command_lead_s(0.5, 0.5),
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
    holds: Holds,
    /// Acceleration limits of the braking stops, rad/s² per joint.
    accel: Vec<f64>,
    /// Measured joints of one arm (scratch for the admission).
    measured: Vec<f64>,
    heartbeat_state: String,
    next_status: f64,
    next_cell: f64,
    status_msg: ArmStatus,
    contacts: Vec<CellContact>,
    buf: Vec<u8>,
    /// The cell and the task waiting for the arms, once [`SimBridge::follow_tasks`] was called.
    follow: Option<Follow>,
    /// The gripper commands the last executed plan says are coming.
    awaited: Awaited,
    /// The check of commands: unsigned taken, forged and replayed refused.
    pub(super) auth: CommandAuth,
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
        let accel = options.admission.limits().acceleration.to_vec();
        let holds = Holds::new(&options.gmp_name, options.gmp_timeout_s);
        let mut bridge = SimBridge {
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
            holds,
            measured: vec![0.0; accel.len()],
            accel,
            heartbeat_state: String::new(),
            next_status: 0.0,
            next_cell: 0.0,
            status_msg: ArmStatus::default(),
            contacts: Vec::new(),
            buf: Vec::new(),
            follow: None,
            awaited: Awaited::default(),
            auth: CommandAuth::default(),
        };
        bridge.refresh_readiness();
        bridge
    }

    /// Checks commands with `auth` (its default takes unsigned ones and,
    /// without a key, signed ones unverified).
    pub fn with_auth(mut self, auth: CommandAuth) -> Self {
        self.auth = auth;
        self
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
    /// finished) and no gripper command is awaited (`awaited.rs`): the pace
    /// rule of `--speed max` races only then.
    pub fn busy(&mut self) -> bool {
        let moving = (0..self.arms.len()).any(|k| {
            self.sim
                .progress(k)
                .is_some_and(|p| p.elapsed >= 0.0 && !p.finished)
        });
        let now = self.sim.time();
        moving && !self.awaited.waiting(now, self.options.command_lead_s)
    }

    /// `TMA_HEARTBEAT.state` for the bridge now: [`readiness::READY`] while it
    /// takes trajectories, else `holding: <reason>` (a hold, or the arms
    /// following `IIWA_COMMAND`) or `waiting: <reason>` (no bridge channels).
    /// Changes only with the state, so the caller may compare it every loop.
    pub fn heartbeat_state(&self) -> &str {
        &self.heartbeat_state
    }

    /// Why the bridge takes no trajectory now; `None` when it is ready.
    pub fn readiness(&self) -> Option<&str> {
        readiness::not_ready_reason(&self.heartbeat_state)
    }

    /// The hold in force (e-stop or lost planner), if any.
    pub fn hold_cause(&self) -> Option<HoldCause> {
        self.holds.cause()
    }

    fn refresh_readiness(&mut self) {
        let state = if self.holds.cause().is_some() {
            readiness::holding(self.holds.reason())
        } else if !self.options.bridge_channels {
            readiness::waiting(
                "no bridge channels (--no-bridge-channels): the arms take IIWA_COMMAND only",
            )
        } else if self.following_iiwa {
            readiness::holding("the arms follow IIWA_COMMAND (--iiwa-driver)")
        } else if let Some(waiting) = self.task_waiting() {
            waiting
        } else {
            readiness::READY.to_string()
        };
        if state != self.heartbeat_state {
            tracing::info!(%state, "readiness");
            self.heartbeat_state = state;
        }
    }

    /// Re-evaluates the holds at wall time `utime` (µs): a hold that begins
    /// brakes every arm; one that ends makes them `IDLE`. [`SimBridge::step`]
    /// calls it every step; allocates only when the hold changes.
    pub fn update_holds(&mut self, utime: i64) {
        if !self.options.bridge_channels {
            return;
        }
        match self.holds.update(utime) {
            None => return,
            Some(HoldChange::Hold(cause)) => {
                tracing::warn!(?cause, "{}", self.holds.message());
                for k in 0..self.arms.len() {
                    self.brake(k);
                }
                set_reports(
                    &mut self.reports,
                    ArmStatus::STATE_HOLDING,
                    self.holds.message(),
                );
            }
            Some(HoldChange::Released(cause)) => {
                let why = HoldChange::release_message(cause);
                tracing::info!("{why}");
                if self.following_iiwa {
                    set_reports(&mut self.reports, ArmStatus::STATE_HOLDING, FOLLOWING);
                } else {
                    set_reports(&mut self.reports, ArmStatus::STATE_IDLE, why);
                }
            }
        }
        self.refresh_readiness();
    }

    /// A `TMA_ESTOP` received at wall time `utime`: engaged brakes every arm
    /// from the next physics step on and holds; released ends that hold.
    pub fn on_estop(&mut self, e: &Estop, utime: i64) {
        self.holds.on_estop(e);
        self.update_holds(utime);
    }

    /// A braking stop of arm `k` at the acceleration limits (a hold where it
    /// is if the limits do not fit the arm, which the set-up rules out).
    fn brake(&mut self, k: usize) {
        if let Err(e) = self.sim.brake(k, &self.accel) {
            tracing::error!("cannot brake {}: {e}; holding where it is", self.names[k]);
            if let Err(e) = self.sim.hold_here(k) {
                tracing::error!("cannot hold {}: {e}", self.names[k]);
            }
        }
    }

    fn refuse(&mut self, k: usize, id: i64, reason: &str) {
        self.brake(k);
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
        if self.holds.cause().is_some() {
            let why = format!("refused while holding: {}", self.holds.reason());
            return self.refuse(k, msg.trajectory_id, &why);
        }
        if self.following_iiwa {
            return self.refuse(k, msg.trajectory_id, "the arms follow IIWA_COMMAND (--iiwa-driver); ARM_TRAJECTORY is taken again once IIWA_COMMAND has been silent for its timeout");
        }
        let now = self.sim.time();
        let dof = self.sim.layout().arms[k].joints.len();
        self.measured.resize(dof, 0.0);
        let _ = self.sim.arm_joints_into(k, &mut self.measured);
        let now_us = (now * 1e6).round() as i64;
        let admitted =
            match self
                .options
                .admission
                .admit(msg, &self.names[k], &self.measured, now_us)
            {
                Ok(a) => a,
                Err(e) => return self.refuse(k, msg.trajectory_id, &e.to_string()),
            };
        let late = admitted.late_s;
        let start = admitted.start_us.map_or(now, |us| us as f64 * 1e-6);
        let trajectory = ArmTrajectory::from(&admitted.curve);
        match self.sim.execute(k, trajectory, start, admitted.id) {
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
            // CellSim's own guard (model ranges, 0.05 rad start), looser than the admission.
            Err(e) => self.refuse(k, msg.trajectory_id, &e.to_string()),
        }
    }

    /// A gripper command for arm `k`.
    pub fn on_gripper(&mut self, k: usize, msg: &GripperMsg) {
        if k >= self.arms.len() {
            return;
        }
        self.gripper_ids[k] = msg.command_id;
        self.gripper_due_now[k] = true;
        self.awaited.on_command(k);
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
                    self.following_iiwa = true;
                    self.refresh_readiness();
                }
                for r in &mut self.reports {
                    // A hold's message stays: it says more.
                    if r.state != ArmStatus::STATE_HOLDING {
                        r.state = ArmStatus::STATE_HOLDING;
                        r.message = FOLLOWING.into();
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

    /// The holds at wall time `utime` ([`SimBridge::update_holds`]), one
    /// physics step, then every message that has come due, through
    /// `sink(channel, bytes)`. `utime` stamps the messages (wall clock, µs
    /// since the epoch).
    pub fn step(
        &mut self,
        utime: i64,
        sink: &mut dyn FnMut(&str, &[u8]),
    ) -> Result<(), PhysicsError> {
        self.update_holds(utime);
        self.sim.step()?;
        if self.task_pending() {
            self.apply_pending();
        }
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
            if self.holds.cause().is_some() {
                set_reports(
                    &mut self.reports,
                    ArmStatus::STATE_HOLDING,
                    self.holds.message(),
                );
            } else {
                set_reports(
                    &mut self.reports,
                    ArmStatus::STATE_IDLE,
                    "IIWA_COMMAND stopped; holding its last setpoint",
                );
            }
            self.refresh_readiness();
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
                    self.auth.fill(&mut self.status_msg);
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

const FOLLOWING: &str = "following IIWA_COMMAND (--iiwa-driver)";

/// Every arm's report to `state` with `message` (reusing the strings).
fn set_reports(reports: &mut [ArmReport], state: i8, message: &str) {
    for r in reports {
        r.state = state;
        if r.message != message {
            r.message.clear();
            r.message.push_str(message);
        }
    }
}

#[path = "rebuild.rs"]
mod rebuild;
#[path = "route.rs"]
mod route;
pub use crate::bridge::follow::{REBUILD_SETTLE_S, REST_SPEED};

#[cfg(test)]
#[path = "core_tests.rs"]
mod tests;
