//! [`Report`]: what `tma plan --json` prints, one JSON object.
//!
//! Pieces are named by their scenario ids (`"red"`) in `sequence`, `rounds`
//! and `unreachable`; the GMP's `execution` names them by number (`pieces`
//! maps numbers to ids).

use serde::Serialize;
use tma_global_motion_planner::verify::summary::{ExecutionSummary, RoundPrediction};
use tma_global_motion_planner::{
    PieceTask, PlanSummary, Planned, SafePointSearch, Strategy, StrategyOptions,
};
use tma_task_planner::{Algorithm, Collision, Objective, Plan};

/// A piece: scenario id and the number the planners use.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct PieceRef {
    /// The scenario's id.
    pub id: String,
    /// The planners' number (scenario order, from 1).
    pub number: u32,
}

/// One arm's ordered pieces.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct ArmSequence {
    /// The arm.
    pub arm: String,
    /// Piece ids, in order.
    pub pieces: Vec<String>,
    /// Estimated time of the arm's route, s.
    pub time_s: f64,
}

/// One arm's piece in a round.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct RoundEntry {
    /// The arm.
    pub arm: String,
    /// The piece id.
    pub piece: String,
    /// The arm's estimated time in the round, s.
    pub time_s: f64,
}

/// One round (process): the r-th piece of every arm, executed together.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct RoundReport {
    /// Per arm.
    pub tasks: Vec<RoundEntry>,
    /// The longest arm's time, s.
    pub time_s: f64,
}

/// Wall times, ms.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct ReportTimings {
    /// Both motion planners' estimates.
    pub estimate_ms: f64,
    /// The task planner's MILP(s) or enumeration.
    pub sequence_ms: f64,
    /// The GMP's collision verification of sequences.
    pub collision_check_ms: f64,
    /// The GMP's strategy (rounds and plan); `null` without a strategy.
    pub gmp_ms: Option<f64>,
}

/// The pipeline's result.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Report {
    /// The algorithm.
    pub algorithm: Algorithm,
    /// Its objective.
    pub objective: Objective,
    /// The pieces.
    pub pieces: Vec<PieceRef>,
    /// Per arm, the ordered piece ids.
    pub sequence: Vec<ArmSequence>,
    /// The rounds.
    pub rounds: Vec<RoundReport>,
    /// Σ of every move's estimated time, s.
    pub estimated_total_s: f64,
    /// Σ over rounds of the longest arm's time, s.
    pub makespan_s: f64,
    /// Sequences solved (CR-BILP: and checked).
    pub iterations: usize,
    /// Whether simultaneous execution is collision-free; `null` when not checked.
    pub collision_free: Option<bool>,
    /// False when an arm got a piece it cannot reach (BILP only).
    pub valid: bool,
    /// (arm, piece id) pairs that make the sequence invalid.
    pub unreachable: Vec<(String, String)>,
    /// The collisions of the sequences checked (CR-BILP: every conflict of
    /// every candidate; its keys name pieces by the planners' numbers, as
    /// `pieces` maps them).
    pub collisions: Vec<Collision>,
    /// CR-BILP: conflict cuts added.
    pub conflict_cuts: usize,
    /// CR-BILP: the cuts proved that no collision-free sequence exists.
    pub exhausted: bool,
    /// CR-BILP: each iteration's sequence time, ms.
    pub iteration_ms: Vec<f64>,
    /// Feasible sequences (enumerated baselines only).
    pub feasible_sequences: Option<u64>,
    /// Wall times.
    pub timings: ReportTimings,
    /// The strategy, when asked.
    pub strategy: Option<Strategy>,
    /// The hybrid strategy's safe-point search.
    pub safe_point: Option<SafePointSearch>,
    /// Rounds that would collide under simultaneous execution, and how resolved.
    pub predicted_collisions: Option<Vec<RoundPrediction>>,
    /// The verified timed plan.
    pub execution: Option<ExecutionSummary>,
    /// Why the strategy could not plan (the command then exits non-zero).
    pub error: Option<String>,
}

/// The report of the task planner's `plan` on the task of `pieces` (named
/// by `name`, piece number → scenario id), whose estimates took
/// `estimate_ms`; without execution.
pub fn report<'a>(
    plan: &Plan,
    pieces: &[PieceTask],
    name: impl Fn(u32) -> &'a str,
    estimate_ms: f64,
) -> Report {
    let name = |id: u32| name(id).to_string();
    let seq = &plan.sequence;
    Report {
        algorithm: plan.algorithm,
        objective: plan.objective,
        pieces: pieces
            .iter()
            .map(|p| PieceRef {
                id: name(p.id),
                number: p.id,
            })
            .collect(),
        sequence: seq
            .arms
            .iter()
            .map(|a| ArmSequence {
                arm: a.arm.clone(),
                pieces: a.pieces.iter().map(|&id| name(id)).collect(),
                time_s: a.time_s,
            })
            .collect(),
        rounds: seq
            .rounds
            .iter()
            .map(|r| RoundReport {
                tasks: r
                    .tasks
                    .iter()
                    .map(|t| RoundEntry {
                        arm: t.arm.clone(),
                        piece: name(t.piece),
                        time_s: t.time_s,
                    })
                    .collect(),
                time_s: r.time_s,
            })
            .collect(),
        estimated_total_s: seq.estimated_total_s,
        makespan_s: seq.makespan_s,
        iterations: plan.iterations,
        collision_free: plan.collision_free,
        valid: plan.valid,
        unreachable: seq
            .unreachable
            .iter()
            .map(|(arm, id)| (arm.clone(), name(*id)))
            .collect(),
        collisions: plan.collisions.clone(),
        conflict_cuts: plan.conflict_cuts,
        exhausted: plan.exhausted,
        iteration_ms: plan.iteration_ms.clone(),
        feasible_sequences: plan.feasible_sequences,
        timings: ReportTimings {
            estimate_ms,
            sequence_ms: plan.timings.sequence_ms,
            collision_check_ms: plan.timings.collision_check_ms,
            gmp_ms: None,
        },
        strategy: None,
        safe_point: None,
        predicted_collisions: None,
        execution: None,
        error: None,
    }
}

/// Adds the strategy's plan to `report`.
pub fn add_execution(report: &mut Report, planned: &Planned, opts: &StrategyOptions) {
    let s = PlanSummary::new(planned, opts);
    report.strategy = Some(s.strategy);
    report.safe_point = s.safe_point;
    report.predicted_collisions = Some(s.predicted_collisions);
    report.execution = Some(s.execution);
    report.timings.gmp_ms = Some(s.timings.gmp_ms);
}

/// A few lines for people: the sequence, its times and the execution.
pub fn human(r: &Report) -> String {
    let mut out = format!(
        "{} ({} objective): estimated total {:.2} s, makespan {:.2} s, {} iteration(s){}\n",
        serde_name(&r.algorithm),
        serde_name(&r.objective),
        r.estimated_total_s,
        r.makespan_s,
        r.iterations,
        if r.valid { "" } else { ", INVALID" }
    );
    for a in &r.sequence {
        out += &format!(
            "  {:<6} {:<32} {:.2} s\n",
            a.arm,
            a.pieces.join(" → "),
            a.time_s
        );
    }
    for (arm, piece) in &r.unreachable {
        out += &format!("  {arm} cannot reach `{piece}`\n");
    }
    if r.conflict_cuts > 0 || r.exhausted {
        out += &format!(
            "  {} conflict(s) cut{}\n",
            r.conflict_cuts,
            if r.exhausted {
                ": no collision-free sequence exists in this space; the first sequence is kept"
            } else {
                ""
            }
        );
    }
    out += &match r.collision_free {
        Some(true) => "  simultaneous execution: collision-free\n".to_string(),
        Some(false) => "  simultaneous execution: collides\n".to_string(),
        None => String::new(),
    };
    if let (Some(s), Some(e)) = (r.strategy, &r.execution) {
        let predicted = r.predicted_collisions.as_ref().map_or(0, Vec::len);
        out += &format!(
            "  {} execution: {:.2} s, {} predicted collision(s) resolved, closest approach {:.3} m\n",
            s.name(),
            e.makespan_s,
            predicted,
            e.closest_m
        );
        for p in r.predicted_collisions.iter().flatten() {
            let c = &p.collision;
            out += &format!(
                "    at {:.2} s, {} {} – {} {}: {}\n",
                c.time_s,
                c.arms.0,
                c.links.0,
                c.arms.1,
                c.links.1,
                p.resolved
                    .as_ref()
                    .map_or_else(|| "unresolved".to_string(), ToString::to_string)
            );
        }
    }
    out += &format!(
        "  timings: estimates {:.1} ms, sequence {:.2} ms, collision check {:.1} ms{}\n",
        r.timings.estimate_ms,
        r.timings.sequence_ms,
        r.timings.collision_check_ms,
        r.timings
            .gmp_ms
            .map_or(String::new(), |g| format!(", GMP {g:.1} ms"))
    );
    out
}

/// The JSON name of a unit enum value (`"r-bilp"`, `"total"`).
pub fn serde_name<T: Serialize>(v: &T) -> String {
    serde_json::to_value(v)
        .ok()
        .and_then(|v| v.as_str().map(str::to_string))
        .unwrap_or_default()
}
