//! The bridge's transport loop: puts a [`Bridge`] and the gripper threads on
//! the bus. Thin by design — every decision is in the translators.
//!
//! * `IIWA_STATUS` (raw bytes, so nothing is allocated per cycle) → one
//!   `IIWA_COMMAND` and one `ARM_STATUS_<ARM>` per arm, in the handler.
//! * `ARM_TRAJECTORY_<ARM>`, `TMA_HEARTBEAT`, `TMA_ESTOP` → the bridge, then
//!   `ARM_STATUS_<ARM>` at once, so a refusal or hold is seen even while the
//!   driver is silent.
//! * `GRIPPER_COMMAND_<ARM>` → that arm's gripper thread
//!   ([`crate::gripper_link`]); an arm without a gripper answers each command
//!   with a `FAULT` status saying so.
//! * Every `tick_s` the holds are re-evaluated (a stale driver sends nothing
//!   that would), and while the driver is stale or not seen yet
//!   `ARM_STATUS_<ARM>` goes out every `quiet_status_s`.
//! * The heartbeat state says whether trajectories are taken
//!   ([`tma_wire::readiness`]): `ready`, `waiting: no IIWA_STATUS on
//!   <channel>`, `waiting: driver start-up …`, or `holding: <reason>`.

use crate::bridge::Bridge;
use crate::gripper_link::{spawn_gripper, GripperConfig};
use std::sync::mpsc;
use std::sync::{Arc, Mutex};
use std::time::{Duration, Instant};
use tma_bus::runtime::{now_utime, Component};
use tma_bus::{BusError, Publisher};
use tma_lcmtypes::channels;
use tma_lcmtypes::tma::{Estop, GripperCommand, GripperStatus, Heartbeat, JointTrajectory};

/// Channels and periods of the loop.
#[derive(Clone, Debug, PartialEq)]
pub struct TransportConfig {
    /// The driver's status channel (its `--lcm_status_channel`).
    pub status_channel: String,
    /// The driver's command channel (its `--lcm_command_channel`).
    pub command_channel: String,
    /// One entry per arm that has a gripper.
    pub grippers: Vec<GripperConfig>,
    /// Hold re-evaluation period, s.
    pub tick_s: f64,
    /// `ARM_STATUS` period while the driver is silent, s.
    pub quiet_status_s: f64,
}

struct Shared {
    bridge: Bridge,
    publisher: Publisher,
    status_channels: Vec<String>,
    bad_logged: u64,
}

impl Shared {
    fn publish_statuses(&mut self, now: i64) {
        for k in 0..self.status_channels.len() {
            match self.bridge.arm_status(k, now) {
                Ok(bytes) => {
                    if let Err(e) = self.publisher.publish_raw(&self.status_channels[k], bytes) {
                        tracing::warn!(error = %e, "ARM_STATUS not published");
                    }
                }
                Err(e) => tracing::error!(error = %e, "ARM_STATUS not encodable"),
            }
        }
    }
}

fn lock(s: &Mutex<Shared>) -> std::sync::MutexGuard<'_, Shared> {
    s.lock().unwrap_or_else(|p| p.into_inner())
}

/// Whether a gripper command is authenticated for the bridge; a refusal is
/// logged and counted, and the command goes nowhere.
fn authentic(s: &Mutex<Shared>, cmd: &GripperCommand) -> bool {
    match lock(s).bridge.authenticate(cmd) {
        Ok(_) => true,
        Err(e) => {
            tracing::warn!(arm = %cmd.arm, id = cmd.command_id, "gripper command refused: {e}");
            false
        }
    }
}

/// Runs the bridge on `comp`'s bus until it is asked to stop.
pub fn run(bridge: Bridge, comp: &mut Component, cfg: &TransportConfig) -> Result<(), BusError> {
    let names: Vec<String> = bridge.arm_names().map(str::to_string).collect();
    let shared = Arc::new(Mutex::new(Shared {
        status_channels: names.iter().map(|a| channels::arm_status(a)).collect(),
        bridge,
        publisher: comp.lcm.publisher(),
        bad_logged: 0,
    }));

    let s = shared.clone();
    let command_channel = cfg.command_channel.clone();
    comp.lcm
        .subscribe_raw(&cfg.status_channel, move |_, data, _| {
            let mut g = lock(&s);
            let sh = &mut *g;
            let now = now_utime();
            match sh.bridge.on_status(data, now) {
                Ok(Some(cmd)) => {
                    if let Err(e) = sh.publisher.publish_raw(&command_channel, cmd) {
                        tracing::error!(error = %e, "IIWA_COMMAND not published");
                    }
                }
                Ok(None) => {}
                Err(e) => {
                    sh.bad_logged += 1;
                    if sh.bad_logged <= 5 || sh.bad_logged.is_multiple_of(1000) {
                        tracing::warn!(error = %e, count = sh.bad_logged, "IIWA_STATUS dropped");
                    }
                    return;
                }
            }
            sh.publish_statuses(now);
        })?;

    for (k, arm) in names.iter().enumerate() {
        let s = shared.clone();
        comp.lcm.subscribe::<JointTrajectory>(&channels::arm_trajectory(arm), move |r| {
            let mut g = lock(&s);
            let now = now_utime();
            match g.bridge.on_trajectory(k, &r.msg, now) {
                Ok(()) => tracing::info!(arm = k, id = r.msg.trajectory_id, "trajectory accepted"),
                Err(e) => tracing::warn!(arm = k, id = r.msg.trajectory_id, error = %e, "trajectory refused"),
            }
            g.publish_statuses(now);
        })?;
    }

    let s = shared.clone();
    comp.lcm
        .subscribe::<Heartbeat>(channels::HEARTBEAT, move |r| {
            let mut g = lock(&s);
            let before = g.bridge.hold_cause();
            let now = now_utime();
            g.bridge.on_heartbeat(&r.msg, now);
            if g.bridge.hold_cause() != before {
                g.publish_statuses(now);
            }
        })?;

    let s = shared.clone();
    comp.lcm.subscribe::<Estop>(channels::ESTOP, move |r| {
        let mut g = lock(&s);
        let now = now_utime();
        g.bridge.on_estop(&r.msg, now);
        tracing::warn!(engaged = r.msg.engaged, source = %r.msg.source, reason = %r.msg.reason, "TMA_ESTOP");
        g.publish_statuses(now);
    })?;

    let stop = comp.stop_flag();
    let mut threads = Vec::new();
    for arm in &names {
        let channel = channels::gripper_command(arm);
        match cfg.grippers.iter().find(|g| &g.arm == arm) {
            Some(gc) => {
                let (tx, rx) = mpsc::channel();
                let s = shared.clone();
                comp.lcm.subscribe::<GripperCommand>(&channel, move |r| {
                    if !authentic(&s, &r.msg) {
                        return;
                    }
                    // The gripper thread may be gone at shutdown; then nothing is to be done.
                    let _ = tx.send(r.msg);
                })?;
                match spawn_gripper(gc.clone(), rx, comp.lcm.publisher(), stop.clone()) {
                    Ok(h) => threads.push(h),
                    Err(e) => tracing::error!(arm = %arm, error = %e, "gripper thread not started"),
                }
                tracing::info!(arm = %arm, addr = %gc.addr, "gripper over Modbus TCP");
            }
            None => {
                let publisher = comp.lcm.publisher();
                let arm = arm.clone();
                let s = shared.clone();
                comp.lcm.subscribe::<GripperCommand>(&channel, move |r| {
                    if !authentic(&s, &r.msg) {
                        return;
                    }
                    let status = GripperStatus {
                        utime: now_utime(),
                        arm: arm.clone(),
                        command_id: r.msg.command_id,
                        state: GripperStatus::STATE_FAULT,
                        object_detected: false,
                        num_fingers: 0,
                        finger_position: vec![],
                        message: format!(
                            "no gripper configured for arm {arm} (--gripper {arm}=HOST[:PORT])"
                        ),
                    };
                    if let Err(e) = publisher.publish(&channels::gripper_status(&arm), &status) {
                        tracing::warn!(error = %e, "GRIPPER_STATUS not published");
                    }
                })?;
            }
        }
    }

    let tick = Duration::from_secs_f64(cfg.tick_s.max(0.001));
    let quiet = Duration::from_secs_f64(cfg.quiet_status_s.max(0.01));
    let mut last_quiet = Instant::now();
    let mut last_state = String::new();
    while !comp.should_stop() {
        comp.lcm.handle_timeout(tick)?;
        // Everything already queued first, so a late wake-up is not taken for a silent driver.
        comp.lcm.handle_pending()?;
        let mut g = lock(&shared);
        let now = now_utime();
        let stale = g.bridge.update_holds(now);
        let unseen = !g.bridge.arm(0).initialized();
        if (stale || unseen) && last_quiet.elapsed() >= quiet {
            g.publish_statuses(now);
            last_quiet = Instant::now();
        }
        let state = heartbeat_state(&g.bridge, &cfg.status_channel);
        drop(g);
        if state != last_state {
            comp.set_state(&state);
            last_state = state;
        }
    }
    for h in threads {
        let _ = h.join();
    }
    Ok(())
}

/// The heartbeat state of the bridge now (see the module docs).
fn heartbeat_state(bridge: &Bridge, status_channel: &str) -> String {
    use tma_wire::readiness;
    match bridge.not_ready() {
        None => readiness::READY.to_string(),
        Some(why) if bridge.hold_cause().is_some() => {
            readiness::holding(why.strip_prefix("holding: ").unwrap_or(why))
        }
        Some(_) if !bridge.synchronised() => {
            readiness::waiting(&format!("no IIWA_STATUS on {status_channel}"))
        }
        Some(why) => readiness::waiting(why),
    }
}
