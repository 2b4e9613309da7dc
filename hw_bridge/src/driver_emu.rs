//! An emulated drake-iiwa-driver on LCM: publishes `lcmt_iiwa_status` for
//! 7·N joints every `period_s` (5 ms) stamped with its controller's clock,
//! and follows `lcmt_iiwa_command` setpoints, keeping only the latest, either
//! directly or through a first-order lag of `lag_s`.
//!
//! The clock is the KUKA controller's, as drake-iiwa-driver stamps
//! `IIWA_STATUS.utime` (FRI's `getTimestampSec() * 1e6 +
//! getTimestampNanoSec() / 1e3`): it starts at `clock_start_s` when the
//! emulator starts (by default 0, far from the host's epoch time), runs
//! `clock_drift_ppm` fast or slow against the host, and reads -1 for the
//! first `unsynced_statuses`, as the real driver stamps its statuses until
//! its clock sync has settled.
//!
//! It is strict where the real driver is, so a bridge bug ends the run
//! loudly ([`Abort`]), with the driver's rules of `tma_wire::drake_driver`
//! (shared with the sim bridge's emulation): a command within
//! `START_COMMAND_GUARD_S` (0.25 s) of the first status, a command with the
//! wrong joint count or non-finite values, and — a stand-in for the
//! controller's own motion supervision — a setpoint more than
//! `max_step_rad` from the previous one.

use std::time::{Duration, Instant};
use tma_bus::Lcm;
use tma_lcmtypes::drake::{LcmtIiwaCommand, LcmtIiwaStatus};
use tma_wire::drake_driver::{check_command, CommandChecks};

/// What the emulated driver does.
#[derive(Clone, Debug, PartialEq)]
pub struct DriverConfig {
    /// Arms (7 joints each).
    pub num_robots: usize,
    /// Status period, s.
    pub period_s: f64,
    /// First-order lag of the joints behind the setpoint, s; 0 tracks directly.
    pub lag_s: f64,
    /// Initial joint positions (7·N), rad.
    pub initial: Vec<f64>,
    /// Largest setpoint change accepted between two commands, rad; 0 = no check.
    pub max_step_rad: f64,
    /// Statuses sent with `utime` -1 first, as the real driver does until its
    /// clock sync settles (it uses 200).
    pub unsynced_statuses: u64,
    /// The controller clock when the emulator starts, s.
    pub clock_start_s: f64,
    /// How much faster (positive) or slower than the host's the controller clock runs, ppm.
    pub clock_drift_ppm: f64,
}

impl DriverConfig {
    /// Two arms, 5 ms, direct tracking, a bent pose (nothing at zero), 0.05 rad step check.
    pub fn two_arms() -> DriverConfig {
        let arm = [0.3, 0.5, -0.2, -1.2, 0.1, 0.8, 0.05];
        let mut right = arm;
        right[0] = -0.3;
        DriverConfig {
            num_robots: 2,
            period_s: 0.005,
            lag_s: 0.0,
            initial: arm.iter().chain(&right).copied().collect(),
            max_step_rad: 0.05,
            unsynced_statuses: 20,
            clock_start_s: 0.0,
            clock_drift_ppm: 0.0,
        }
    }

    /// The controller clock (µs) `elapsed` after the emulator started.
    pub fn controller_utime(&self, elapsed: Duration) -> i64 {
        let s = self.clock_start_s + elapsed.as_secs_f64() * (1.0 + self.clock_drift_ppm * 1e-6);
        (s * 1e6).round() as i64
    }
}

/// Why the emulated driver stopped, as the real one would (the rules are
/// `tma_wire::drake_driver`'s, shared with the sim bridge's emulation).
pub use tma_wire::drake_driver::DriverAbort as Abort;

/// The driver's joints and rules, pure.
#[derive(Clone, Debug)]
pub struct DriverModel {
    cfg: DriverConfig,
    q: Vec<f64>,
    qd: Vec<f64>,
    command: Option<Vec<f64>>,
    first_status: Option<i64>,
    sent: u64,
    /// Commands accepted.
    pub commands: u64,
}

impl DriverModel {
    /// A driver at `cfg.initial` (padded or cut to 7·N).
    pub fn new(cfg: DriverConfig) -> DriverModel {
        let n = 7 * cfg.num_robots;
        let mut q = cfg.initial.clone();
        q.resize(n, 0.0);
        DriverModel {
            qd: vec![0.0; n],
            q,
            cfg,
            command: None,
            first_status: None,
            sent: 0,
            commands: 0,
        }
    }

    /// Takes one command received at `now_utime`: drake-iiwa-driver's rules
    /// ([`check_command`]; a command before the first status counts as 0 s
    /// after it, so it aborts as too early) and the largest setpoint step.
    pub fn on_command(&mut self, c: &LcmtIiwaCommand, now_utime: i64) -> Result<(), Abort> {
        let after_s = self
            .first_status
            .map(|t| (now_utime - t) as f64 * 1e-6)
            .unwrap_or(0.0);
        let previous = self.command.as_deref().unwrap_or(&self.q);
        let checks = CommandChecks {
            limits: None,
            max_step: (self.cfg.max_step_rad > 0.0).then_some((previous, self.cfg.max_step_rad)),
        };
        check_command(c, self.q.len(), Some(after_s), &checks)?;
        self.command = Some(c.joint_position.clone());
        self.commands += 1;
        Ok(())
    }

    /// Moves the joints on by `dt` s and returns the status at `now_utime`
    /// (stamped -1 while the clock is "not synchronised").
    pub fn step(&mut self, dt: f64, now_utime: i64) -> LcmtIiwaStatus {
        self.first_status.get_or_insert(now_utime);
        self.sent += 1;
        if let Some(cmd) = &self.command {
            let alpha = if self.cfg.lag_s > 0.0 {
                1.0 - (-dt / self.cfg.lag_s).exp()
            } else {
                1.0
            };
            for ((q, qd), c) in self.q.iter_mut().zip(&mut self.qd).zip(cmd) {
                let next = *q + alpha * (c - *q);
                *qd = if dt > 0.0 { (next - *q) / dt } else { 0.0 };
                *q = next;
            }
        }
        let n = self.q.len();
        LcmtIiwaStatus {
            utime: if self.sent <= self.cfg.unsynced_statuses {
                -1
            } else {
                now_utime
            },
            num_joints: n as i32,
            joint_position_measured: self.q.clone(),
            joint_velocity_estimated: self.qd.clone(),
            joint_position_commanded: self.command.clone().unwrap_or_else(|| self.q.clone()),
            joint_position_ipo: vec![0.0; n],
            joint_torque_measured: vec![0.0; n],
            joint_torque_commanded: vec![0.0; n],
            joint_torque_external: vec![0.0; n],
        }
    }
}

/// Runs the driver on `lcm` until `stop` returns true or a rule is broken.
pub fn run(
    cfg: DriverConfig,
    lcm: &mut Lcm,
    status_channel: &str,
    command_channel: &str,
    stop: impl Fn() -> bool,
) -> anyhow::Result<()> {
    let (_sub, commands) = lcm.inbox::<LcmtIiwaCommand>(command_channel)?;
    let period = Duration::from_secs_f64(cfg.period_s);
    let clock = cfg.clone();
    let mut model = DriverModel::new(cfg);
    let started = Instant::now();
    let mut next = started;
    let mut last = started;
    while !stop() {
        let left = next.saturating_duration_since(Instant::now());
        lcm.handle_timeout(left)?;
        while let Ok(c) = commands.try_recv() {
            model
                .on_command(&c.msg, clock.controller_utime(started.elapsed()))
                .map_err(|e| anyhow::anyhow!("drake-iiwa-driver emulator aborts: {e}"))?;
        }
        let now = Instant::now();
        if now < next {
            continue;
        }
        let status = model.step(
            now.duration_since(last).as_secs_f64(),
            clock.controller_utime(now.duration_since(started)),
        );
        last = now;
        lcm.publish(status_channel, &status)?;
        next += period;
        if next < now {
            next = now + period;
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
    fn the_driver_rules_abort() {
        let cfg = DriverConfig::two_arms();
        let q0 = cfg.initial.clone();
        let mut m = DriverModel::new(DriverConfig {
            unsynced_statuses: 1,
            ..cfg
        });
        let s = m.step(0.005, 1_000_000);
        assert_eq!(s.utime, -1);
        assert_eq!(s.joint_position_measured, q0);
        assert!(matches!(
            m.on_command(&cmd(q0.clone()), 1_200_000),
            Err(Abort::TooEarly { .. })
        ));
        assert!(matches!(
            m.on_command(&cmd(q0[..7].to_vec()), 1_300_000),
            Err(Abort::JointCount { .. })
        ));
        let mut jump = q0.clone();
        jump[9] += 0.1;
        assert!(matches!(
            m.on_command(&cmd(jump), 1_300_000),
            Err(Abort::Jump { joint: 9, .. })
        ));
        let mut nan = q0.clone();
        nan[2] = f64::NAN;
        assert!(matches!(
            m.on_command(&cmd(nan), 1_300_000),
            Err(Abort::NotFinite { joint: 2 })
        ));
        let mut ok = q0.clone();
        ok[0] += 0.01;
        m.on_command(&cmd(ok.clone()), 1_300_000).unwrap();
        let s = m.step(0.005, 1_305_000);
        assert_eq!(s.joint_position_measured, ok);
        assert_eq!(s.joint_position_commanded, ok);
        assert!((s.joint_velocity_estimated[0] - 2.0).abs() < 1e-9);
    }

    #[test]
    fn the_controller_clock_starts_at_its_offset_and_drifts() {
        let cfg = DriverConfig {
            clock_start_s: 12.5,
            clock_drift_ppm: 100.0,
            ..DriverConfig::two_arms()
        };
        assert_eq!(cfg.controller_utime(Duration::ZERO), 12_500_000);
        // 100 s of host time: 100.01 s of controller time.
        assert_eq!(cfg.controller_utime(Duration::from_secs(100)), 112_510_000);
        let host = tma_bus::runtime::now_utime();
        assert!(DriverConfig::two_arms().controller_utime(Duration::from_secs(1)) < host / 1000);
    }

    #[test]
    fn a_lag_follows_gradually() {
        let cfg = DriverConfig {
            lag_s: 0.05,
            ..DriverConfig::two_arms()
        };
        let q0 = cfg.initial.clone();
        let mut m = DriverModel::new(cfg);
        m.step(0.005, 0);
        let mut target = q0.clone();
        target[0] += 0.04;
        m.on_command(&cmd(target), 300_000).unwrap();
        let s = m.step(0.005, 305_000);
        let moved = s.joint_position_measured[0] - q0[0];
        assert!(moved > 0.0 && moved < 0.01, "{moved}");
    }
}
