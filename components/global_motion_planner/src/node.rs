//! The GMP process's loop: learns tasks from `TMA_TASK_REQUEST` (by
//! `request_id`), answers `TMA_SEQUENCE` candidates with
//! `TMA_SEQUENCE_FEEDBACK`, and plans, publishes and executes final
//! sequences, reporting in `TMA_TASK_STATUS`. Motions come from the motion
//! planner processes ([`BusPlanner`], cached per task); bad bus input and
//! missing peers are errors in the replies, never panics or hangs.

use crate::bus_planner::BusPlanner;
use crate::cache::CachedPlanner;
use crate::execution::{execute, Bridges, ExecOptions};
use crate::messages::{execution_plan, feedback, feedback_error, status, Progress};
use crate::strategy::plan_sequence;
use crate::summary::PlanSummary;
use crate::tasks::{parse_task, sequence_of, TaskSpec};
use crate::verify::verify_sequence;
use std::collections::HashMap;
use std::time::{Duration, Instant};
use tma_bus::runtime::Component;
use tma_bus::{BusError, Lcm};
use tma_cell::Cell;
use tma_lcmtypes::{channels, tma};

/// How the GMP process talks to its peers.
#[derive(Clone, Debug)]
pub struct NodeConfig {
    /// How long to wait for a motion planner's answer to one plan request.
    pub plan_timeout: Duration,
    /// Execution: bridge timeout, tracking tolerance, lead, dwells.
    pub exec: ExecOptions,
}

/// Tasks kept at most (the oldest is forgotten first).
pub const MAX_TASKS: usize = 64;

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

/// Serves until the component is asked to stop.
pub fn run(comp: &mut Component, cell: &Cell, config: &NodeConfig) -> Result<(), BusError> {
    let bus = BusPlanner::new(cell, comp.lcm.url(), config.plan_timeout)?;
    let requests = comp
        .lcm
        .inbox::<tma::TaskRequest>(channels::TASK_REQUEST)?
        .1;
    let sequences = comp.lcm.inbox::<tma::Sequence>(channels::SEQUENCE)?.1;
    let arm_status = comp
        .lcm
        .inbox::<tma::ArmStatus>(&arms_pattern("ARM_STATUS_", cell))?
        .1;
    let gripper_status = comp
        .lcm
        .inbox::<tma::GripperStatus>(&arms_pattern("GRIPPER_STATUS_", cell))?
        .1;
    let mut tasks: HashMap<i64, Task> = HashMap::new();
    let mut refused: HashMap<i64, String> = HashMap::new();
    let stop = comp.stop_flag();
    comp.set_state("ready");
    while !comp.should_stop() {
        comp.lcm.handle_timeout(Duration::from_millis(50))?;
        // Statuses matter only while executing; do not let them pile up.
        while arm_status.try_recv().is_ok() || gripper_status.try_recv().is_ok() {}
        for r in requests.try_iter() {
            let id = r.msg.request_id;
            match parse_task(cell, &r.msg) {
                Ok(spec) => {
                    tracing::info!(
                        request_id = id,
                        pieces = spec.pieces.len(),
                        strategy = spec.strategy.name(),
                        "task learned"
                    );
                    if tasks.len() >= MAX_TASKS {
                        if let Some(old) =
                            tasks.iter().min_by_key(|(_, t)| t.learned).map(|(k, _)| *k)
                        {
                            tasks.remove(&old);
                        }
                    }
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
                Err(e) => {
                    let p = Progress::default();
                    comp.lcm.publish(
                        channels::TASK_STATUS,
                        &status(
                            id,
                            tma::TaskStatus::STATE_FAILED,
                            0.0,
                            "global motion planner refused the task",
                            &e.to_string(),
                            &p,
                            "",
                        ),
                    )?;
                    refused.insert(id, e.to_string());
                }
            }
        }
        for r in sequences.try_iter() {
            let seq = r.msg;
            let Some(task) = tasks.get_mut(&seq.request_id) else {
                let why = refused.get(&seq.request_id).map_or_else(
                    || format!("unknown request id {}: no TMA_TASK_REQUEST with it reached the global motion planner", seq.request_id),
                    |e| format!("the task request was refused: {e}"),
                );
                if seq.kind == tma::Sequence::KIND_CANDIDATE {
                    comp.lcm.publish(
                        channels::SEQUENCE_FEEDBACK,
                        &feedback_error(seq.request_id, seq.iteration, &why),
                    )?;
                } else {
                    comp.lcm.publish(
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
                    )?;
                }
                continue;
            };
            if seq.kind == tma::Sequence::KIND_CANDIDATE {
                comp.set_state("verifying");
                candidate(&comp.lcm, cell, task, &seq)?;
            } else {
                comp.set_state("executing");
                let mut b = Bridges {
                    lcm: &mut comp.lcm,
                    arm_status: &arm_status,
                    gripper_status: &gripper_status,
                    stop: &stop,
                };
                final_sequence(&mut b, cell, task, &seq, &config.exec)?;
                tasks.remove(&seq.request_id);
            }
            comp.set_state("ready");
        }
    }
    Ok(())
}

fn candidate(lcm: &Lcm, cell: &Cell, task: &mut Task, seq: &tma::Sequence) -> Result<(), BusError> {
    let began = Instant::now();
    let fb = match sequence_of(cell, &task.spec, seq) {
        Err(e) => feedback_error(seq.request_id, seq.iteration, &e.to_string()),
        Ok(s) => {
            let verdict = verify_sequence(cell, &s, &task.planner);
            let ms = began.elapsed().as_secs_f64() * 1e3;
            task.planning_ms += ms;
            feedback(seq.request_id, seq.iteration, &verdict, ms)
        }
    };
    tracing::info!(request_id = seq.request_id, iteration = seq.iteration, free = fb.collision_free, check_ms = fb.check_ms, error = %fb.error, "candidate verified");
    lcm.publish(channels::SEQUENCE_FEEDBACK, &fb)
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
            lcm.publish(
                channels::TASK_STATUS,
                &status(id, state, progress, msg, err, p, json),
            )
        };
    let failed = tma::TaskStatus::STATE_FAILED;
    let s = match sequence_of(cell, spec, seq) {
        Ok(s) => s,
        Err(e) => return publish(b.lcm, failed, 0.0, "bad sequence", &e.to_string(), &p, ""),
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
    )?;
    let began = Instant::now();
    let planned = plan_sequence(cell, &task.planner, &s, spec.strategy, &spec.options);
    p.planning_ms += began.elapsed().as_secs_f64() * 1e3;
    let planned = match planned {
        Ok(x) => x,
        Err(e) => {
            return publish(
                b.lcm,
                failed,
                0.3,
                &format!("{name} planning failed"),
                &e.to_string(),
                &p,
                "",
            )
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
        b.lcm
            .publish(channels::EXECUTION_PLAN, &execution_plan(id, plan, 0))?;
        (None, None)
    } else {
        let ex = execute(b, id, plan, opts, &p)?;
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
}
