//! The collision oracle CR-BILP asks about each candidate sequence (the GMP
//! in the running system, synthetic oracles in tests and benchmarks): the
//! [`CollisionOracle`] trait, its [`CollisionVerdict`] and the
//! [`Collision`]s it reports, each with the key CR-BILP cuts on
//! ([`RoundMotionKey`], [`PieceCondition`]). Below both the planner and
//! CR-BILP, which use it.

use crate::problem::PieceId;
use crate::sequence::Sequence;
use serde::Serialize;

/// One arm's whole motion in one round: where it comes from, the piece it
/// handles, and whether the round ends with the motion home.
#[derive(Clone, Debug, PartialEq, Eq, Hash, Serialize)]
pub struct RoundMotionKey {
    /// The arm's name.
    pub arm: String,
    /// The piece whose place it comes from; `None`: from home (round 0).
    pub from: Option<PieceId>,
    /// The piece it picks and places; `None`: it stands still at home.
    pub piece: Option<PieceId>,
    /// The round ends with the motion home (the arm's last piece).
    pub home: bool,
}

/// Where a piece not handled in the conflict's round must be for the round
/// motions to be planned the same (pieces on the table shape the paths).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize)]
pub struct PieceCondition {
    /// The piece.
    pub piece: PieceId,
    /// True: placed in an earlier round; false: picked in a later round.
    pub placed: bool,
}

/// A collision found when executing a sequence simultaneously: the first
/// contact of one round, and the key under which it recurs.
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
    /// Every arm's round motion the collision depends on: it recurs in each
    /// sequence with these motions in this round and `context` holding.
    /// Empty: unknown, and CR-BILP excludes only the sequence checked.
    pub motions: Vec<RoundMotionKey>,
    /// The conditions on the other pieces (empty: the motions depend on none).
    pub context: Vec<PieceCondition>,
}

impl Collision {
    /// A collision without a key (CR-BILP then cuts only the sequence).
    pub fn unkeyed(
        round: usize,
        arms: (String, String),
        time_s: f64,
        min_distance_m: f64,
        links: (String, String),
    ) -> Self {
        Self {
            round,
            arms,
            time_s,
            min_distance_m,
            links,
            motions: Vec::new(),
            context: Vec::new(),
        }
    }
}

/// An oracle's answer about one sequence.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub enum CollisionVerdict {
    /// Simultaneous execution is collision-free.
    Free,
    /// Every round's first collision, rounds in order (at least one).
    Collision(Vec<Collision>),
    /// Executable as is, but not at its own arms' pace: the asynchronous
    /// strategy delays an arm for its collisions. CR-BILP with the async
    /// objective keeps the shortest such sequence and stops once no
    /// candidate left can beat it (a candidate's objective is its makespan
    /// with no wait); the collisions are learnt like [`Self::Collision`]'s.
    Delayed {
        /// Every round's first collision, rounds in order (at least one).
        collisions: Vec<Collision>,
        /// The makespan with the delays, s.
        makespan_s: f64,
    },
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
