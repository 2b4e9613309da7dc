//! Shared by the conflict-key tests (`conflicts_same_round.rs` and
//! `conflicts_any_round.rs`): the committed cell, the [`Detouring`] test
//! planner, the tasks both plan, and where a piece is in a sequence.

use std::path::Path;
use std::sync::atomic::{AtomicUsize, Ordering};
use tma_cell::scenario::Scenario;
use tma_cell::table_pieces::Scene;
use tma_cell::trajectory::{JointTrajectory, TrajectorySample};
use tma_cell::trajectory_pair::ArmMotion;
use tma_cell::trajectory_pieces::PieceWindow;
use tma_cell::{Arm, Cell, JointVector};
use tma_global_motion_planner::scenario::{sequence, shared, Sharing};
use tma_global_motion_planner::*;

pub fn cell() -> Cell {
    match Cell::load(concat!(env!("CARGO_MANIFEST_DIR"), "/../../models")) {
        Ok(c) => c,
        Err(e) => panic!("committed cell does not load: {e}"),
    }
}

/// How much more than the cell's piece margin [`Detouring`] keeps from
/// pieces, m: within the context's slack ([`CONTEXT_SLACK_M`](tma_global_motion_planner::verify::conflicts::CONTEXT_SLACK_M)), which is
/// all the scene contract allows a planner, and wide enough that its
/// motions often come that near.
pub const DETOUR_MARGIN_M: f64 = 0.025;

/// The reference planner, and where its motion comes within the piece
/// margin plus [`DETOUR_MARGIN_M`] of a piece of the scene, that motion
/// slowed down by a factor that depends on the scene's pieces (in any
/// order): the scene contract holds, and a detour depends on the exact
/// scene, as an RRT path's does.
pub struct Detouring<'c> {
    /// The cell with the wider piece margin.
    cell: Cell,
    pub inner: SimplePlanner<'c>,
    pub calls: AtomicUsize,
}

impl<'c> Detouring<'c> {
    pub fn new(cell: &'c Cell) -> Self {
        let mut wide = cell.clone();
        wide.config.environment_margin += DETOUR_MARGIN_M;
        Self {
            cell: wide,
            inner: SimplePlanner::new(cell),
            calls: AtomicUsize::new(0),
        }
    }

    /// Whether `t` touches a piece of `scene` (the arm's gripper exempt in
    /// a piece's column, where it grasps).
    pub fn touches(&self, arm: &Arm, t: &JointTrajectory, scene: &Scene) -> bool {
        let carrying = if scene.carrying {
            vec![(0.0, t.end_time())]
        } else {
            Vec::new()
        };
        let m = ArmMotion {
            arm,
            trajectory: t,
            carrying: &carrying,
            piece: self.cell.carried_piece(),
        };
        let windows: Vec<PieceWindow> = scene
            .pieces
            .iter()
            .map(|p| PieceWindow {
                piece: *p,
                from: 0.0,
                to: f64::INFINITY,
                handled_by: Some(arm.index),
            })
            .collect();
        self.cell
            .check_trajectory_pieces(&m, &windows, 1e-4)
            .contact
            .is_some()
    }
}

/// `t` played `k` times slower.
fn slowed(t: &JointTrajectory, k: f64) -> JointTrajectory {
    let samples: Vec<TrajectorySample> = t
        .samples()
        .iter()
        .map(|s| TrajectorySample {
            t: s.t * k,
            q: s.q,
            qd: s.qd.map(|v| v / k),
        })
        .collect();
    match JointTrajectory::new(samples) {
        Ok(t) => t,
        Err(e) => panic!("{e}"),
    }
}

impl ArmPlanner for Detouring<'_> {
    fn plan(
        &self,
        arm: &Arm,
        from: &JointVector,
        goal: &Goal,
        scene: &Scene,
    ) -> Result<JointTrajectory> {
        self.calls.fetch_add(1, Ordering::Relaxed);
        let bare = self.inner.plan(arm, from, goal, scene)?;
        if !self.touches(arm, &bare, scene) {
            return Ok(bare);
        }
        let mut at: Vec<(u64, u64)> = scene
            .pieces
            .iter()
            .map(|p| (p.frame.p.x.to_bits(), p.frame.p.y.to_bits()))
            .collect();
        at.sort_unstable();
        let h = at
            .iter()
            .fold(0u64, |h, (x, y)| (h ^ x).wrapping_mul(0x100_0000_01b3) ^ y);
        Ok(slowed(&bare, 1.2 + (h % 1000) as f64 / 1000.0))
    }
}

/// The tasks: `pieces-8.json` and random 8- and 10-piece tasks, shared out
/// at random (so that rounds collide).
pub fn tasks(cell: &Cell, count: u64) -> Vec<(String, TaskSequence)> {
    let file = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../models/scenarios/pieces-8.json");
    let eight = match Scenario::load(&file) {
        Ok(s) => s,
        Err(e) => panic!("{e}"),
    };
    let mut out = Vec::new();
    for seed in 0..count {
        if let Some(s) = shared(cell, &eight, seed, Sharing::Random) {
            out.push((format!("pieces-8 seed {seed}"), s));
        }
        for n in [8, 10] {
            if let Some(s) = sequence(cell, n, seed, Sharing::Random) {
                out.push((format!("random {n} seed {seed}"), s));
            }
        }
    }
    out
}

/// Where a piece is in a sequence: arm and position.
pub fn position(seq: &TaskSequence, piece: PieceId) -> Option<(usize, usize)> {
    seq.per_arm
        .iter()
        .enumerate()
        .find_map(|(k, own)| own.iter().position(|p| p.id == piece).map(|i| (k, i)))
}
