//! Collision verification of a sequence under simultaneous execution — what
//! CR-BILP asks the GMP, and the first step of every simultaneous strategy.
//!
//! For each round both arms' planned round motions ([`crate::plan::rounds`]) start
//! together at t = 0 and are checked with the cell's conservative trajectory
//! pair check ([`tma_cell::Cell::check_trajectory_pair`]: links, grippers and
//! carried pieces, the cell's safety margin, no collision missed between
//! samples). The first collision is reported with its round, time, links and
//! the minimum distance over the contact: after the first time the clearance
//! falls to the margin, the contact is followed at [`DEPTH_STEP_S`] until the
//! clearance is back above the margin (so the reported minimum is sampled, at
//! most [`DEPTH_MAX_SAMPLES`] samples).
//!
//! Entry points: [`verify_rounds`] (first collision), [`predict_rounds`]
//! (every round), [`verify_sequence`] (plans the rounds first). The record
//! of a collision is [`PredictedCollision`], in process and in every report;
//! on the bus it becomes `sequence_feedback_t` (`crate::node::messages`).
//!
//! [`conflicts`]: what CR-BILP asks — every colliding round as a
//! [`conflicts::Conflict`], with the round motions and the pieces it
//! depends on, so the task planner can cut every sequence in which it recurs
//! ([`conflicts::check_sequence`], [`conflicts::check_task`]).
//!
//! [`summary`]: [`summary::PlanSummary`], the JSON of a verified plan with
//! its predicted collisions and how each was resolved.

pub mod conflicts;
pub mod pieces;
pub mod summary;

use crate::error::Result;
use crate::plan::rounds::{plan_rounds, RoundMotion, RoundPlan};
use crate::planner::ArmPlanner;
use crate::task::TaskSequence;
use serde::Serialize;
use tma_cell::trajectory_pair::{ArmMotion, PairEvent, PairReport};
use tma_cell::Cell;

/// Sampling step used to follow a contact to its deepest point, s.
pub const DEPTH_STEP_S: f64 = 0.02;

/// Most samples spent following one contact (then the deepest so far is reported).
pub const DEPTH_MAX_SAMPLES: usize = 500;

/// A collision predicted for simultaneous execution.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct PredictedCollision {
    /// The round (0-based).
    pub round: usize,
    /// The two arms' names.
    pub arms: (String, String),
    /// Time into the round of the first contact (clearance ≤ margin), s.
    pub time_s: f64,
    /// Smallest distance over the contact (≤ margin; negative: the capsules
    /// overlap), m. On the bus it is clamped at 0 (`crate::node::messages`).
    pub min_distance_m: f64,
    /// The nearest links at the deepest point, one per arm (URDF names, or
    /// `carried_piece`).
    pub links: (String, String),
}

/// The answer about one sequence.
#[derive(Clone, Debug, PartialEq, Serialize)]
#[serde(tag = "verdict", rename_all = "snake_case")]
pub enum Verdict {
    /// Simultaneous execution is collision-free.
    Free {
        /// Closest approach over every round, m.
        closest_m: f64,
    },
    /// The first collision.
    Collision(PredictedCollision),
}

impl Verdict {
    /// Whether the sequence is collision-free.
    pub fn is_free(&self) -> bool {
        matches!(self, Verdict::Free { .. })
    }
}

/// The cell's pair check, stopping at the first collision.
pub fn check_pair(cell: &Cell, a: &ArmMotion, b: &ArmMotion) -> PairReport {
    cell.check_trajectory_pair(a, b, &cell.pair_check_options())
}

/// Follows a contact from `first` to its deepest point.
pub fn deepest(cell: &Cell, a: &ArmMotion, b: &ArmMotion, first: &PairEvent) -> PairEvent {
    let end = a.trajectory.end_time().max(b.trajectory.end_time());
    let piece = cell.carried_piece();
    let held = |m: &ArmMotion, t: f64| {
        m.carrying
            .iter()
            .any(|(x, y)| (*x..=*y).contains(&t))
            .then_some(piece)
    };
    let mut best = first.clone();
    let mut t = first.time;
    for _ in 0..DEPTH_MAX_SAMPLES {
        if t >= end {
            break;
        }
        t = (t + DEPTH_STEP_S).min(end);
        let (pa, pb) = (held(a, t), held(b, t));
        let c = cell.arm_arm_distance(
            a.arm,
            &a.trajectory.position(t),
            pa.as_ref(),
            b.arm,
            &b.trajectory.position(t),
            pb.as_ref(),
        );
        if c.distance < best.distance {
            best = PairEvent {
                time: t,
                distance: c.distance,
                link_a: c.link_a,
                link_b: c.link_b,
                ..best
            };
        }
        if c.distance > cell.margin() {
            break;
        }
    }
    best
}

/// The first collision of one round, if any.
pub fn check_round(
    cell: &Cell,
    round: usize,
    pair: &[RoundMotion; 2],
) -> (PairReport, Option<PredictedCollision>) {
    let (a, b) = (pair[0].view(cell), pair[1].view(cell));
    let report = check_pair(cell, &a, &b);
    let hit = report.collision.as_ref().map(|first| {
        let deep = deepest(cell, &a, &b, first);
        PredictedCollision {
            round,
            arms: (first.arm_a.clone(), first.arm_b.clone()),
            time_s: first.time,
            min_distance_m: deep.distance,
            links: (deep.link_a, deep.link_b),
        }
    });
    (report, hit)
}

/// Every round's first collision (`None`: the round is clear).
pub fn predict_rounds(cell: &Cell, plan: &RoundPlan) -> Vec<Option<PredictedCollision>> {
    plan.rounds
        .iter()
        .enumerate()
        .map(|(r, pair)| check_round(cell, r, pair).1)
        .collect()
}

/// The first collision of the sequence, rounds in order; stops at it.
pub fn verify_rounds(cell: &Cell, plan: &RoundPlan) -> Verdict {
    let mut closest = f64::INFINITY;
    for (r, pair) in plan.rounds.iter().enumerate() {
        let (report, hit) = check_round(cell, r, pair);
        if let Some(c) = hit {
            return Verdict::Collision(c);
        }
        closest = closest.min(report.closest.distance);
    }
    Verdict::Free { closest_m: closest }
}

/// Plans the rounds of `seq` with `planner`, then [`verify_rounds`].
pub fn verify_sequence(
    cell: &Cell,
    seq: &TaskSequence,
    planner: &dyn ArmPlanner,
) -> Result<Verdict> {
    Ok(verify_rounds(cell, &plan_rounds(cell, seq, planner)?))
}
