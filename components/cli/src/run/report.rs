//! The end of `tma run`: a short human summary and one JSON line.

use crate::cell_judge::ContactEpisode;
use serde::Serialize;
use serde_json::Value;

/// Everything `tma run` reports about one task; serialised as its last line.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Report {
    /// The request's id.
    pub request_id: i64,
    /// `done`, `failed`, `timeout`, `not_ready`, `process_died`, `interrupted`.
    pub state: String,
    /// Why it did not finish; absent when done.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub error: Option<String>,
    /// Task-planning algorithm (the task planner's name for it).
    pub algorithm: String,
    /// Execution strategy.
    pub strategy: String,
    /// Safe-point search of the hybrid strategy.
    pub safe_point: String,
    /// Objective asked for.
    pub objective: String,
    /// The final sequence, piece ids per arm in order (`null` if none came).
    pub sequence: Option<Value>,
    /// True when the task planner gave up and sent a sequence that collides.
    pub sequence_collides: Option<bool>,
    /// The GMP's predicted collisions of the executed plan, as it reports them.
    pub predicted_collisions: Option<Value>,
    /// The GMP's planned execution makespan, s.
    pub makespan_s: Option<f64>,
    /// Wall time from sending the request to the first `STATE_EXECUTING`, ms.
    pub planning_ms: Option<f64>,
    /// Planning time the task planner reported, ms.
    pub tp_planning_ms: Option<f64>,
    /// Planning time the GMP reported, ms.
    pub gmp_planning_ms: Option<f64>,
    /// Executed (simulated) time the GMP reported, s.
    pub executed_s: Option<f64>,
    /// Simulated time from `STATE_EXECUTING` to `STATE_DONE` in `CELL_STATE`, s.
    pub executed_sim_s: Option<f64>,
    /// Arm–arm contacts MuJoCo saw.
    pub arm_arm_contacts: usize,
    /// Unplanned contacts with pieces MuJoCo saw (`arm_piece`, `piece_piece`).
    pub unplanned_piece_contacts: usize,
    /// The contacts.
    pub contacts: Vec<ContactEpisode>,
    /// Pieces at their place pose in the last `CELL_STATE`.
    pub pieces_placed: usize,
    /// Pieces of the task.
    pub pieces_total: usize,
    /// Ids of the pieces not at their place pose.
    pub pieces_not_placed: Vec<i32>,
    /// Who judged placement: `mujoco` (`CELL_STATE`), or `none` (no sim bridge).
    pub placed_seen_by: String,
    /// Pieces the GMP reported placed.
    pub gmp_pieces_placed: Option<i32>,
    /// The task planner's iterations (the final sequence's `iteration`).
    pub iterations: Option<i32>,
    /// CR-BILP candidates seen on `TMA_SEQUENCE`.
    pub candidates: usize,
    /// Candidates the GMP found colliding (`TMA_SEQUENCE_FEEDBACK`).
    pub colliding_candidates: usize,
    /// Candidates the GMP found collision-free.
    pub collision_free_candidates: usize,
    /// Wall time of the whole run, s.
    pub wall_s: f64,
}

impl Report {
    /// The JSON line.
    pub fn json(&self) -> String {
        serde_json::to_string(self).unwrap_or_else(|e| format!("{{\"error\":\"report: {e}\"}}"))
    }

    /// A few lines for people.
    pub fn human(&self) -> String {
        let opt = |v: Option<f64>, unit: &str, digits: usize| {
            v.map_or_else(|| "?".to_string(), |x| format!("{x:.digits$} {unit}"))
        };
        let mut s = format!(
            "task {}: {} — {} + {}: {}/{} pieces placed ({}), {} arm–arm contact(s), {} unplanned piece contact(s)\n",
            self.request_id,
            self.state,
            self.algorithm,
            self.strategy,
            self.pieces_placed,
            self.pieces_total,
            self.placed_seen_by,
            self.arm_arm_contacts,
            self.unplanned_piece_contacts
        );
        if let Some(e) = &self.error {
            s += &format!("  error: {e}\n");
        }
        let seq = self
            .sequence
            .as_ref()
            .map_or_else(|| "none".to_string(), Value::to_string);
        s += &format!(
            "  sequence {seq} after {} iteration(s); {} CR-BILP candidate(s), {} colliding\n",
            self.iterations
                .map_or_else(|| "?".into(), |i| i.to_string()),
            self.candidates,
            self.colliding_candidates
        );
        let predicted = match &self.predicted_collisions {
            Some(Value::Array(a)) => a.len().to_string(),
            Some(v) => v.to_string(),
            None => "?".into(),
        };
        s += &format!(
            "  {predicted} predicted collision(s) resolved; planned makespan {}\n",
            opt(self.makespan_s, "s", 1)
        );
        s += &format!(
            "  planning {}, executed {} simulated; wall {:.1} s\n",
            opt(self.planning_ms, "ms", 0),
            opt(self.executed_s, "s", 1),
            self.wall_s
        );
        s
    }
}
