//! `tma-global-motion-planner`: the paper's Global Motion Planner (GMP) as a
//! library — collision verification of task sequences under simultaneous
//! execution, and the execution strategies that turn a sequence into a
//! timed, verified plan of both arms — and the process that runs it on LCM.
//!
//! # Layout
//! * [`task`]: the GMP's input, per arm the ordered pieces with their poses.
//! * [`planner`]: where motions come from ([`ArmPlanner`], [`Goal`],
//!   [`motion_for`]; [`SimplePlanner`], [`CachedPlanner`]).
//! * [`plan`]: the rounds as planned ([`plan_rounds`]) and the timed plan a
//!   strategy returns ([`ExecutionPlan`], [`ArmTimeline`]).
//! * [`verify`]: collision verification ([`verify_rounds`] /
//!   [`verify_sequence`] give the first collision, a [`Verdict`];
//!   [`check_sequence`] / [`check_task`] every [`Conflict`] with what makes
//!   it recur, CR-BILP's answer) and the plan's JSON summary ([`PlanSummary`]).
//! * [`strategy`]: [`Strategy`] — [`sequential()`], [`hybrid()`] (safe point
//!   by [`SafePointSearch`]), [`parallel()`], [`coordinated()`], async — run by
//!   [`plan_sequence`] / [`plan_strategy`]: per arm an [`ArmTimeline`] of
//!   segments with start times, gripper events and waits, verified
//!   collision-free as a whole before it is returned.
//! * [`execution`]: a plan on the bridges ([`execution::execute`],
//!   [`execution::dispatch::Dispatch`], [`execution::monitor::Monitor`]).
//! * [`node`]: the process ([`node::run`]): tasks from `TMA_TASK_REQUEST`,
//!   CR-BILP candidates answered on `TMA_SEQUENCE_FEEDBACK`, final sequences
//!   planned, published and executed; the motion planner processes as an
//!   [`ArmPlanner`] ([`BusPlanner`]); whether the bridges take trajectories
//!   now ([`node::readiness::BridgeReadiness`]).
//! * [`scenario::random_sequence`] makes seeded random tasks,
//!   [`colliding::colliding_rounds`] planned ones that collide in rounds;
//!   [`benches`] registers the crate's benchmarks.
//!
//! The crate links no planner: the motion planners are processes (or, in
//! `tma-cli`'s in-process pipeline, an [`ArmPlanner`] the CLI implements),
//! and so is the task planner.
#![warn(missing_docs)]

mod bench;
pub mod colliding;
pub mod error;
pub mod execution;
pub mod node;
pub mod plan;
pub mod planner;
pub mod scenario;
pub mod strategy;
pub mod task;
pub mod verify;

pub use bench::benches;
pub use error::{GmpError, Result};
pub use node::bus_planner::BusPlanner;
pub use plan::motion::{GripperAction, Motion};
pub use plan::rounds::{plan_rounds, PlannedSegment, RoundMotion, RoundPlan};
pub use plan::timeline::{ArmTimeline, GripperEvent, PlanSegment};
pub use plan::{ExecutionPlan, PlanCheck, Resolution};
pub use planner::cache::CachedPlanner;
pub use planner::simple::SimplePlanner;
pub use planner::{motion_for, ArmPlanner, Goal};
pub use strategy::coordinated::{coordinated, CoordinationOptions};
pub use strategy::hybrid::{
    attempt_safe_point, find_safe_point, hybrid, hybrid_with, SafePoint, SafePointAttempt,
    SafePointFinder, SafePointOptions,
};
pub use strategy::parallel::{parallel, ParallelOptions};
pub use strategy::plan_sequence::{plan_sequence, plan_strategy, Planned, StrategyOptions};
pub use strategy::safe_point::SafePointSearch;
pub use strategy::sequential::sequential;
pub use strategy::Strategy;
pub use task::{PieceId, PieceTask, TaskSequence};
pub use verify::conflicts::{
    check_sequence, check_task, check_task_under, Checked, Conflict, PieceState, RoundKey,
};
pub use verify::summary::PlanSummary;
pub use verify::{predict_rounds, verify_rounds, verify_sequence, PredictedCollision, Verdict};
