//! The collision oracle CR-BILP asks about each candidate sequence (the GMP
//! in the running system, synthetic oracles in tests and benchmarks): the
//! [`CollisionOracle`] trait, its [`CollisionVerdict`] and the first
//! [`Collision`] it reports. Below both the planner and CR-BILP, which use it.

use crate::sequence::Sequence;
use serde::Serialize;

/// The first collision found when executing a sequence simultaneously.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Collision {
    /// The round (0-based) in which it happens.
    pub round: usize,
    /// The two arms' names.
    pub arms: (String, String),
    /// Time into the round, seconds.
    pub time_s: f64,
    /// Minimum distance between the arms (≤ 0: penetration), metres.
    pub min_distance_m: f64,
    /// The colliding links, one per arm.
    pub links: (String, String),
}

/// An oracle's answer about one sequence.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub enum CollisionVerdict {
    /// Simultaneous execution is collision-free.
    Free,
    /// The first collision.
    Collision(Collision),
    /// No verdict (e.g. the GMP did not answer in time): CR-BILP stops with
    /// [`PlanError::Oracle`](crate::error::PlanError::Oracle) rather than guess.
    Unavailable {
        /// Why.
        reason: String,
    },
}

/// Checks a sequence for arm–arm collisions under simultaneous execution.
/// In-process tests use synthetic oracles; the task-planner process wraps the
/// GMP's `TMA_SEQUENCE` / `TMA_SEQUENCE_FEEDBACK` exchange in one.
pub trait CollisionOracle {
    /// The verdict on `seq`. Called once per CR-BILP iteration, in order.
    fn check(&mut self, seq: &Sequence) -> CollisionVerdict;
}

impl<F: FnMut(&Sequence) -> CollisionVerdict> CollisionOracle for F {
    fn check(&mut self, seq: &Sequence) -> CollisionVerdict {
        self(seq)
    }
}
