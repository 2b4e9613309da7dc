//! [`PlanSummary`]: the JSON-serialisable summary of a plan that
//! `tma plan --strategy …` prints next to the task planner's sequence.
//!
//! ```json
//! { "strategy": "hybrid", "safe_point": "binary",
//!   "predicted_collisions": [{ "round": 0, "arms": ["left", "right"], "time_s": 4.3,
//!       "min_distance_m": -0.14, "links": ["link4", "link6"],
//!       "resolved": { "how": "safe_point", "at_s": 4.2, "first": "right", "evaluations": 7 } }],
//!   "execution": { "makespan_s": 81.2, "closest_m": 0.021, "guarantee_m": 0.02,
//!       "arms": [{ "arm": "left", "busy_s": 70.1, "wait_s": 11.1,
//!                  "segments": [{ "start_s": 0.0, "end_s": 11.9, "motion": { "kind": "to_pick", "piece": 1 } }, …],
//!                  "gripper": [{ "time_s": 11.9, "action": "close", "piece": 1 }, …] }, …] },
//!   "timings": { "gmp_ms": 3.1, "rounds_ms": 1.2, "strategy_ms": 1.9 } }
//! ```

use crate::plan::motion::Motion;
use crate::plan::timeline::GripperEvent;
use crate::plan::{ExecutionPlan, Resolution};
use crate::strategy::plan_sequence::{Planned, StrategyOptions};
use crate::strategy::safe_point::SafePointSearch;
use crate::strategy::Strategy;
use crate::verify::PredictedCollision;
use serde::Serialize;

/// One predicted collision and how the strategy resolved it (in JSON the
/// collision's fields, then `resolved`).
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct RoundPrediction {
    /// The collision simultaneous execution would have had.
    #[serde(flatten)]
    pub collision: PredictedCollision,
    /// How it was resolved.
    pub resolved: Option<Resolution>,
}

/// One segment, without its trajectory.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct SegmentSummary {
    /// Start, s.
    pub start_s: f64,
    /// End, s.
    pub end_s: f64,
    /// What it does.
    pub motion: Motion,
}

/// One arm's part.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct ArmSummary {
    /// The arm.
    pub arm: String,
    /// Time spent moving, s.
    pub busy_s: f64,
    /// Time spent waiting, s.
    pub wait_s: f64,
    /// The segments.
    pub segments: Vec<SegmentSummary>,
    /// Gripper events.
    pub gripper: Vec<GripperEvent>,
}

/// The timed plan.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct ExecutionSummary {
    /// When the last arm finishes, s.
    pub makespan_s: f64,
    /// Closest approach of the arms over the plan, m.
    pub closest_m: f64,
    /// Clearance guaranteed between the final check's samples, m.
    pub guarantee_m: f64,
    /// Per arm.
    pub arms: Vec<ArmSummary>,
}

/// Where the GMP's time went.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct GmpTimings {
    /// Everything, ms.
    pub gmp_ms: f64,
    /// Asking the planner for the rounds, ms.
    pub rounds_ms: f64,
    /// The strategy with its final check, ms.
    pub strategy_ms: f64,
}

/// What `tma plan --strategy …` adds to the task planner's JSON.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct PlanSummary {
    /// The strategy.
    pub strategy: Strategy,
    /// The safe-point search (hybrid only).
    pub safe_point: Option<SafePointSearch>,
    /// Every round that would collide under simultaneous execution.
    pub predicted_collisions: Vec<RoundPrediction>,
    /// The plan.
    pub execution: ExecutionSummary,
    /// Timings.
    pub timings: GmpTimings,
}

impl PlanSummary {
    /// Summarises `planned`, made with `opts`.
    pub fn new(planned: &Planned, opts: &StrategyOptions) -> Self {
        let p: &ExecutionPlan = &planned.plan;
        let predicted_collisions = p
            .predicted
            .iter()
            .zip(&p.resolutions)
            .filter_map(|(c, res)| {
                c.as_ref().map(|c| RoundPrediction {
                    collision: c.clone(),
                    resolved: res.clone(),
                })
            })
            .collect();
        let arms = p
            .arms
            .iter()
            .map(|a| {
                let segments: Vec<SegmentSummary> = a
                    .segments
                    .iter()
                    .map(|s| SegmentSummary {
                        start_s: s.start_s,
                        end_s: s.end_s(),
                        motion: s.motion.clone(),
                    })
                    .collect();
                let wait_s = segments
                    .iter()
                    .filter(|s| matches!(s.motion, Motion::Wait { .. }))
                    .map(|s| s.end_s - s.start_s)
                    .sum();
                ArmSummary {
                    arm: a.arm.clone(),
                    busy_s: a.end_s() - wait_s,
                    wait_s,
                    segments,
                    gripper: a.gripper.clone(),
                }
            })
            .collect();
        PlanSummary {
            strategy: p.strategy,
            safe_point: (p.strategy == Strategy::Hybrid).then_some(opts.safe_point.search),
            predicted_collisions,
            execution: ExecutionSummary {
                makespan_s: p.makespan_s(),
                closest_m: p.check.closest_m,
                guarantee_m: p.check.guarantee_m,
                arms,
            },
            timings: GmpTimings {
                gmp_ms: planned.rounds_ms + planned.strategy_ms,
                rounds_ms: planned.rounds_ms,
                strategy_ms: planned.strategy_ms,
            },
        }
    }

    /// Pretty JSON.
    pub fn to_json(&self) -> String {
        serde_json::to_string_pretty(self).unwrap_or_else(|e| format!("{{\"error\": \"{e}\"}}"))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::planner::simple::SimplePlanner;
    use crate::scenario::{sequence, Sharing};
    use crate::strategy::plan_sequence::plan_sequence;

    #[test]
    fn the_json_has_what_tma_plan_prints() {
        let cell = match crate::bench::committed_cell() {
            Ok(c) => c,
            Err(e) => panic!("{e}"),
        };
        let planner = SimplePlanner::new(&cell);
        let opts = StrategyOptions::default();
        let colliding = (0..40).find_map(|seed| {
            let seq = sequence(&cell, 4, seed, Sharing::Nearest)?;
            let planned = plan_sequence(&cell, &planner, &seq, Strategy::Hybrid, &opts).ok()?;
            planned
                .plan
                .predicted
                .iter()
                .any(Option::is_some)
                .then_some(planned)
        });
        let Some(planned) = colliding else {
            panic!("no colliding task in 40 seeds")
        };
        let json: serde_json::Value =
            match serde_json::from_str(&PlanSummary::new(&planned, &opts).to_json()) {
                Ok(v) => v,
                Err(e) => panic!("summary is not JSON: {e}"),
            };
        assert_eq!(json["strategy"], "hybrid");
        assert_eq!(json["safe_point"], "binary");
        let first = &json["predicted_collisions"][0];
        assert!(first["time_s"].as_f64().is_some_and(|t| t > 0.0), "{first}");
        assert!(
            first["min_distance_m"]
                .as_f64()
                .is_some_and(|d| d <= cell.margin()),
            "{first}"
        );
        assert!(first["resolved"]["how"].is_string(), "{first}");
        let makespan = json["execution"]["makespan_s"].as_f64().unwrap_or(f64::NAN);
        assert!((makespan - planned.plan.makespan_s()).abs() < 1e-9);
        let arm = &json["execution"]["arms"][0];
        assert!(
            arm["segments"].as_array().is_some_and(|s| !s.is_empty()),
            "{arm}"
        );
        assert_eq!(arm["segments"][0]["start_s"], 0.0);
        assert!(
            arm["gripper"][0]["action"] == "close" && arm["gripper"][0]["piece"].is_u64(),
            "{arm}"
        );
        assert!(json["timings"]["gmp_ms"].as_f64().is_some_and(|t| t > 0.0));
        // Other strategies carry no safe-point search.
        let seq = sequence(&cell, 4, 0, Sharing::Nearest);
        let seq_plan =
            seq.and_then(|s| plan_sequence(&cell, &planner, &s, Strategy::Sequential, &opts).ok());
        let Some(p) = seq_plan else {
            panic!("sequential plan failed")
        };
        assert!(serde_json::to_value(PlanSummary::new(&p, &opts))
            .is_ok_and(|v| v["safe_point"].is_null()));
    }
}
