//! `tma-global-motion-planner`: the paper's Global Motion Planner (GMP) as a
//! library — collision verification of task sequences under simultaneous
//! execution, and the execution strategies that turn a sequence into a
//! timed, verified plan of both arms.
//!
//! # Entry points
//! * [`plan_rounds`] asks an [`ArmPlanner`] (the motion planners;
//!   [`SimplePlanner`] is a reference on `tma-cell` alone) for every round's
//!   motion; [`verify_rounds`] / [`verify_sequence`] give CR-BILP's [`Verdict`].
//! * [`plan_sequence`] / [`execute`] run a [`Strategy`] —
//!   [`sequential()`], [`hybrid()`] (safe point by [`SafePointSearch`]),
//!   [`parallel()`], [`coordinated()`] — and return an [`ExecutionPlan`]:
//!   per arm an [`ArmTimeline`] of segments with start times, gripper events
//!   and waits, verified collision-free as a whole before it is returned.
//! * [`PlanSummary`] is the JSON `tma plan --strategy …` prints.
//! * [`scenario::random_sequence`] makes seeded random tasks; [`benches`]
//!   registers the crate's benchmarks.
//!
//! # The process (`tma-global-motion-planner`)
//! * [`node::run`]: tasks from `TMA_TASK_REQUEST` ([`tasks`]), CR-BILP
//!   candidates answered on `TMA_SEQUENCE_FEEDBACK` ([`messages`]), final
//!   sequences planned, published and executed ([`execution`]).
//! * [`BusPlanner`]: the motion planner processes as an [`ArmPlanner`]
//!   (`TMA_PLAN_REQUEST_<ARM>` → `TMA_PLAN_<ARM>`), behind a [`CachedPlanner`].
//! * [`readiness::BridgeReadiness`]: whether the bridges take trajectories
//!   now (latest `ARM_STATUS_<ARM>`, heartbeats); a task that would move a
//!   bridge that does not is refused at once with its reason.
//! * [`dispatch::Dispatch`]: one trajectory per arm for its whole timeline,
//!   same start on the bridge clock, gripper commands inside the dwells;
//!   [`monitor::Monitor`]: silent bridge, refusal, tracking error, gripper fault.
#![warn(missing_docs)]

mod bench;
pub mod bus_planner;
pub mod cache;
pub mod coordinated;
pub mod dispatch;
pub mod error;
pub mod execution;
pub mod hybrid;
pub mod messages;
pub mod monitor;
pub mod mp_planner;
pub mod node;
#[cfg(feature = "task-planner")]
pub mod oracle;
pub mod parallel;
pub mod plan;
pub mod planner;
pub mod readiness;
pub mod retime;
pub mod rounds;
pub mod safe_point;
pub mod scenario;
pub mod sequential;
pub mod simultaneous;
pub mod solo;
pub mod strategy;
pub mod summary;
pub mod task;
pub mod tasks;
pub mod verify;

pub use bench::benches;
pub use bus_planner::BusPlanner;
pub use cache::CachedPlanner;
pub use coordinated::{coordinated, CoordinationOptions};
pub use error::{GmpError, Result};
pub use hybrid::{find_safe_point, hybrid, SafePoint, SafePointOptions};
pub use mp_planner::{motion_for, MpPlanner};
#[cfg(feature = "task-planner")]
pub use oracle::SequenceOracle;
pub use parallel::{parallel, ParallelOptions};
pub use plan::{
    ArmTimeline, ExecutionPlan, GripperAction, GripperEvent, PlanCheck, PlanSegment, Resolution,
    Strategy,
};
pub use planner::{ArmPlanner, Goal, SimplePlanner};
pub use rounds::{plan_rounds, Motion, PlannedSegment, RoundMotion, RoundPlan};
pub use safe_point::SafePointSearch;
pub use sequential::sequential;
pub use strategy::{execute, plan_sequence, Planned, StrategyOptions};
pub use summary::PlanSummary;
pub use task::{PieceId, PieceTask, TaskSequence};
pub use verify::{predict_rounds, verify_rounds, verify_sequence, PredictedCollision, Verdict};
