//! [`Bridge`]: the arms' translator between drake-iiwa-driver and the TMA
//! channels, pure (bytes and times in, bytes out; the transport loop in
//! [`crate::transport`] owns the bus).
//!
//! Per `IIWA_STATUS` ([`Bridge::on_status`]): decode 7·N joints, split them
//! over the arms in order (default: joints 0–6 left, 7–13 right), step each
//! [`ArmController`], and encode one `IIWA_COMMAND` stamped with the status's
//! `utime` (the driver's clock). Driver rules kept:
//! * **start-up**: from the first status for `startup_delay_s` (default 0.3 s,
//!   more than the driver's `START_COMMAND_GUARD_S`, 0.25 s, of
//!   `tma_wire::drake_driver`) nothing is commanded; each arm's setpoint
//!   follows the measured position, so the first command is the measured
//!   position, never zero; trajectories are refused meanwhile.
//! * **one command per status**, nothing commanded without a fresh status.
//! * **clock**: a status with `utime` ≤ 0 (the driver's "not synchronised
//!   yet", -1 for its first 200 samples) is tracked but never answered, and
//!   the start-up window counts from the first synchronised one.
//!
//! The bridge clock is the driver's: `IIWA_STATUS.utime`, which
//! drake-iiwa-driver takes from the FRI controller (the KUKA cabinet's
//! clock, not the host's), advanced between statuses by the host time since
//! the last one ([`Bridge::bridge_now_us`]). `ARM_STATUS.bridge_time_s`
//! reports it and a trajectory's `start_utime` is read on it; the host's
//! clock only measures silences (stale status, lost heartbeat).
//!
//! Readiness ([`Bridge::not_ready`]): no status yet, the start-up window,
//! or a hold; during start-up `ARM_STATUS` says `HOLDING` with the reason.
//!
//! Holds ([`Bridge::update_holds`], most important first): `TMA_ESTOP`
//! engaged; `IIWA_STATUS` stale (nothing for `stale_after_s`, default three
//! 5 ms cycles, by the bridge's clock, or a gap that long in the driver's
//! clock); the global motion planner's heartbeat lost (see [`PeerWatch`] for
//! what happens before it was ever seen). A hold ends the trajectory (braking,
//! or for a stale driver keeping the setpoint) and refuses new ones until its
//! cause is gone; then the arms go `IDLE` and wait for a new trajectory.
//! After a stale driver speaks again the start-up window applies anew (it
//! may be a restarted driver), so the next command is again the measured
//! position, 0.3 s later.

use crate::arm::{ArmConfig, ArmController};
use crate::error::Result;
use crate::iiwa_frame::{command_len, encode_command, StatusFrame};
use crate::limits::DOF;
use tma_auth::{Accepted, AuthRefusal, Policy, Signed, Verifier};
use tma_lcmtypes::tma::{ArmStatus, Estop, Heartbeat, JointTrajectory};
use tma_lcmtypes::{EncodeError, Message};
use tma_wire::drake_driver::START_COMMAND_GUARD_S;
use tma_wire::PeerWatch;

/// Timing and safety settings of the bridge.
#[derive(Clone, Debug, PartialEq)]
pub struct BridgeConfig {
    /// The arms, in the order of their joint blocks in the driver's messages.
    pub arms: Vec<ArmConfig>,
    /// No command for this long after the first status, s; more than the
    /// driver's [`START_COMMAND_GUARD_S`].
    pub startup_delay_s: f64,
    /// Status older than this is stale, s.
    pub stale_after_s: f64,
    /// Process whose heartbeats must keep coming once seen.
    pub gmp_name: String,
    /// Silence after which it counts as lost, s.
    pub gmp_timeout_s: f64,
}

impl BridgeConfig {
    /// Two iiwa 14 (`left`, `right`) on one driver with `--num_robots=2`,
    /// 0.3 s start-up, 15 ms stale, `tma-global-motion-planner` lost after 1 s.
    pub fn two_iiwa() -> BridgeConfig {
        BridgeConfig {
            arms: vec![ArmConfig::iiwa14("left"), ArmConfig::iiwa14("right")],
            startup_delay_s: 0.3,
            stale_after_s: 0.015,
            gmp_name: tma_wire::bridge_args::GMP_NAME.into(),
            gmp_timeout_s: tma_wire::bridge_args::GMP_TIMEOUT_S,
        }
    }
}

/// Why the bridge holds.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum HoldCause {
    /// `TMA_ESTOP` is engaged.
    Estop,
    /// `IIWA_STATUS` stopped coming.
    StaleStatus,
    /// The global motion planner's heartbeat is gone.
    PlannerLost,
}

/// The start-up reason in `ARM_STATUS` and the heartbeat, naming the driver's guard.
fn startup_text() -> String {
    format!("driver start-up: no command in the first {START_COMMAND_GUARD_S} s after the first IIWA_STATUS")
}

const NO_STATUS: &str = "no IIWA_STATUS yet";

/// The arms' translator (see the module docs).
pub struct Bridge {
    cfg: BridgeConfig,
    arms: Vec<ArmController>,
    frame: StatusFrame,
    first_status: Option<i64>,
    last_driver_utime: Option<i64>,
    last_status_wall: Option<i64>,
    commanding: bool,
    cause: Option<HoldCause>,
    reason: String,
    estop: Option<String>,
    gmp: PeerWatch,
    q: Vec<f64>,
    command: Vec<u8>,
    status: Vec<ArmStatus>,
    status_buf: Vec<u8>,
    bad_status: u64,
    startup: String,
    auth: Verifier,
    session: i64,
}

impl Bridge {
    /// A bridge that has seen nothing yet; all buffers are allocated here.
    pub fn new(cfg: BridgeConfig) -> Bridge {
        let n = cfg.arms.len() * DOF;
        let status = cfg
            .arms
            .iter()
            .map(|a| {
                let mut message = String::with_capacity(512);
                message.push_str("waiting for IIWA_STATUS");
                ArmStatus {
                    arm: a.name.clone(),
                    position: Vec::with_capacity(DOF),
                    velocity: Vec::with_capacity(DOF),
                    commanded: Vec::with_capacity(DOF),
                    torque: Vec::with_capacity(DOF),
                    message,
                    state: ArmStatus::STATE_HOLDING,
                    ..ArmStatus::default()
                }
            })
            .collect();
        Bridge {
            arms: cfg.arms.iter().cloned().map(ArmController::new).collect(),
            frame: StatusFrame::with_joints(n),
            gmp: PeerWatch::new(&cfg.gmp_name, cfg.gmp_timeout_s),
            cfg,
            first_status: None,
            last_driver_utime: None,
            last_status_wall: None,
            commanding: false,
            cause: None,
            reason: String::with_capacity(256),
            estop: None,
            q: vec![0.0; n],
            command: Vec::with_capacity(command_len(n)),
            status,
            status_buf: Vec::with_capacity(4096),
            bad_status: 0,
            startup: startup_text(),
            // The library takes unsigned commands; the binary requires
            // authenticated ones unless --insecure (`with_auth`).
            auth: Verifier::new(None, Policy::AcceptUnsigned),
            session: 0,
        }
    }

    /// The arms' names, in joint-block order.
    pub fn arm_names(&self) -> impl Iterator<Item = &str> {
        self.cfg.arms.iter().map(|a| a.name.as_str())
    }

    /// Index of the arm called `name`.
    pub fn arm_index(&self, name: &str) -> Option<usize> {
        self.cfg.arms.iter().position(|a| a.name == name)
    }

    /// One arm's controller.
    pub fn arm(&self, k: usize) -> &ArmController {
        &self.arms[k]
    }

    /// Status messages that did not decode.
    pub fn bad_status(&self) -> u64 {
        self.bad_status
    }

    /// True once the start-up window is over and commands go out.
    pub fn commanding(&self) -> bool {
        self.commanding
    }

    /// The current hold, if any.
    pub fn hold_cause(&self) -> Option<HoldCause> {
        self.cause
    }

    /// Why trajectories are refused right now, if they are.
    pub fn blocked(&self) -> Option<&str> {
        if self.cause.is_some() {
            Some(&self.reason)
        } else if !self.commanding {
            Some(&self.startup)
        } else {
            None
        }
    }

    /// The bridge clock at host time `now_utime` (µs): the last driver
    /// `utime` plus the host time since it arrived (never before it); `None`
    /// before the first synchronised status.
    pub fn bridge_now_us(&self, now_utime: i64) -> Option<i64> {
        let (driver, wall) = (self.last_driver_utime?, self.last_status_wall?);
        Some(driver + (now_utime - wall).max(0))
    }

    /// Whether a synchronised `IIWA_STATUS` has arrived (the bridge clock exists).
    pub fn synchronised(&self) -> bool {
        self.last_driver_utime.is_some()
    }

    /// Why the bridge takes no trajectory now (no status yet, start-up, a
    /// hold); `None` when it is ready.
    pub fn not_ready(&self) -> Option<&str> {
        if self.cause.is_some() {
            Some(&self.reason)
        } else if !self.synchronised() || !self.arms.iter().all(|a| a.initialized()) {
            Some(NO_STATUS)
        } else if !self.commanding {
            Some(&self.startup)
        } else {
            None
        }
    }

    /// One `IIWA_STATUS` (its bytes) received at wall time `now_utime` (µs):
    /// the `IIWA_COMMAND` bytes to publish, or `None` during start-up. A
    /// status that does not decode is counted and changes nothing.
    /// Allocates nothing in steady state.
    pub fn on_status(&mut self, bytes: &[u8], now_utime: i64) -> Result<Option<&[u8]>> {
        if let Err(e) = self.frame.decode(bytes) {
            self.bad_status += 1;
            return Err(e);
        }
        let utime = self.frame.utime;
        if utime <= 0 {
            // drake-iiwa-driver sends utime -1 until its clock sync with the
            // robot has settled (200 samples), and reads a command with
            // utime -1 as none: track the measured position, command nothing.
            for (k, arm) in self.arms.iter_mut().enumerate() {
                arm.init(&self.frame.position[k * DOF..(k + 1) * DOF], 0);
            }
            self.last_status_wall = Some(now_utime);
            return Ok(None);
        }
        let gap_us = self.last_driver_utime.map(|t| utime - t);
        self.last_driver_utime = Some(utime);
        self.last_status_wall = Some(now_utime);
        let stale_us = (self.cfg.stale_after_s * 1e6) as i64;
        if gap_us.is_some_and(|g| g > stale_us) && self.cause.is_none() {
            // The bridge's clock did not notice (it was itself late), the
            // driver's did: treat it as the same stale hold, ended at once.
            self.set_cause(Some(HoldCause::StaleStatus), now_utime);
        }
        self.update_holds(now_utime);
        let first = *self.first_status.get_or_insert(utime);
        self.commanding = (utime - first) as f64 * 1e-6 >= self.cfg.startup_delay_s;
        for (k, arm) in self.arms.iter_mut().enumerate() {
            let measured = &self.frame.position[k * DOF..(k + 1) * DOF];
            if self.commanding {
                arm.step(measured, utime);
            } else {
                arm.init(measured, utime);
            }
            self.q[k * DOF..(k + 1) * DOF].copy_from_slice(arm.setpoint());
        }
        if !self.commanding {
            return Ok(None);
        }
        encode_command(utime, &self.q, &mut self.command);
        Ok(Some(&self.command))
    }

    /// Checks commands with `auth`; `session` is this bridge's (its
    /// heartbeat's), which authenticated commands must name.
    pub fn with_auth(mut self, auth: Verifier, session: i64) -> Self {
        self.auth = auth;
        self.session = session;
        self
    }

    /// Whether `msg` is authenticated for this bridge (or unsigned where
    /// that is taken); a refusal is counted and changes nothing else.
    pub fn authenticate<M: Signed>(
        &mut self,
        msg: &M,
    ) -> std::result::Result<Accepted, AuthRefusal> {
        self.auth.check(msg, self.session)
    }

    /// A trajectory for arm `k` received at host time `now_utime` (µs):
    /// refused unless authenticated (a refusal leaves the arm as it was),
    /// then admitted, its `start_utime` judged on the bridge clock
    /// ([`Bridge::bridge_now_us`]).
    pub fn on_trajectory(&mut self, k: usize, msg: &JointTrajectory, now_utime: i64) -> Result<()> {
        self.authenticate(msg)?;
        let blocked = if self.cause.is_some() {
            Some(self.reason.as_str())
        } else if !self.commanding && self.arms[k].initialized() {
            Some(self.startup.as_str())
        } else {
            None
        };
        let now = self.bridge_now_us(now_utime).unwrap_or(0);
        self.arms[k].accept(msg, now, blocked)
    }

    /// A `TMA_HEARTBEAT` received at `now_utime`.
    pub fn on_heartbeat(&mut self, hb: &Heartbeat, now_utime: i64) {
        self.gmp.on_heartbeat(hb, now_utime);
        self.update_holds(now_utime);
    }

    /// A `TMA_ESTOP` received at `now_utime`.
    pub fn on_estop(&mut self, e: &Estop, now_utime: i64) {
        if !e.engaged {
            if let Err(r) = self.authenticate(e) {
                tracing::warn!(source = %e.source, "e-stop release refused: {r}");
                return;
            }
        }
        self.estop = e
            .engaged
            .then(|| format!("e-stop engaged by {:?}: {}", e.source, e.reason));
        // A second engage with a new reason replaces the message.
        if self.cause == Some(HoldCause::Estop) && self.estop.is_some() {
            self.cause = None;
        }
        self.update_holds(now_utime);
    }

    /// Re-evaluates the holds at wall time `now_utime` (call it from a timer
    /// too, since a stale driver sends nothing that would). Returns true when
    /// `IIWA_STATUS` is stale.
    pub fn update_holds(&mut self, now_utime: i64) -> bool {
        let stale_us = (self.cfg.stale_after_s * 1e6) as i64;
        let stale = self
            .last_status_wall
            .is_some_and(|t| now_utime - t > stale_us);
        let cause = if self.estop.is_some() {
            Some(HoldCause::Estop)
        } else if stale {
            Some(HoldCause::StaleStatus)
        } else if self.gmp.lost(now_utime) {
            Some(HoldCause::PlannerLost)
        } else {
            None
        };
        if cause != self.cause {
            self.set_cause(cause, now_utime);
        }
        stale
    }

    fn set_cause(&mut self, cause: Option<HoldCause>, now_utime: i64) {
        let previous = self.cause;
        self.cause = cause;
        self.reason.clear();
        match cause {
            Some(HoldCause::Estop) => self
                .reason
                .push_str(self.estop.as_deref().unwrap_or("e-stop")),
            Some(HoldCause::StaleStatus) => {
                let since = self.last_status_wall.map(|t| (now_utime - t) as f64 * 1e-3);
                self.reason.push_str(&format!(
                    "holding: no IIWA_STATUS for {:.0} ms (limit {:.0} ms)",
                    since.unwrap_or(0.0).max(self.cfg.stale_after_s * 1e3),
                    self.cfg.stale_after_s * 1e3
                ));
            }
            Some(HoldCause::PlannerLost) => self
                .reason
                .push_str(&format!("holding: {}", self.gmp.reason(now_utime))),
            None => {}
        }
        match cause {
            Some(_) => tracing::warn!(reason = %self.reason, "holding"),
            None => tracing::warn!(after = ?previous, "hold released"),
        }
        if previous == Some(HoldCause::StaleStatus) && cause != Some(HoldCause::StaleStatus) {
            // A driver that was silent may be a restarted one, which aborts on
            // a command within its start guard of its first status: start up again.
            self.first_status = None;
            self.commanding = false;
        }
        for arm in &mut self.arms {
            match cause {
                Some(HoldCause::StaleStatus) => arm.freeze(&self.reason),
                Some(_) => arm.hold(&self.reason),
                None => arm.release(match previous {
                    Some(HoldCause::Estop) => "e-stop released; waiting for a trajectory",
                    Some(HoldCause::StaleStatus) => "IIWA_STATUS resumed after a gap; the trajectory was stopped; start-up again, then waiting for a new one",
                    _ => "global motion planner back; waiting for a trajectory",
                }),
            }
        }
    }

    /// `ARM_STATUS_<ARM>` of arm `k` at wall time `now_utime`, encoded.
    /// Before the first status it carries no joints and says it is waiting.
    /// Allocates nothing once the message text has been seen once.
    pub fn arm_status(
        &mut self,
        k: usize,
        now_utime: i64,
    ) -> std::result::Result<&[u8], EncodeError> {
        let bridge_now = self.bridge_now_us(now_utime).unwrap_or(0);
        let arm = &self.arms[k];
        let s = &mut self.status[k];
        s.utime = now_utime;
        s.bridge_time_s = bridge_now as f64 * 1e-6;
        s.session = self.session;
        let refused = self.auth.refused();
        s.refused_unsigned = refused.unsigned;
        s.refused_forged = refused.forged;
        s.refused_replayed = refused.replayed;
        s.position.clear();
        s.velocity.clear();
        s.commanded.clear();
        s.torque.clear();
        if arm.initialized() {
            let r = k * DOF..(k + 1) * DOF;
            s.position.extend_from_slice(arm.measured());
            s.velocity
                .extend_from_slice(&self.frame.velocity[r.clone()]);
            s.commanded.extend_from_slice(arm.setpoint());
            s.torque.extend_from_slice(&self.frame.torque[r]);
            s.state = arm.state();
        } else {
            s.state = ArmStatus::STATE_HOLDING;
        }
        // Start-up: the arm's position is known but nothing is commanded yet.
        let starting = arm.initialized() && !self.commanding && self.cause.is_none();
        let message = if starting {
            s.state = ArmStatus::STATE_HOLDING;
            self.startup.as_str()
        } else {
            arm.message()
        };
        s.num_joints = s.position.len() as i32;
        s.trajectory_id = arm.trajectory_id();
        s.progress = arm.progress();
        if s.message != message {
            s.message.clear();
            s.message.push_str(message);
        }
        self.status_buf.clear();
        s.encode_into(&mut self.status_buf)?;
        Ok(&self.status_buf)
    }
}

#[cfg(test)]
#[path = "bridge_tests.rs"]
mod tests;
