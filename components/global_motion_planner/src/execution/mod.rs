//! Executing a plan on the bridges: what is sent, when, and how it is
//! watched.
//!
//! * [`dispatch`]: [`dispatch::Dispatch`], the messages of one plan on the
//!   bridge clock — one trajectory per arm for its whole timeline, gripper
//!   commands inside the motion planners' dwells ([`dispatch::Dwells`]); no I/O.
//! * [`monitor`]: [`monitor::Monitor`], the watch that says when to stop
//!   (silent bridge, refusal, tracking error, gripper fault); no I/O.
//! * Here, [`execute`]: the two on the bus.
//!
//! [`execute`] reads the bridge clock from
//! `ARM_STATUS_<ARM>`, publishes `TMA_EXECUTION_PLAN`, sends the
//! [`Dispatch`] (one trajectory per arm, gripper commands as the clock
//! reaches them), follows it with a [`Monitor`] and reports
//! `TMA_TASK_STATUS` progress (`STATE_EXECUTING`, from dispatch on). Before anything is sent
//! the fresh statuses must say every arm's bridge is ready
//! ([`BridgeReadiness::check`]); a bridge that is not fails the task with its
//! reason and nothing moves. On a failure each arm gets a hold at its
//! measured position before the error is returned. A publish that fails is
//! logged; a trajectory or gripper command that could not be sent stops the
//! run like any other failure.

pub mod dispatch;
pub mod monitor;

use crate::execution::dispatch::{hold, Dispatch, Dwells};
use crate::execution::monitor::{Failure, Monitor};
use crate::node::messages::{execution_plan, publish_logged, status, Progress};
use crate::node::readiness::BridgeReadiness;
use crate::plan::ExecutionPlan;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::mpsc::Receiver;
use std::time::{Duration, Instant};
use tma_auth::{Signed, Signer};
use tma_bus::runtime::now_utime;
use tma_bus::{BusError, Lcm, Received};
use tma_lcmtypes::{channels, tma};

/// How execution is run and watched.
#[derive(Clone, Debug, PartialEq)]
pub struct ExecOptions {
    /// `ARM_STATUS_<ARM>` silent this long (wall) is a dead bridge.
    pub bridge_timeout: Duration,
    /// Largest joint distance from the plan at the same bridge time, rad.
    pub tracking_tolerance_rad: f64,
    /// Bridge time between dispatch and the plan's start, s.
    pub lead_s: f64,
    /// How often progress is published (wall).
    pub progress_every: Duration,
    /// The peers (process names) whose loss stops execution: the task
    /// planner and the motion planners.
    pub peers: Vec<String>,
    /// A peer once heard and then silent this long (wall), or saying
    /// `stopped`, is lost.
    pub peer_timeout: Duration,
}

impl Default for ExecOptions {
    fn default() -> Self {
        Self {
            bridge_timeout: Duration::from_secs(2),
            tracking_tolerance_rad: 0.1,
            lead_s: 0.5,
            progress_every: Duration::from_millis(500),
            peers: Vec::new(),
            peer_timeout: Duration::from_secs(1),
        }
    }
}

/// The bus side of execution: the node's LCM and its status inboxes.
pub struct Bridges<'a> {
    /// The node's LCM instance.
    pub lcm: &'a mut Lcm,
    /// `ARM_STATUS_<ARM>` of the plan's arms.
    pub arm_status: &'a Receiver<Received<tma::ArmStatus>>,
    /// `GRIPPER_STATUS_<ARM>` of the plan's arms.
    pub gripper_status: &'a Receiver<Received<tma::GripperStatus>>,
    /// `TMA_HEARTBEAT` of every process (the bridges' readiness states).
    pub heartbeat: &'a Receiver<Received<tma::Heartbeat>>,
    /// The latest statuses and heartbeats, kept current while executing.
    pub readiness: &'a mut BridgeReadiness,
    /// Set when the process is asked to stop.
    pub stop: &'a AtomicBool,
    /// Signs every trajectory and gripper command for its bridge's session.
    pub signer: &'a Signer,
}

/// Signs `msg` for the bridge of `arm` (the session of its latest status)
/// and publishes it on `channel`; a failure is logged and returned.
fn publish_command<M: Signed>(
    b: &Bridges,
    arm: &str,
    channel: &str,
    mut msg: M,
) -> Result<(), String> {
    let session = b.readiness.bridge_session(arm);
    b.signer.sign(&mut msg, session).map_err(|e| {
        tracing::warn!(%channel, error = %e, "not signed; not sent");
        e.to_string()
    })?;
    publish_logged(b.lcm, channel, &msg).map_err(|e| e.to_string())
}

/// How execution went.
#[derive(Clone, Debug, PartialEq)]
pub struct Executed {
    /// Bridge time of the plan's start, s (NaN when nothing was sent).
    pub start_s: f64,
    /// Bridge time from the start to the last arm's finish (or to the failure), s.
    pub executed_s: f64,
    /// Opens the grippers confirmed.
    pub placed: usize,
    /// Largest tracking error seen, rad.
    pub worst_tracking_rad: f64,
    /// Why it stopped early; `None` when every arm finished and every open was confirmed.
    pub error: Option<String>,
}

/// The latest bridge time of every arm, waiting up to the timeout for a status of each.
fn bridge_clock(
    b: &mut Bridges,
    arms: &[String],
    timeout: Duration,
) -> Result<Result<f64, Failure>, BusError> {
    // Statuses queued while planning are old: keep only the latest of
    // each arm, then listen afresh.
    b.lcm.handle_pending()?;
    drain(b);
    let mut heard: Vec<Option<f64>> = vec![None; arms.len()];
    let deadline = Instant::now() + timeout;
    while heard.iter().any(Option::is_none) && Instant::now() < deadline {
        b.lcm.handle_timeout(Duration::from_millis(10))?;
        for h in b.heartbeat.try_iter() {
            b.readiness.on_heartbeat(&h.msg, Instant::now());
        }
        for r in b.arm_status.try_iter() {
            if let Some(k) = arms.iter().position(|a| *a == r.msg.arm) {
                heard[k] = Some(r.msg.bridge_time_s).filter(|t| t.is_finite());
            }
            b.readiness.on_arm_status(r.msg, Instant::now());
        }
    }
    Ok(match heard.iter().position(Option::is_none) {
        Some(k) => Err(Failure::Silent {
            arm: arms[k].clone(),
            secs: timeout.as_secs_f64(),
        }),
        None => Ok(heard.iter().flatten().fold(f64::MIN, |m, t| m.max(*t))),
    })
}

/// Every queued status and heartbeat into the readiness view.
fn drain(b: &mut Bridges) {
    let now = Instant::now();
    for h in b.heartbeat.try_iter() {
        b.readiness.on_heartbeat(&h.msg, now);
    }
    for r in b.arm_status.try_iter() {
        b.readiness.on_arm_status(r.msg, now);
    }
}

/// The latest measured position of each of `arms` that has one.
fn measured(readiness: &BridgeReadiness, arms: &[String]) -> Vec<(String, Vec<f64>)> {
    arms.iter()
        .filter_map(|a| readiness.latest(a))
        .filter(|(_, s)| !s.position.is_empty())
        .map(|(_, s)| (s.arm.clone(), s.position.clone()))
        .collect()
}

/// Holds every arm at its latest measured position (a trajectory that stays
/// there, starting now), ids from `first_id`; a failed publish is logged.
fn hold_all(b: &Bridges, positions: &[(String, Vec<f64>)], first_id: i64) {
    for (k, (arm, q)) in positions.iter().enumerate() {
        let _ = publish_command(
            b,
            arm,
            &channels::arm_trajectory(arm),
            hold(arm, first_id + k as i64, q),
        );
    }
}

/// Executes `plan` of task `request_id` (see the module docs), its gripper
/// commands inside `dwells`; `base` carries the planning time and piece
/// count into the progress reports.
pub fn execute(
    b: &mut Bridges,
    request_id: i64,
    plan: &ExecutionPlan,
    opts: &ExecOptions,
    dwells: Dwells,
    base: &Progress,
) -> Result<Executed, BusError> {
    let arms: Vec<String> = plan.arms.iter().map(|a| a.arm.clone()).collect();
    let mut out = Executed {
        start_s: f64::NAN,
        executed_s: 0.0,
        placed: 0,
        worst_tracking_rad: 0.0,
        error: None,
    };
    let now_s = match bridge_clock(b, &arms, opts.bridge_timeout)? {
        Ok(t) => t,
        Err(f) => {
            out.error = Some(f.to_string());
            return Ok(out);
        }
    };
    if let Err(e) = b
        .readiness
        .check(&arms, Instant::now(), opts.bridge_timeout)
    {
        tracing::warn!(request_id, "not dispatched: {e}");
        out.error = Some(e);
        return Ok(out);
    }
    let start_s = now_s + opts.lead_s;
    out.start_s = start_s;
    let first_id = now_utime();
    let mut dispatch = Dispatch::new(plan, start_s, dwells, first_id);
    let mut monitor = Monitor::new(
        &dispatch.arms,
        start_s,
        opts.tracking_tolerance_rad,
        opts.bridge_timeout,
        &dispatch.command_ids(true),
        &dispatch.command_ids(false),
        Instant::now(),
    );
    let opens = dispatch.command_ids(true).len();
    let _ = publish_logged(
        b.lcm,
        channels::EXECUTION_PLAN,
        &execution_plan(request_id, plan, (start_s * 1e6).round() as i64),
    );
    let mut unsent = None;
    let mut sent = Vec::new();
    for (channel, m) in dispatch.trajectories() {
        let arm = m.arm.clone();
        match publish_command(b, &arm, &channel, m) {
            Ok(()) => sent.push(arm),
            Err(e) => {
                unsent = Some(format!("the trajectory could not be sent: {e}"));
                break;
            }
        }
    }
    if let Some(e) = unsent {
        // Stop the arms that got theirs where their bridge last saw them.
        let positions = measured(b.readiness, &sent);
        hold_all(b, &positions, first_id + 10_000);
        tracing::warn!(request_id, "execution stopped: {e}");
        out.error = Some(e);
        return Ok(out);
    }
    tracing::info!(
        request_id,
        start_s,
        makespan_s = plan.makespan_s(),
        "dispatched"
    );
    // The planners as they were at dispatch: one that dies, or dies and is
    // started again, stops the task.
    let peers = b.readiness.peer_sessions(&opts.peers);
    // Each arm's bridge as it was at dispatch: a status with another session
    // comes from a bridge started again, which lost the trajectory.
    let bridges: Vec<(String, i64)> = arms
        .iter()
        .map(|a| (a.clone(), b.readiness.bridge_session(a)))
        .collect();
    // The first report goes out on the first pass: EXECUTING from dispatch.
    let mut last_report: Option<Instant> = None;
    let mut finished_at: Option<Instant> = None;
    let failure = loop {
        if b.lcm.handle_timeout(Duration::from_millis(2))? {
            // Drain: one message per pass would lag a racing clock.
            b.lcm.handle_pending()?;
        }
        let now = Instant::now();
        let mut failed = None;
        for h in b.heartbeat.try_iter() {
            b.readiness.on_heartbeat(&h.msg, now);
        }
        let mut restarted = None;
        for r in b.arm_status.try_iter() {
            let was = bridges
                .iter()
                .find(|(a, _)| *a == r.msg.arm)
                .map_or(0, |(_, s)| *s);
            if was != 0 && r.msg.session != was {
                restarted.get_or_insert(format!(
                    "the bridge of arm {} was started again (a new session): it lost the trajectory",
                    r.msg.arm
                ));
            } else if let Err(f) = monitor.on_status(&r.msg, now) {
                failed.get_or_insert(f);
            }
            b.readiness.on_arm_status(r.msg, now);
        }
        if restarted.is_some() {
            break restarted;
        }
        for r in b.gripper_status.try_iter() {
            if let Err(f) = monitor.on_gripper(&r.msg) {
                failed.get_or_insert(f);
            }
        }
        if let Some(f) = failed.or_else(|| monitor.check_silence(now).err()) {
            break Some(f.to_string());
        }
        if let Some(lost) = b.readiness.lost_peer(&peers, now, opts.peer_timeout) {
            break Some(format!("{lost}: the task stops and the arms hold"));
        }
        if let Some(t) = monitor.bridge_time() {
            let mut unsent = None;
            for (channel, cmd) in dispatch.due(t) {
                let arm = cmd.arm.clone();
                if let Err(e) = publish_command(b, &arm, &channel, cmd) {
                    unsent = Some(format!("a gripper command could not be sent: {e}"));
                    break;
                }
            }
            if unsent.is_some() {
                break unsent;
            }
            out.executed_s = (t - start_s).max(0.0);
        }
        out.placed = monitor.placed();
        if let (Some(t), true) = (monitor.finished_s(), dispatch.all_sent()) {
            out.executed_s = t;
            if out.placed == opens {
                break None;
            }
            let since = *finished_at.get_or_insert(now);
            if now.duration_since(since) > opts.bridge_timeout {
                break Some(format!(
                    "the grippers confirmed {} of {opens} opens within {:.1} s of the end",
                    out.placed,
                    opts.bridge_timeout.as_secs_f64()
                ));
            }
        }
        if b.stop.load(Ordering::Relaxed) {
            break Some("the global motion planner was asked to stop".into());
        }
        if last_report.map_or(true, |t| now.duration_since(t) >= opts.progress_every) {
            last_report = Some(now);
            let p = Progress {
                executed_s: out.executed_s,
                pieces_placed: out.placed as i32,
                ..base.clone()
            };
            let msg = format!(
                "executing: {:.1} of {:.1} s planned, {} of {} pieces placed",
                out.executed_s,
                plan.makespan_s(),
                out.placed,
                base.pieces_total
            );
            let fraction = 0.4 + 0.6 * (out.executed_s / plan.makespan_s().max(1e-9)).min(1.0);
            let _ = publish_logged(
                b.lcm,
                channels::TASK_STATUS,
                &status(
                    request_id,
                    tma::TaskStatus::STATE_EXECUTING,
                    fraction,
                    &msg,
                    "",
                    &p,
                    "",
                ),
            );
        }
    };
    out.worst_tracking_rad = monitor.worst_rad;
    if let Some(e) = failure {
        // The monitor's positions, else the last status heard before dispatch.
        let mut positions = monitor.positions();
        let unseen: Vec<String> = arms
            .iter()
            .filter(|a| !positions.iter().any(|(p, _)| p == *a))
            .cloned()
            .collect();
        positions.extend(measured(b.readiness, &unseen));
        hold_all(b, &positions, first_id + 10_000);
        tracing::warn!(request_id, "execution stopped: {e}");
        out.error = Some(e);
    }
    Ok(out)
}
