//! What `tma run` sees of one task on the bus: the task planner's and the
//! global motion planner's `TMA_TASK_STATUS`, CR-BILP's candidates and
//! verdicts (`TMA_SEQUENCE` / `TMA_SEQUENCE_FEEDBACK`), and MuJoCo's view in
//! `CELL_STATE` (arm–arm contacts, unplanned contacts with pieces, where the
//! pieces are), judged by [`CellJudge`].
//!
//! [`Watch`] is fed decoded messages and answers with progress lines; it does
//! no I/O, so its rules are unit-tested. [`Watch::report`] turns what it saw
//! into the [`Report`] printed at the end.

use crate::cell_judge::{CellJudge, Target};
use crate::run::report::Report;
use crate::run::task::{ALGORITHMS, OBJECTIVES, SAFE_POINTS, STRATEGIES};
use serde_json::Value;
use std::collections::{BTreeMap, BTreeSet};
use tma_lcmtypes::tma::{CellState, Sequence, SequenceFeedback, TaskRequest, TaskStatus};

/// How a task ended, as far as the bus says.
#[derive(Clone, Debug, PartialEq)]
pub enum Outcome {
    /// `STATE_DONE`.
    Done,
    /// `STATE_FAILED` or `STATE_CANCELLED`, with the error the status gave.
    Failed(String),
}

/// Everything seen about one request.
pub struct Watch {
    request: TaskRequest,
    judge: CellJudge,
    tp_plan: Option<Value>,
    tp_planning_ms: Option<f64>,
    gmp_status: Option<TaskStatus>,
    outcome: Option<Outcome>,
    last_line: String,
    last_key: String,
    executing_since_s: Option<f64>,
    candidates: BTreeSet<i32>,
    verdicts: BTreeMap<i32, SequenceFeedback>,
    final_sequence: Option<Sequence>,
    exec_sim_start: Option<f64>,
    exec_sim_end: Option<f64>,
}

impl Watch {
    /// Watches `request`, whose pieces are `targets`.
    pub fn new(request: TaskRequest, targets: Vec<Target>) -> Self {
        Self {
            request,
            judge: CellJudge::new(targets),
            tp_plan: None,
            tp_planning_ms: None,
            gmp_status: None,
            outcome: None,
            last_line: String::new(),
            last_key: String::new(),
            executing_since_s: None,
            candidates: BTreeSet::new(),
            verdicts: BTreeMap::new(),
            final_sequence: None,
            exec_sim_start: None,
            exec_sim_end: None,
        }
    }

    /// The outcome once a final status arrived.
    pub fn outcome(&self) -> Option<&Outcome> {
        self.outcome.as_ref()
    }

    /// The last progress line from a task status ("" before the first).
    pub fn last_status(&self) -> &str {
        &self.last_line
    }

    /// The latest `CELL_STATE`, if any.
    pub fn cell_state(&self) -> Option<&CellState> {
        self.judge.cell_state()
    }

    /// A task status; `t_s` is the wall time since the request was sent.
    pub fn on_status(&mut self, s: &TaskStatus, t_s: f64) -> Option<String> {
        if s.request_id != self.request.request_id || self.outcome.is_some() {
            return None;
        }
        let json: Option<Value> = serde_json::from_str(&s.result_json).ok();
        let is_tp_plan = json.as_ref().is_some_and(|j| j.get("algorithm").is_some());
        if is_tp_plan {
            self.tp_plan = json;
            self.tp_planning_ms = Some(s.planning_ms);
        } else if self.is_from_gmp(s, json.as_ref()) {
            self.gmp_status = Some(s.clone());
        }
        if s.state == TaskStatus::STATE_EXECUTING && self.executing_since_s.is_none() {
            self.executing_since_s = Some(t_s);
            self.exec_sim_start = self.cell_state().map(|c| c.sim_time_s);
        }
        match s.state {
            TaskStatus::STATE_DONE => {
                self.outcome = Some(Outcome::Done);
                self.exec_sim_end = self.cell_state().map(|c| c.sim_time_s);
            }
            TaskStatus::STATE_FAILED | TaskStatus::STATE_CANCELLED => {
                let why = if s.error.is_empty() {
                    s.message.clone()
                } else {
                    s.error.clone()
                };
                self.outcome = Some(Outcome::Failed(why));
            }
            _ => {}
        }
        let state = state_name(s.state);
        let mut line = if s.message.starts_with(state) {
            s.message.clone()
        } else {
            format!("{state}: {}", s.message)
        };
        if !s.error.is_empty() {
            line += &format!(": {}", s.error);
        }
        // While executing, a line per piece placed rather than per status.
        let key = if s.state == TaskStatus::STATE_EXECUTING {
            format!("executing {}", s.pieces_placed)
        } else {
            line.clone()
        };
        if key == self.last_key {
            return None;
        }
        self.last_key = key;
        self.last_line = line.clone();
        Some(line)
    }

    /// Whether a status is the GMP's: executing or done, its plan summary, or
    /// any after it started executing (both planners send `STATE_FAILED`).
    fn is_from_gmp(&self, s: &TaskStatus, json: Option<&Value>) -> bool {
        matches!(
            s.state,
            TaskStatus::STATE_EXECUTING | TaskStatus::STATE_DONE
        ) || json.is_some_and(|j| j.get("strategy").is_some())
            || self.gmp_status.is_some()
    }

    /// A sequence from the task planner (candidate or final).
    pub fn on_sequence(&mut self, s: &Sequence) -> Option<String> {
        if s.request_id != self.request.request_id {
            return None;
        }
        if s.kind == Sequence::KIND_CANDIDATE {
            if !self.candidates.insert(s.iteration) {
                return None;
            }
            return Some(format!(
                "CR-BILP iteration {}: candidate {} (estimated {:.1} s) sent for verification",
                s.iteration,
                sequence_text(s),
                s.estimated_total_s
            ));
        }
        self.final_sequence = Some(s.clone());
        // With the async objective a colliding answer is the shortest
        // sequence the async strategy runs with delays, where there was one.
        let delayed = self.request.objective == TaskRequest::OBJECTIVE_ASYNC
            && self.verdicts.values().any(|f| f.delayed_makespan_s > 0.0);
        let colliding = match s.kind {
            Sequence::KIND_FINAL_COLLIDING if delayed => {
                " (it collides in rounds: the shortest with async delays)"
            }
            Sequence::KIND_FINAL_COLLIDING => " (limits reached: it collides)",
            _ => "",
        };
        Some(format!(
            "final sequence {}{colliding}: estimated total {:.1} s, makespan {:.1} s",
            sequence_text(s),
            s.estimated_total_s,
            s.makespan_s
        ))
    }

    /// A collision verdict from the global motion planner.
    pub fn on_feedback(&mut self, f: &SequenceFeedback) -> Option<String> {
        if f.request_id != self.request.request_id || self.verdicts.contains_key(&f.iteration) {
            return None;
        }
        self.verdicts.insert(f.iteration, f.clone());
        let verdict = if !f.error.is_empty() {
            format!("not verified: {}", f.error)
        } else if f.collision_free {
            format!("collision-free (min distance {:.3} m)", f.min_distance_m)
        } else {
            let delayed = if f.delayed_makespan_s > 0.0 {
                format!("; async with delays: {:.2} s", f.delayed_makespan_s)
            } else {
                String::new()
            };
            format!(
                "collision in round {} at {:.2} s: {} {} – {} {}{delayed}",
                f.round, f.time_s, f.arm_a, f.link_a, f.arm_b, f.link_b
            )
        };
        Some(format!("CR-BILP iteration {}: {verdict}", f.iteration))
    }

    /// Why the run fails although the GMP may say done: the unplanned
    /// contacts with pieces MuJoCo saw ([`CellJudge::piece_contacts_error`]).
    pub fn piece_contacts_error(&self) -> Option<String> {
        self.judge.piece_contacts_error()
    }

    /// A `CELL_STATE` from the sim bridge: arm–arm or unplanned piece contacts start.
    pub fn on_cell_state(&mut self, c: &CellState) -> Option<String> {
        self.judge.on_cell_state(c)
    }

    /// Checks that the cell's pieces lie at the task's pick poses
    /// ([`CellJudge::check_start`]).
    pub fn check_start(&self, c: &CellState) -> Result<(), String> {
        self.judge.check_start(c)
    }

    /// Which pieces lie at their place pose in `c` ([`CellJudge::placed`]).
    pub fn placed(&self, c: &CellState) -> Vec<(i32, bool)> {
        self.judge.placed(c)
    }

    /// The report of the task so far; `state` and `error` say how it ended.
    pub fn report(&self, state: &str, error: Option<String>, wall_s: f64) -> Report {
        let gmp = self.gmp_status.as_ref();
        let gmp_json: Option<Value> = gmp.and_then(|s| serde_json::from_str(&s.result_json).ok());
        let placed = self.judge.placed_now();
        let tp = self.tp_plan.as_ref();
        let verdict_count = |free: bool| {
            self.verdicts
                .values()
                .filter(|f| f.error.is_empty() && f.collision_free == free)
                .count()
        };
        Report {
            request_id: self.request.request_id,
            state: state.to_string(),
            error,
            algorithm: tp
                .and_then(|j| j["algorithm"].as_str().map(str::to_string))
                .unwrap_or_else(|| ALGORITHMS.name(self.request.algorithm)),
            strategy: gmp_json
                .as_ref()
                .and_then(|j| j["strategy"].as_str().map(str::to_string))
                .unwrap_or_else(|| STRATEGIES.name(self.request.strategy)),
            safe_point: SAFE_POINTS.name(self.request.safe_point),
            objective: OBJECTIVES.name(self.request.objective),
            sequence: self.final_sequence.as_ref().map(sequence_json),
            sequence_collides: self
                .final_sequence
                .as_ref()
                .map(|s| s.kind == Sequence::KIND_FINAL_COLLIDING),
            predicted_collisions: gmp_json
                .as_ref()
                .and_then(|j| j.get("predicted_collisions").cloned()),
            makespan_s: gmp_json.as_ref().and_then(makespan_of),
            planning_ms: self.executing_since_s.map(|t| 1e3 * t),
            tp_planning_ms: self.tp_planning_ms,
            gmp_planning_ms: gmp.map(|s| s.planning_ms),
            executed_s: gmp.map(|s| s.executed_s),
            executed_sim_s: self
                .exec_sim_start
                .zip(self.exec_sim_end)
                .map(|(a, b)| b - a),
            arm_arm_contacts: self.judge.contacts().len(),
            unplanned_piece_contacts: self.judge.piece_contacts().len(),
            // Arm–arm episodes, then the unplanned piece contacts (each names its kind).
            contacts: self.judge.all_contacts(),
            pieces_placed: placed
                .as_ref()
                .map_or(0, |v| v.iter().filter(|(_, ok)| *ok).count()),
            pieces_total: self.judge.targets().len(),
            pieces_not_placed: placed
                .map(|v| v.iter().filter(|(_, ok)| !ok).map(|(id, _)| *id).collect())
                .unwrap_or_else(|| self.judge.targets().iter().map(|t| t.id).collect()),
            placed_seen_by: if self.cell_state().is_some() {
                "mujoco"
            } else {
                "none"
            }
            .to_string(),
            gmp_pieces_placed: gmp.map(|s| s.pieces_placed),
            iterations: self.final_sequence.as_ref().map(|s| s.iteration),
            candidates: self.candidates.len(),
            colliding_candidates: verdict_count(false),
            collision_free_candidates: verdict_count(true),
            wall_s,
        }
    }
}

/// The planned execution makespan in the GMP's result (`execution.makespan_s`, else `makespan_s`).
fn makespan_of(j: &Value) -> Option<f64> {
    j.pointer("/execution/makespan_s")
        .or_else(|| j.get("makespan_s"))
        .and_then(Value::as_f64)
}

fn state_name(state: i8) -> &'static str {
    match state {
        TaskStatus::STATE_RECEIVED => "received",
        TaskStatus::STATE_SEQUENCING => "sequencing",
        TaskStatus::STATE_VERIFYING => "verifying",
        TaskStatus::STATE_PLANNING => "planning",
        TaskStatus::STATE_EXECUTING => "executing",
        TaskStatus::STATE_DONE => "done",
        TaskStatus::STATE_FAILED => "failed",
        TaskStatus::STATE_CANCELLED => "cancelled",
        _ => "unknown state",
    }
}

/// `{"left": [ids…], "right": […]}` of a sequence message.
pub fn sequence_json(s: &Sequence) -> Value {
    Value::Object(
        s.arms
            .iter()
            .map(|a| (a.arm.clone(), Value::from(a.piece_ids.clone())))
            .collect(),
    )
}

fn sequence_text(s: &Sequence) -> String {
    let arms: Vec<String> = s
        .arms
        .iter()
        .map(|a| format!("{} {:?}", a.arm, a.piece_ids))
        .collect();
    arms.join(", ")
}

#[cfg(test)]
#[path = "watch_tests.rs"]
mod tests;
