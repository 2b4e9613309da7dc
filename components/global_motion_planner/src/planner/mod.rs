//! Where the GMP's motions come from: the trait [`ArmPlanner`] (what the GMP
//! needs from a per-arm motion planner), the [`Goal`] of one motion, and
//! [`motion_for`], the one mapping from a goal to the motion a motion
//! planner is asked for ([`tma_wire::motion::Motion`], on the bus a
//! `motion_segment_t`).
//!
//! The GMP plans nothing itself: it asks for one motion at a time (to a
//! piece's pick, to its place, home, or to a joint target such as the
//! parallel strategy's aside pose) and coordinates the answers in time. The
//! trait keeps the GMP independent of how the motion planner works, so the
//! strategies are tested on [`simple::SimplePlanner`] and run on
//! `tma-motion-planner` (over the bus: `crate::node::bus_planner`; in
//! process: the CLI's pipeline).
//!
//! * [`simple`]: [`simple::SimplePlanner`], a reference implementation on
//!   `tma-cell` alone.
//! * [`cache`]: [`cache::CachedPlanner`], every motion planned once per task.

pub mod cache;
pub mod simple;

use crate::error::Result;
use crate::task::PieceTask;
use tma_cell::table_pieces::Scene;
use tma_cell::trajectory::JointTrajectory;
use tma_cell::{Arm, Cell, JointVector};
use tma_wire::motion::Motion;

/// Where a motion should end.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Goal<'a> {
    /// The grasp pose of a piece at its pick pose (gripper open, then closes).
    Pick(&'a PieceTask),
    /// The grasp pose of a piece at its place slot (carrying it, then opens).
    Place(&'a PieceTask),
    /// The arm's home configuration.
    Home,
    /// A joint configuration (the parallel strategy's aside or retreat pose).
    Joints(JointVector),
}

impl Goal<'_> {
    /// A short human name for errors and logs.
    pub fn describe(&self) -> String {
        match self {
            Goal::Pick(p) => format!("the motion to the pick of piece {}", p.id),
            Goal::Place(p) => format!("the motion to the place of piece {}", p.id),
            Goal::Home => "the motion home".into(),
            Goal::Joints(_) => "the motion to a joint target".into(),
        }
    }
}

/// A per-arm motion planner as the GMP uses it.
///
/// **Scene contract.** The same query gives the same trajectory, a motion
/// to a piece's pick or place ends at a configuration that depends on the
/// goal only (not on `from`), and
/// `plan(arm, from, goal, scene)` is exactly `plan(arm, from, goal, bare)`,
/// where `bare` is `scene` without its pieces (the same `carrying`),
/// whenever that trajectory is clear of `scene`'s pieces by the planner's
/// own check, a distance test per piece (so clear of a scene is clear of
/// each of its pieces). Pieces out of the way never change a motion: the
/// conflict keys of [`crate::verify::conflicts`] rely on it.
/// `tma-motion-planner` keeps it (its transfers), and so does
/// [`simple::SimplePlanner`], which ignores pieces.
pub trait ArmPlanner {
    /// A trajectory of `arm` from rest at `from` to rest at `goal`, starting
    /// at t = 0, clear of `scene` (the pieces on the table; whether the arm
    /// carries one). It must start exactly at `from` and end exactly at the goal.
    fn plan(
        &self,
        arm: &Arm,
        from: &JointVector,
        goal: &Goal,
        scene: &Scene,
    ) -> Result<JointTrajectory>;
}

/// The motion planner's motion for `goal`: a piece's pick or place is the
/// top-down grasp pose over its planar pose (the planner may turn it by π).
pub fn motion_for(cell: &Cell, goal: &Goal) -> Motion {
    match goal {
        Goal::Pick(p) => Motion::ToPick(cell.grasp_pose(p.pick.x, p.pick.y, p.pick.yaw)),
        Goal::Place(p) => Motion::ToPlace(cell.grasp_pose(p.place.x, p.place.y, p.place.yaw)),
        Goal::Home => Motion::ToHome,
        Goal::Joints(q) => Motion::ToJoints(*q),
    }
}
