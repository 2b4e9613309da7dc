//! The model follows the task: with a cell ([`SimBridge::follow_tasks`]),
//! the bridge listens to `TMA_TASK_REQUEST` and, when a task's pieces differ
//! from its model ([`super::super::task::mismatch`]: other names, or not at
//! the task's picks), builds the model of that task from the cell file
//! ([`setup::build_in`]: the task's pieces at their picks, the arms where
//! they stand, the bridge clock going on, the grippers as commanded).
//!
//! * Idle (every arm at rest: no trajectory running or waiting to start, no
//!   braking, no piece held, not following `IIWA_COMMAND`): at once, before
//!   the next message, so the planner's trajectories meet the new model.
//! * Busy: not now. The heartbeat says `waiting: <the model's pieces and the
//!   task's>` and the bridge rebuilds once the arms have been idle for
//!   [`REBUILD_SETTLE_S`] (the last task's pieces settle and are judged first).
//! * A model that already is the task's keeps its state; its bus ids become
//!   the task's. A `plan_only` task changes nothing. A request with a bad
//!   field is logged naming the field, and ignored.

use tma_lcmtypes::tma::TaskRequest;
use tma_lcmtypes::Message;
use tma_wire::readiness;

use super::super::setup;
use super::super::task::{mismatch, model_names, task_pieces, TaskPieces};
use super::SimBridge;
use crate::bridge::follow::{Follow, REBUILD_SETTLE_S, REST_SPEED};
use crate::physics::GripperCommand;

impl SimBridge {
    /// Makes the bridge rebuild its model from `cell` for the tasks it hears
    /// on `TMA_TASK_REQUEST` (see the module doc); the binary does this, an
    /// in-process user that sends no tasks need not.
    pub fn follow_tasks(&mut self, cell: tma_cell::Cell) {
        self.follow = Some(Follow::new(cell));
    }

    /// The names of the model's pieces, in model order.
    pub fn model_pieces(&self) -> Vec<String> {
        model_names(&self.sim, &self.pieces)
    }

    /// Whether the arms are idle enough for a rebuild.
    fn idle(&self) -> bool {
        !self.following_iiwa && self.sim.at_rest(REST_SPEED)
    }

    /// A `TMA_TASK_REQUEST`: checked, then applied now when idle, else kept.
    pub(super) fn on_task_request(&mut self, bytes: &[u8]) {
        let Some(follow) = &self.follow else {
            return;
        };
        let task = match TaskRequest::decode(bytes) {
            Ok(req) if self.auth.task(&req, bytes) != Some(true) => return,
            Ok(req) => task_pieces(&follow.cell, &req),
            Err(e) => {
                tracing::warn!("TMA_TASK_REQUEST undecodable: {e}; ignored");
                return;
            }
        };
        let task = match task {
            Ok(t) if t.plan_only => {
                tracing::info!(request = t.request_id, "plan-only task: the model stays");
                return;
            }
            Ok(t) => t,
            Err(e) => {
                tracing::warn!("{e}; the model stays");
                return;
            }
        };
        let busy = !self.idle();
        if let Some(f) = &mut self.follow {
            f.pending = Some((task, busy));
            f.idle_since = None;
        }
        self.apply_pending();
    }

    /// Applies the pending task when the arms allow it, else says why not in
    /// the readiness. Called on a task and at every step while one is pending.
    pub(super) fn apply_pending(&mut self) {
        let Some((task, came_busy)) = self.follow.as_ref().and_then(|f| f.pending.as_ref()) else {
            return;
        };
        let symmetry = self.follow.as_ref().map_or(1, |f| f.cell.piece_symmetry());
        let differs = mismatch(&self.sim, &self.pieces, task, symmetry);
        let came_busy = *came_busy;
        let now = self.sim.time();
        let idle = self.idle();
        let Some(f) = &mut self.follow else {
            return;
        };
        let since = if idle {
            Some(*f.idle_since.get_or_insert(now))
        } else {
            f.idle_since = None;
            None
        };
        let settled = since.is_some_and(|s| !came_busy || now - s >= REBUILD_SETTLE_S);
        if !settled {
            let why = differs.map(|d| format!("{d}; rebuilding once the arms are idle"));
            if f.waiting != why {
                f.waiting = why;
                self.refresh_readiness();
            }
            return;
        }
        let Some((task, _)) = f.pending.take() else {
            return;
        };
        f.idle_since = None;
        f.waiting = None;
        match differs {
            None => {
                let names = model_names(&self.sim, &self.pieces);
                for (p, name) in self.pieces.iter_mut().zip(&names) {
                    if let Some(i) = task.names().iter().position(|n| n == name) {
                        p.id = task.ids[i];
                    }
                }
                tracing::info!(
                    request = task.request_id,
                    "the model already holds the task's pieces"
                );
            }
            Some(why) => match self.rebuild(&task) {
                Ok(()) => {
                    tracing::info!(request = task.request_id, pieces = ?task.names(), "model rebuilt: {why}")
                }
                Err(e) => tracing::error!(
                    request = task.request_id,
                    "model not rebuilt, the old one stays: {e}"
                ),
            },
        }
        self.refresh_readiness();
    }

    /// Replaces the model by `task`'s, the arms where they stand, the clock going on.
    fn rebuild(&mut self, task: &TaskPieces) -> Result<(), String> {
        let Some(f) = &self.follow else {
            return Err("no cell to build from".into());
        };
        let arms: Vec<Vec<f64>> = (0..self.arms.len())
            .map(|k| {
                let mut q = vec![0.0; self.sim.layout().arms[k].joints.len()];
                let _ = self.sim.arm_joints_into(k, &mut q);
                q
            })
            .collect();
        let (mut sim, mut pieces) =
            setup::build_in(&f.cell, &task.scenario, Some(&arms)).map_err(|e| e.to_string())?;
        sim.set_time(self.sim.time()).map_err(|e| e.to_string())?;
        for k in 0..self.arms.len() {
            if self.sim.gripper_command(k) == Some(GripperCommand::Close) {
                sim.gripper(k, GripperCommand::Close)
                    .map_err(|e| e.to_string())?;
            }
        }
        for (p, id) in pieces.iter_mut().zip(&task.ids) {
            p.id = *id;
        }
        self.sim = sim;
        self.pieces = pieces;
        Ok(())
    }

    /// Why a task waits for the arms (`None` when none does).
    pub(super) fn task_waiting(&self) -> Option<String> {
        self.follow
            .as_ref()
            .and_then(|f| f.waiting.as_ref())
            .map(|w| readiness::waiting(w))
    }

    /// Whether a task waits to be applied (the step then tries it).
    pub(super) fn task_pending(&self) -> bool {
        self.follow.as_ref().is_some_and(|f| f.pending.is_some())
    }
}

#[cfg(test)]
#[path = "rebuild_tests.rs"]
mod tests;
