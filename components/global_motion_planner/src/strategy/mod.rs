//! The execution strategies: a sequence's planned rounds in, a timed plan of
//! both arms verified collision-free as a whole out ([`crate::plan::ExecutionPlan`]).
//!
//! [`Strategy`] (here) names them; [`plan_sequence`] is the entry point
//! ([`plan_sequence::plan_sequence`] plans the rounds and runs one,
//! [`plan_sequence::plan_strategy`] runs one on rounds already planned).
//! One file per strategy:
//!
//! * [`sequential`] — one arm all its pieces, then the other;
//! * [`hybrid`] — both to the safe point ([`safe_point`]: the three
//!   searches), then one after the other;
//! * [`parallel`] — master straight, slave beside it, then swap;
//! * [`coordinated`] — the cheapest delay of one arm;
//! * [`asynchronous`] — no rounds: each arm its whole sequence, conflicts
//!   resolved by the smallest delays (a temporal plan graph);
//!
//! and what they share: [`simultaneous`] (the round loop of hybrid and
//! coordinated), [`solo`] (one arm alone while the other keeps out of its
//! way, parking if needed), [`retime`] (cutting trajectories and stopping or
//! starting them at rest).

pub mod asynchronous;
pub mod coordinated;
pub mod hybrid;
pub mod parallel;
pub mod plan_sequence;
pub mod retime;
pub mod safe_point;
pub mod sequential;
pub mod simultaneous;
pub mod solo;

use serde::Serialize;

/// The strategies.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Strategy {
    /// One arm does all its pieces, then the other.
    Sequential,
    /// Rounds together; on a collision, both to the safe point, then one after the other.
    Hybrid,
    /// Rounds together; on a collision, master straight, slave beside it, then swap.
    Parallel,
    /// Rounds together; on a collision, the cheapest delay of one arm.
    Coordinated,
    /// No rounds: each arm its whole sequence back to back, conflicts
    /// resolved by the smallest delays.
    Async,
}

impl Strategy {
    /// Every strategy.
    pub const ALL: [Strategy; 5] = [
        Strategy::Sequential,
        Strategy::Hybrid,
        Strategy::Parallel,
        Strategy::Coordinated,
        Strategy::Async,
    ];

    /// The name used on the command line and in JSON.
    pub fn name(self) -> &'static str {
        match self {
            Strategy::Sequential => "sequential",
            Strategy::Hybrid => "hybrid",
            Strategy::Parallel => "parallel",
            Strategy::Coordinated => "coordinated",
            Strategy::Async => "async",
        }
    }
}

impl std::str::FromStr for Strategy {
    type Err = String;
    fn from_str(s: &str) -> std::result::Result<Self, String> {
        Strategy::ALL
            .into_iter()
            .find(|x| x.name() == s)
            .ok_or_else(|| {
                format!(
                    "unknown strategy `{s}` (expected sequential, hybrid, parallel, coordinated or async)"
                )
            })
    }
}
