//! The Task Planner (TP): which arm handles each piece, and in which order.
//!
//! Input is a [`Problem`]: K ≥ 2 arms, p pieces, per arm the arc costs of its
//! routing graph (time, and distance for BILP) and its reachability. Entry
//! points:
//! * [`bilp`] — distance objective, no reachability; the result is flagged
//!   `valid = false` when an arm got a piece it cannot reach.
//! * [`rbilp`] — time objective with reachability (HiGHS MILP).
//! * [`crbilp()`] — R-BILP in a loop with a [`CollisionOracle`]: a conflict
//!   cut per reported collision (every sequence with the same round motions),
//!   stop at the first collision-free sequence or the proof that none exists.
//! * [`baseline`] — BSEQ, WSEQ, RSEQ by enumerating every feasible sequence
//!   ([`enumerate`] has the count and N random draws).
//! * [`plan`] — dispatch on an [`Algorithm`]: what the TP process and
//!   `tma plan` call.
//!
//! Every entry point takes [`Options`]: the [`Objective`] (the paper's total
//! time, or the round-synchronised makespan), the [`BalanceRule`], HiGHS
//! settings and CR-BILP limits. Results are a [`Plan`] holding a
//! [`Sequence`] (per-arm orders, rounds, move times, totals); both serialise
//! to JSON. [`synthetic`] generates seeded tasks; [`benches`] registers the
//! crate's benchmarks.
#![warn(missing_docs)]

mod bench;
mod conflict;
pub mod crbilp;
mod dispatch;
pub mod enumerate;
mod error;
mod incumbent;
mod makespan;
pub mod matrices;
mod milp;
pub mod node;
mod oracle;
mod planner;
mod problem;
mod routing;
mod separation;
mod sequence;
pub mod service;
pub mod space;
pub mod synthetic;
mod validate;

#[cfg(test)]
mod conflict_proptests;
#[cfg(test)]
mod proptests;
#[cfg(test)]
mod test_problems;

pub use bench::benches;
pub use crbilp::crbilp;
pub use dispatch::plan;
pub use error::{PlanError, UnreachableSide};
pub use milp::{Formulation, SolverOptions, Subtours};
pub use oracle::{Collision, CollisionOracle, CollisionVerdict, PieceCondition, RoundMotionKey};
pub use planner::{baseline, bilp, rbilp, Algorithm, Baseline, CrLimits, Options, Plan, Timings};
pub use problem::{Arc, ArmInput, CostTable, Metric, Node, Objective, PieceId, Problem, Reach};
pub use sequence::{ArmPlan, Move, Round, RoundTask, Sequence};
pub use space::{BalanceRule, Space};
