//! The GMP process on the bus.
//!
//! * Here, [`run`]: the process's loop (below).
//! * [`task_request`]: a task from `TMA_TASK_REQUEST` and a sequence of it
//!   from `TMA_SEQUENCE`, every error naming its field.
//! * [`bus_planner`]: [`bus_planner::BusPlanner`], the motion planner
//!   processes as the GMP's `ArmPlanner` (`TMA_PLAN_REQUEST_<ARM>` →
//!   `TMA_PLAN_<ARM>`).
//! * [`readiness`]: [`readiness::BridgeReadiness`], whether the bridges take
//!   trajectories now.
//! * [`messages`]: what the process publishes (feedback, execution plan,
//!   task status), built with no I/O.
//!
//! Executing a plan is `crate::execution`.
//!
//! [`run`] learns tasks from `TMA_TASK_REQUEST` (by `request_id`), answers
//! `TMA_SEQUENCE` candidates with `TMA_SEQUENCE_FEEDBACK` (every conflict
//! with its round motions and context,
//! [`crate::verify::conflicts::check_task_under`] the task's strategy), and plans, publishes and
//! executes final sequences, reporting in `TMA_TASK_STATUS`. Motions come
//! from the motion planner processes ([`BusPlanner`], cached per task); bad
//! bus input and missing peers are errors in the replies, never panics or
//! hangs.
//!
//! A task that will move the arms is refused at once (`STATE_FAILED`, the
//! bridge's reason) when the latest `ARM_STATUS_<ARM>` and heartbeats say a
//! bridge does not take trajectories ([`BridgeReadiness`]); its later
//! `TMA_SEQUENCE`s get the same reason. A publish that fails is logged and
//! the node goes on; only a bus that cannot receive ends it. Everything kept
//! per request is bounded ([`MAX_TASKS`], [`MAX_REFUSED`]).

pub mod bus_planner;
pub mod messages;
pub mod readiness;
pub mod task_request;

use crate::execution::dispatch::Dwells;
use crate::execution::{execute, Bridges, ExecOptions};
use crate::node::bus_planner::BusPlanner;
use crate::node::messages::{
    execution_plan, feedback, feedback_error, publish_logged, status, Progress,
};
use crate::node::readiness::BridgeReadiness;
use crate::node::task_request::{parse_task, sequence_of, TaskSpec};
use crate::planner::cache::CachedPlanner;
use crate::strategy::plan_sequence::plan_sequence;
use crate::verify::conflicts::check_task_under;
use crate::verify::summary::PlanSummary;
use std::collections::HashMap;
use std::sync::mpsc::Receiver;
use std::time::{Duration, Instant};
use tma_auth::{Signer, Verifier};
use tma_bus::runtime::Component;
use tma_bus::{BusError, Lcm, Received};
use tma_cell::Cell;
use tma_lcmtypes::{channels, tma};

/// How the GMP process talks to its peers.
#[derive(Clone, Debug)]
pub struct NodeConfig {
    /// How long to wait for a motion planner's answer to one plan request.
    pub plan_timeout: Duration,
    /// Execution: bridge timeout, tracking tolerance, lead (the dwells are
    /// the cell file's, [`Dwells::from_cell`]).
    pub exec: ExecOptions,
    /// The task planner's process name: a task request must name its session.
    pub task_planner: String,
}

/// How the GMP authenticates: it checks task requests and signs what it
/// sends the bridges.
#[derive(Debug)]
pub struct NodeAuth {
    /// Checks `TMA_TASK_REQUEST` (for the task planner's session).
    pub requests: Verifier,
    /// Signs trajectories and gripper commands.
    pub signer: Signer,
}

/// How long a task request waits for the task planner's first heartbeat
/// (its session) when none was heard yet: five heartbeat periods.
pub const SESSION_WAIT: Duration = Duration::from_secs(1);

/// Tasks kept at most (the oldest is forgotten first).
pub const MAX_TASKS: usize = 64;
/// Refused requests whose reason is kept for their sequences, at most (the
/// oldest is forgotten first).
pub const MAX_REFUSED: usize = 256;

/// Why recent requests were refused, by request id (at most
/// [`MAX_REFUSED`], the oldest refusal forgotten first).
#[derive(Default)]
struct Refusals {
    by_id: HashMap<i64, (u64, String)>,
    next: u64,
}

impl Refusals {
    fn insert(&mut self, id: i64, why: String) {
        if !self.by_id.contains_key(&id) && self.by_id.len() >= MAX_REFUSED {
            if let Some(old) = self
                .by_id
                .iter()
                .min_by_key(|(_, (n, _))| *n)
                .map(|(k, _)| *k)
            {
                self.by_id.remove(&old);
            }
        }
        self.next += 1;
        self.by_id.insert(id, (self.next, why));
    }

    fn get(&self, id: i64) -> Option<&str> {
        self.by_id.get(&id).map(|(_, w)| w.as_str())
    }

    fn remove(&mut self, id: i64) {
        self.by_id.remove(&id);
    }
}

struct Task<'p> {
    spec: TaskSpec,
    planner: CachedPlanner<'p>,
    planning_ms: f64,
    learned: Instant,
}

fn arms_pattern(prefix: &str, cell: &Cell) -> String {
    let names: Vec<String> = cell.arms.iter().map(|a| a.name.to_uppercase()).collect();
    format!("{prefix}({})", names.join("|"))
}

/// The node's inboxes of bridge statuses and heartbeats.
struct Listening {
    arm_status: Receiver<Received<tma::ArmStatus>>,
    gripper_status: Receiver<Received<tma::GripperStatus>>,
    heartbeat: Receiver<Received<tma::Heartbeat>>,
}

impl Listening {
    /// Takes what has come into `readiness`; gripper statuses matter only
    /// while executing and are dropped.
    fn drain(&self, readiness: &mut BridgeReadiness) {
        let now = Instant::now();
        for r in self.arm_status.try_iter() {
            readiness.on_arm_status(r.msg, now);
        }
        for h in self.heartbeat.try_iter() {
            readiness.on_heartbeat(&h.msg, now);
        }
        while self.gripper_status.try_recv().is_ok() {}
    }
}

/// Whether the bridges of `arms` take trajectories now; just after start-up
/// it first listens until each arm was heard or the bridge timeout passed.
fn bridges_ready(
    lcm: &mut Lcm,
    inboxes: &Listening,
    readiness: &mut BridgeReadiness,
    arms: &[String],
    timeout: Duration,
) -> Result<Result<(), String>, BusError> {
    inboxes.drain(readiness);
    while readiness.may_still_hear(arms, Instant::now(), timeout) {
        lcm.handle_timeout(Duration::from_millis(10))?;
        inboxes.drain(readiness);
    }
    Ok(readiness.check(arms, Instant::now(), timeout))
}

/// Serves until the component is asked to stop.
pub fn run(
    comp: &mut Component,
    cell: &Cell,
    config: &NodeConfig,
    mut auth: NodeAuth,
) -> Result<(), BusError> {
    let bus = BusPlanner::new(cell, comp.lcm.url(), config.plan_timeout)?
        .watching(&config.exec.peers, config.exec.peer_timeout);
    let requests = comp
        .lcm
        .inbox::<tma::TaskRequest>(channels::TASK_REQUEST)?
        .1;
    let sequences = comp.lcm.inbox::<tma::Sequence>(channels::SEQUENCE)?.1;
    let inboxes = Listening {
        arm_status: comp
            .lcm
            .inbox::<tma::ArmStatus>(&arms_pattern("ARM_STATUS_", cell))?
            .1,
        gripper_status: comp
            .lcm
            .inbox::<tma::GripperStatus>(&arms_pattern("GRIPPER_STATUS_", cell))?
            .1,
        heartbeat: comp.lcm.inbox::<tma::Heartbeat>(channels::HEARTBEAT)?.1,
    };
    let arms: Vec<String> = cell.arms.iter().map(|a| a.name.clone()).collect();
    let mut readiness = BridgeReadiness::new(&arms, Instant::now());
    let mut tasks: HashMap<i64, Task> = HashMap::new();
    let mut refused = Refusals::default();
    let stop = comp.stop_flag();
    comp.set_state("ready");
    while !comp.should_stop() {
        comp.lcm.handle_timeout(Duration::from_millis(50))?;
        inboxes.drain(&mut readiness);
        for r in requests.try_iter() {
            let id = r.msg.request_id;
            // Just started, the node may not have heard the task planner yet
            // (it beats every 0.2 s): listen a little before judging.
            let until = Instant::now() + SESSION_WAIT;
            while readiness.session_of(&config.task_planner) == 0 && Instant::now() < until {
                comp.lcm.handle_timeout(Duration::from_millis(10))?;
                inboxes.drain(&mut readiness);
            }
            let session = readiness.session_of(&config.task_planner);
            if let Err(e) = auth.requests.check(&r.msg, session) {
                // The task planner answers it; a live task of this id stays.
                tracing::warn!(request_id = id, "task request refused: {e}");
                if !tasks.contains_key(&id) {
                    refused.insert(id, format!("task request refused: {e}"));
                }
                continue;
            }
            let spec = match parse_task(cell, &r.msg) {
                Ok(spec) => spec,
                Err(e) => {
                    refuse(&comp.lcm, &mut refused, id, e.to_string());
                    continue;
                }
            };
            if !spec.plan_only {
                let timeout = config.exec.bridge_timeout;
                let ready = bridges_ready(&mut comp.lcm, &inboxes, &mut readiness, &arms, timeout)?;
                if let Err(why) = ready {
                    refuse(&comp.lcm, &mut refused, id, why);
                    continue;
                }
            }
            tracing::info!(
                request_id = id,
                pieces = spec.pieces.len(),
                strategy = spec.strategy.name(),
                "task learned"
            );
            if tasks.len() >= MAX_TASKS {
                if let Some(old) = tasks.iter().min_by_key(|(_, t)| t.learned).map(|(k, _)| *k) {
                    tasks.remove(&old);
                }
            }
            refused.remove(id);
            tasks.insert(
                id,
                Task {
                    spec,
                    planner: CachedPlanner::new(&bus),
                    planning_ms: 0.0,
                    learned: Instant::now(),
                },
            );
        }
        for r in sequences.try_iter() {
            let seq = r.msg;
            let Some(task) = tasks.get_mut(&seq.request_id) else {
                let why = refused.get(seq.request_id).map_or_else(
                    || format!("unknown request id {}: no TMA_TASK_REQUEST with it reached the global motion planner", seq.request_id),
                    |e| format!("the task request was refused: {e}"),
                );
                if seq.kind == tma::Sequence::KIND_CANDIDATE {
                    let _ = publish_logged(
                        &comp.lcm,
                        channels::SEQUENCE_FEEDBACK,
                        &feedback_error(seq.request_id, seq.iteration, &why),
                    );
                } else {
                    let _ = publish_logged(
                        &comp.lcm,
                        channels::TASK_STATUS,
                        &status(
                            seq.request_id,
                            tma::TaskStatus::STATE_FAILED,
                            0.0,
                            "global motion planner cannot execute the sequence",
                            &why,
                            &Progress::default(),
                            "",
                        ),
                    );
                }
                continue;
            };
            if seq.kind == tma::Sequence::KIND_CANDIDATE {
                comp.set_state("verifying");
                candidate(&comp.lcm, cell, task, &seq);
            } else {
                comp.set_state("executing");
                let mut b = Bridges {
                    lcm: &mut comp.lcm,
                    arm_status: &inboxes.arm_status,
                    gripper_status: &inboxes.gripper_status,
                    heartbeat: &inboxes.heartbeat,
                    readiness: &mut readiness,
                    stop: &stop,
                    signer: &auth.signer,
                };
                final_sequence(&mut b, cell, task, &seq, &config.exec)?;
                tasks.remove(&seq.request_id);
            }
            comp.set_state("ready");
        }
    }
    Ok(())
}

/// Refuses request `id` at once (`STATE_FAILED` with `why`) and keeps `why`
/// for its sequences.
fn refuse(lcm: &Lcm, refused: &mut Refusals, id: i64, why: String) {
    tracing::warn!(request_id = id, error = %why, "task refused");
    let _ = publish_logged(
        lcm,
        channels::TASK_STATUS,
        &status(
            id,
            tma::TaskStatus::STATE_FAILED,
            0.0,
            "global motion planner refused the task",
            &why,
            &Progress::default(),
            "",
        ),
    );
    refused.insert(id, why);
}

fn candidate(lcm: &Lcm, cell: &Cell, task: &mut Task, seq: &tma::Sequence) {
    let began = Instant::now();
    let fb = match sequence_of(cell, &task.spec, seq) {
        Err(e) => feedback_error(seq.request_id, seq.iteration, &e.to_string()),
        Ok(s) => {
            let spec = &task.spec;
            let checked = check_task_under(cell, &s, &task.planner, spec.strategy, &spec.options);
            let ms = began.elapsed().as_secs_f64() * 1e3;
            task.planning_ms += ms;
            feedback(seq.request_id, seq.iteration, &checked, ms)
        }
    };
    tracing::info!(request_id = seq.request_id, iteration = seq.iteration, free = fb.collision_free, conflicts = fb.num_conflicts, check_ms = fb.check_ms, error = %fb.error, "candidate verified");
    let _ = publish_logged(lcm, channels::SEQUENCE_FEEDBACK, &fb);
}

fn final_sequence(
    b: &mut Bridges,
    cell: &Cell,
    task: &mut Task,
    seq: &tma::Sequence,
    opts: &ExecOptions,
) -> Result<(), BusError> {
    let id = seq.request_id;
    let spec = &task.spec;
    let mut p = Progress {
        planning_ms: task.planning_ms,
        pieces_total: spec.pieces.len() as i32,
        ..Default::default()
    };
    let publish =
        |lcm: &Lcm, state: i8, progress: f64, msg: &str, err: &str, p: &Progress, json: &str| {
            if !err.is_empty() {
                tracing::warn!(request_id = id, error = %err, "task failed");
            }
            let _ = publish_logged(
                lcm,
                channels::TASK_STATUS,
                &status(id, state, progress, msg, err, p, json),
            );
        };
    let failed = tma::TaskStatus::STATE_FAILED;
    let s = match sequence_of(cell, spec, seq) {
        Ok(s) => s,
        Err(e) => {
            publish(b.lcm, failed, 0.0, "bad sequence", &e.to_string(), &p, "");
            return Ok(());
        }
    };
    let name = spec.strategy.name();
    publish(
        b.lcm,
        tma::TaskStatus::STATE_PLANNING,
        0.3,
        &format!("planning the {name} execution"),
        "",
        &p,
        "",
    );
    let began = Instant::now();
    let planned = plan_sequence(cell, &task.planner, &s, spec.strategy, &spec.options);
    p.planning_ms += began.elapsed().as_secs_f64() * 1e3;
    let planned = match planned {
        Ok(x) => x,
        Err(e) => {
            publish(
                b.lcm,
                failed,
                0.3,
                &format!("{name} planning failed"),
                &e.to_string(),
                &p,
                "",
            );
            return Ok(());
        }
    };
    let plan = &planned.plan;
    let summary = PlanSummary::new(&planned, &spec.options);
    tracing::info!(
        request_id = id,
        makespan_s = plan.makespan_s(),
        planning_ms = p.planning_ms,
        "plan ready"
    );
    let (error, executed) = if spec.plan_only {
        let _ = publish_logged(
            b.lcm,
            channels::EXECUTION_PLAN,
            &execution_plan(id, plan, 0),
        );
        (None, None)
    } else {
        let ex = execute(b, id, plan, opts, Dwells::from_cell(cell), &p)?;
        p.executed_s = ex.executed_s;
        p.pieces_placed = ex.placed as i32;
        (ex.error.clone(), Some(ex))
    };
    let mut json = serde_json::to_value(&summary).unwrap_or_default();
    if let Some(o) = json.as_object_mut() {
        o.insert("planning_ms".into(), p.planning_ms.into());
        o.insert("executed".into(), executed.is_some().into());
        o.insert("executed_s".into(), p.executed_s.into());
        o.insert("planned_makespan_s".into(), plan.makespan_s().into());
        o.insert("pieces_placed".into(), p.pieces_placed.into());
        o.insert("pieces_total".into(), p.pieces_total.into());
        if let Some(ex) = &executed {
            o.insert(
                "max_tracking_error_rad".into(),
                ex.worst_tracking_rad.into(),
            );
        }
    }
    let json = json.to_string();
    match error {
        None => {
            let msg = match executed {
                Some(_) => format!(
                    "done: {} pieces placed in {:.2} s (planned {:.2} s)",
                    p.pieces_placed,
                    p.executed_s,
                    plan.makespan_s()
                ),
                None => format!("planned (plan only): makespan {:.2} s", plan.makespan_s()),
            };
            publish(b.lcm, tma::TaskStatus::STATE_DONE, 1.0, &msg, "", &p, &json)
        }
        Some(e) => publish(b.lcm, failed, 0.4, "execution failed", &e, &p, &json),
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn refusals_are_bounded_and_the_oldest_is_forgotten_first() {
        let mut r = Refusals::default();
        for id in 0..(MAX_REFUSED as i64 + 5) {
            r.insert(id, format!("why {id}"));
        }
        assert_eq!(r.by_id.len(), MAX_REFUSED);
        assert!((0..5).all(|id| r.get(id).is_none()));
        assert_eq!(r.get(5), Some("why 5"));
        // Refused again: kept as the newest, nothing else dropped.
        r.insert(5, "again".into());
        assert_eq!(r.by_id.len(), MAX_REFUSED);
        r.insert(1000, "new".into());
        assert_eq!(r.get(5), Some("again"));
        assert!(r.get(6).is_none());
        r.remove(5);
        assert!(r.get(5).is_none());
    }
}
