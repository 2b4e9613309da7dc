//! The motion of each arm in each round, as the motion planner plans it.
//!
//! Round `r` of arm `k` with pieces `i_0, i_1, …` is: from where it is (home
//! for r = 0, else the place of `i_{r−1}`) to the pick of `i_r`, then to the
//! place of `i_r`, and in the arm's last round home too — the same split as
//! `tma-task-planner`'s round times. An arm without an r-th piece stands
//! still (at home) for the round. Both arms' round trajectories start at
//! t = 0: the rounds are executed together, one after the other.

use crate::error::{GmpError, Result};
use crate::plan::motion::{GripperAction, Motion};
use crate::plan::table::TablePlan;
use crate::planner::{ArmPlanner, Goal};
use crate::task::{PieceId, PieceTask, TaskSequence};
use std::sync::Arc;
use tma_cell::table_pieces::Scene;
use tma_cell::trajectory::JointTrajectory;
use tma_cell::trajectory_pair::ArmMotion;
use tma_cell::{Arm, Cell, JointVector};

/// One planned segment: what it does, its trajectory from t = 0, and the
/// pieces on the table it was planned clear of.
#[derive(Clone, Debug)]
pub struct PlannedSegment {
    /// What it does.
    pub motion: Motion,
    /// The trajectory, from t = 0, at rest at both ends.
    pub trajectory: JointTrajectory,
    /// The scene it was planned in ([`TablePlan::scene`]).
    pub scene: Scene,
}

/// One arm's part of one round.
#[derive(Clone, Debug)]
pub struct RoundMotion {
    /// Index of the arm in the cell.
    pub arm: usize,
    /// The piece handled in this round (`None`: the arm stands still).
    pub piece: Option<PieceTask>,
    /// The segments in order.
    pub segments: Vec<PlannedSegment>,
    /// The segments joined, from t = 0.
    pub trajectory: JointTrajectory,
    /// When the piece is held, s (the whole to-place segment).
    pub carrying: Vec<(f64, f64)>,
}

impl RoundMotion {
    /// Joins `segments` (each starting where the previous ended) from t = 0.
    pub fn from_segments(
        arm: usize,
        piece: Option<PieceTask>,
        start: JointVector,
        segments: Vec<PlannedSegment>,
    ) -> Self {
        let mut trajectory = JointTrajectory::hold(start, 0.0);
        let mut carrying = Vec::new();
        for s in &segments {
            let t0 = trajectory.end_time();
            trajectory = trajectory.then(&s.trajectory);
            if matches!(s.motion, Motion::ToPlace { .. }) {
                carrying.push((t0, trajectory.end_time()));
            }
        }
        RoundMotion {
            arm,
            piece,
            segments,
            trajectory,
            carrying,
        }
    }

    /// Standing still at `q` (no piece this round).
    pub fn idle(arm: usize, q: JointVector) -> Self {
        Self::from_segments(arm, None, q, Vec::new())
    }

    /// The gripper events in round time: close at the end of the to-pick, open
    /// at the end of the to-place.
    pub fn events(&self) -> Vec<(f64, GripperAction, PieceId)> {
        let mut out = Vec::new();
        for (s, (_, end)) in self.segments.iter().zip(self.segment_times()) {
            if let Some((action, p)) = s.motion.gripper_at_end() {
                out.push((end, action, p));
            }
        }
        out
    }

    /// Whether the piece is held at round time `t`.
    pub fn is_carrying(&self, t: f64) -> bool {
        self.carrying.iter().any(|(a, b)| (*a..=*b).contains(&t))
    }

    /// Duration, s.
    pub fn duration(&self) -> f64 {
        self.trajectory.duration()
    }

    /// Start and end time of each segment in the joined trajectory.
    pub fn segment_times(&self) -> Vec<(f64, f64)> {
        let mut t = 0.0;
        self.segments
            .iter()
            .map(|s| {
                let d = s.trajectory.duration();
                t += d;
                (t - d, t)
            })
            .collect()
    }

    /// The pair-check view of this motion.
    pub fn view<'a>(&'a self, cell: &'a Cell) -> ArmMotion<'a> {
        ArmMotion {
            arm: &cell.arms[self.arm],
            trajectory: &self.trajectory,
            carrying: &self.carrying,
            piece: cell.carried_piece(),
        }
    }
}

impl RoundMotion {
    /// The goals of this round motion, segment by segment.
    pub fn goals(&self) -> Vec<Goal<'_>> {
        let piece = self.piece.as_ref();
        self.segments
            .iter()
            .filter_map(|s| match (&s.motion, piece) {
                (Motion::ToPick { .. }, Some(p)) => Some(Goal::Pick(p)),
                (Motion::ToPlace { .. }, Some(p)) => Some(Goal::Place(p)),
                (Motion::ToHome, _) => Some(Goal::Home),
                _ => None,
            })
            .collect()
    }

    /// The same round planned again from `from` (where the arm is after a
    /// strategy moved it out of the way); itself when it already starts there.
    pub fn from_here(
        &self,
        cell: &Cell,
        planner: &dyn ArmPlanner,
        from: JointVector,
    ) -> Result<RoundMotion> {
        let gap = from
            .iter()
            .zip(&self.trajectory.start())
            .map(|(a, b)| (a - b).abs())
            .fold(0.0, f64::max);
        if gap <= 1e-9 {
            return Ok(self.clone());
        }
        let arm = &cell.arms[self.arm];
        let mut q = from;
        let mut segments = Vec::with_capacity(self.segments.len());
        for (g, s) in self.goals().iter().zip(&self.segments) {
            let t = planner.plan(arm, &q, g, &s.scene)?;
            q = t.end();
            segments.push(PlannedSegment {
                motion: s.motion.clone(),
                trajectory: t,
                scene: s.scene.clone(),
            });
        }
        Ok(RoundMotion::from_segments(
            self.arm, self.piece, from, segments,
        ))
    }
}

/// Every round's motion of both arms.
#[derive(Clone, Debug)]
pub struct RoundPlan {
    /// Cell indices of the two arms, in sequence order.
    pub arms: [usize; 2],
    /// Where the pieces lie, for motions the strategies add.
    pub table: Arc<TablePlan>,
    /// `rounds[r][j]`: arm `arms[j]` in round r.
    pub rounds: Vec<[RoundMotion; 2]>,
}

/// Checks that `seq` is a two-arm sequence on `cell`.
pub(crate) fn two_arms(cell: &Cell, seq: &TaskSequence) -> Result<[usize; 2]> {
    if seq.per_arm.len() != 2 {
        return Err(GmpError::ArmCount {
            found: seq.per_arm.len(),
        });
    }
    if cell.arms.len() < 2 {
        return Err(GmpError::UnknownArm {
            index: 1,
            arms: cell.arms.len(),
        });
    }
    Ok([0, 1])
}

/// Plans one arm's full list of round motions, each clear of the pieces
/// `table` says lie on the table then.
pub fn plan_arm_rounds(
    arm: &Arm,
    pieces: &[PieceTask],
    rounds: usize,
    planner: &dyn ArmPlanner,
    table: &TablePlan,
) -> Result<Vec<RoundMotion>> {
    let mut q = arm.home;
    let mut out = Vec::with_capacity(rounds);
    for r in 0..rounds {
        let Some(p) = pieces.get(r) else {
            out.push(RoundMotion::idle(arm.index, q));
            continue;
        };
        let start = q;
        let mut segs = Vec::with_capacity(3);
        let plan = |q: &JointVector, goal: Goal, motion: Motion, scene: Scene| {
            planner
                .plan(arm, q, &goal, &scene)
                .map(|trajectory| PlannedSegment {
                    motion,
                    trajectory,
                    scene,
                })
        };
        let to_pick = plan(
            &q,
            Goal::Pick(p),
            Motion::ToPick { piece: p.id },
            table.round_scene(arm.index, r, r, false),
        )?;
        q = to_pick.trajectory.end();
        segs.push(to_pick);
        let to_place = plan(
            &q,
            Goal::Place(p),
            Motion::ToPlace { piece: p.id },
            table.round_scene(arm.index, r, r, true),
        )?;
        q = to_place.trajectory.end();
        segs.push(to_place);
        if r + 1 == pieces.len() {
            let home = plan(
                &q,
                Goal::Home,
                Motion::ToHome,
                table.round_scene(arm.index, r, r + 1, false),
            )?;
            q = home.trajectory.end();
            segs.push(home);
        }
        out.push(RoundMotion::from_segments(arm.index, Some(*p), start, segs));
    }
    Ok(out)
}

/// Plans every round of both arms of `seq` with `planner`.
pub fn plan_rounds(cell: &Cell, seq: &TaskSequence, planner: &dyn ArmPlanner) -> Result<RoundPlan> {
    let arms = two_arms(cell, seq)?;
    let n = seq.rounds();
    let table = TablePlan::new(cell, seq);
    let a = plan_arm_rounds(&cell.arms[arms[0]], &seq.per_arm[0], n, planner, &table)?;
    let b = plan_arm_rounds(&cell.arms[arms[1]], &seq.per_arm[1], n, planner, &table)?;
    Ok(RoundPlan {
        arms,
        table,
        rounds: a.into_iter().zip(b).map(|(x, y)| [x, y]).collect(),
    })
}
