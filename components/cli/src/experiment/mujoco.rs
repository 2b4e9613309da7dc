//! `tma experiment --mujoco`: one execution plan run in the physics, in
//! process, with the code the cell runs on the bus but no bus.
//!
//! * The cell: the sim bridge's library ([`bridge::build`] of the
//!   configuration's scenario, a [`SimBridge`] with the URDF's velocity
//!   limits), fed encoded messages through [`SimBridge::on_message`] and
//!   stepped one physics step at a time; what it emits (`ARM_STATUS_<ARM>`,
//!   `GRIPPER_STATUS_<ARM>`, `CELL_STATE`) is decoded as a peer would.
//! * The commands: the GMP's [`Dispatch`] as its node sends it — the bridge
//!   clock from the latest `ARM_STATUS` of every arm, the start
//!   [`ExecOptions::lead_s`] after it, the motion planners' dwells, one
//!   trajectory per arm, gripper commands as the bridge clock reaches them —
//!   followed by the GMP's [`Monitor`] (refusal, tracking error, gripper
//!   fault; an arm has finished when it is idle after its trajectory).
//! * The judgement: [`CellJudge`], as `tma run` judges `CELL_STATE`: arm–arm
//!   contacts, unplanned contacts with pieces, placements.
//!
//! * The physics: the sim bridge's ([`PhysicsOptions::default`]: 5 ms steps,
//!   the servo damping implicit in the joints, collision culling; see
//!   `tma_cell::mjcf` and `tma_sim_bridge::physics::culling`), or any other
//!   through [`Physics::execute_with`] — [`PhysicsOptions::reference`] is the
//!   physics before issue #15, judged the same (`mujoco_tests.rs`) at about a
//!   third of the speed (`experiment_mujoco_plan*` in `mujoco_bench.rs`).
//!
//! Stepping ends [`SETTLE_S`] after every arm finished and every gripper
//! command was sent; at the plan's start + makespan + [`MARGIN_S`] of
//! simulated time it ends as not finished. Every failure is the run's
//! `error`, never a panic.

use crate::cell_judge::{targets, CellJudge};
use std::collections::HashMap;
use std::path::Path;
use std::time::Instant;
use tma_bus::runtime::now_utime;
use tma_cell::scenario::Scenario;
use tma_global_motion_planner::execution::dispatch::{Dispatch, Dwells};
use tma_global_motion_planner::execution::monitor::Monitor;
use tma_global_motion_planner::execution::ExecOptions;
use tma_global_motion_planner::ExecutionPlan;
use tma_lcmtypes::tma::{ArmStatus, CellState, GripperStatus};
use tma_lcmtypes::{channels, Message};
use tma_sim_bridge::bridge::{self, setup, BridgeOptions, PhysicsOptions, SimBridge};

/// Simulated time after the end before the cell is judged (pieces come to rest), s.
pub const SETTLE_S: f64 = 0.5;
/// Simulated time past the plan's planned end after which it is not finished, s.
pub const MARGIN_S: f64 = 10.0;
/// Simulated time the bridge has to report every arm before dispatch, s.
const CLOCK_WAIT_S: f64 = 1.0;

/// What MuJoCo made of one execution plan.
#[derive(Clone, Debug, PartialEq)]
pub struct MujocoRun {
    /// Simulated time from the plan's start until the last arm finished, s
    /// (NaN when it did not finish).
    pub executed_s: f64,
    /// Arm–arm contact episodes MuJoCo saw.
    pub arm_arm_contacts: usize,
    /// Unplanned contact episodes with pieces MuJoCo saw (an arm or a
    /// carried piece touching a piece it is not grasping; [`CellJudge::piece_contacts`]).
    pub unplanned_piece_contacts: usize,
    /// Pieces at their place pose in the last `CELL_STATE`.
    pub pieces_placed: usize,
    /// Pieces of the task.
    pub pieces_total: usize,
    /// Simulated time stepped, s (from the bridge's start; 0 when the cell
    /// could not be built).
    pub simulated_s: f64,
    /// Wall time of the simulation, s (set-up of the cell included).
    pub wall_s: f64,
    /// Why it did not finish (refusal, tracking, physics, time cap, set-up).
    pub error: Option<String>,
}

/// The physics of one configuration: where the cell's files are and its scenario.
#[derive(Clone, Copy)]
pub struct Physics<'a> {
    /// Folder with cell.toml and the URDF (the MJCF is generated from them and the scenario).
    pub models: &'a Path,
    /// The configuration's scenario (pieces at their pick poses).
    pub scenario: &'a Scenario,
}

impl Physics<'_> {
    /// Runs `plan` in a fresh cell of this configuration (see the module docs).
    pub fn execute(&self, plan: &ExecutionPlan) -> MujocoRun {
        self.execute_with(plan, &PhysicsOptions::default())
    }

    /// [`Physics::execute`] with the physics of `options` (e.g.
    /// [`PhysicsOptions::reference`], the physics before issue #15's speed-up).
    pub fn execute_with(&self, plan: &ExecutionPlan, options: &PhysicsOptions) -> MujocoRun {
        let t = Instant::now();
        let built = InProcess::build(self.models, self.scenario, options);
        let (judge, result, simulated_s) = match built {
            Ok(mut cell) => {
                let r = cell.execute(plan);
                let simulated_s = cell.bridge.time();
                (Some(cell.judge), r, simulated_s)
            }
            Err(e) => (None, Err(e), 0.0),
        };
        let placed = judge.as_ref().and_then(CellJudge::placed_now);
        MujocoRun {
            executed_s: *result.as_ref().unwrap_or(&f64::NAN),
            arm_arm_contacts: judge.as_ref().map_or(0, |j| j.contacts().len()),
            unplanned_piece_contacts: judge.as_ref().map_or(0, |j| j.piece_contacts().len()),
            pieces_placed: placed.map_or(0, |v| v.iter().filter(|(_, ok)| *ok).count()),
            pieces_total: self.scenario.pieces.len(),
            simulated_s,
            wall_s: t.elapsed().as_secs_f64(),
            error: result.err(),
        }
    }
}

/// The bridge, the judge and (once dispatched) the GMP's monitor.
struct InProcess {
    bridge: SimBridge,
    judge: CellJudge,
    monitor: Option<Monitor>,
    /// The cell file's dwells, where the GMP's node puts the gripper commands.
    dwells: Dwells,
    /// Latest `bridge_time_s` per arm before dispatch.
    clock: HashMap<String, f64>,
    status: Vec<String>,
    gripper: Vec<String>,
    since: Instant,
}

impl InProcess {
    fn build(models: &Path, scenario: &Scenario, options: &PhysicsOptions) -> Result<Self, String> {
        let (cell, sim, pieces) = bridge::build_with(models, scenario, options)
            .map_err(|e| format!("MuJoCo set-up: {e}"))?;
        // The bridges' shared admission with its defaults, as on the bus.
        let admission = setup::admission(&cell, tma_wire::AdmissionConfig::default())
            .map_err(|e| format!("admission: {e}"))?;
        let options = BridgeOptions {
            admission,
            ..BridgeOptions::default()
        };
        let names = cell.arms.iter().map(|a| a.name.as_str());
        Ok(Self {
            bridge: SimBridge::new(sim, pieces, options),
            judge: CellJudge::new(targets(&cell, scenario)),
            monitor: None,
            dwells: Dwells::from_cell(&cell),
            clock: HashMap::new(),
            status: names.clone().map(channels::arm_status).collect(),
            gripper: names.map(channels::gripper_status).collect(),
            since: Instant::now(),
        })
    }

    /// Hands the bridge one message, encoded as on the bus.
    fn send<M: Message>(&mut self, channel: &str, m: &M) -> Result<(), String> {
        let bytes = m
            .encode()
            .map_err(|e| format!("{channel} not encoded: {e:?}"))?;
        self.bridge.on_message(channel, &bytes);
        Ok(())
    }

    /// One physics step; what the bridge emits goes to the judge and the monitor.
    fn step(&mut self) -> Result<(), String> {
        let Self {
            bridge,
            judge,
            monitor,
            dwells: _,
            clock,
            status,
            gripper,
            since,
        } = self;
        let mut error: Option<String> = None;
        let mut route = |channel: &str, bytes: &[u8]| -> Result<(), String> {
            let bad = |e| format!("{channel} from the bridge does not decode: {e:?}");
            if channel == channels::CELL_STATE {
                let c = CellState::decode(bytes).map_err(bad)?;
                if judge.cell_state().is_none() {
                    judge.check_start(&c)?;
                }
                judge.on_cell_state(&c);
            } else if status.iter().any(|s| s == channel) {
                let s = ArmStatus::decode(bytes).map_err(bad)?;
                match monitor {
                    Some(m) => m.on_status(&s, *since).map_err(|f| f.to_string())?,
                    None => {
                        clock.insert(s.arm.clone(), s.bridge_time_s);
                    }
                }
            } else if gripper.iter().any(|g| g == channel) {
                let g = GripperStatus::decode(bytes).map_err(bad)?;
                if let Some(m) = monitor {
                    m.on_gripper(&g).map_err(|f| f.to_string())?;
                }
            }
            Ok(())
        };
        bridge
            .step(now_utime(), &mut |channel, bytes| {
                if error.is_none() {
                    error = route(channel, bytes).err();
                }
            })
            .map_err(|e| format!("physics failed at t = {:.3} s: {e}", bridge.time()))?;
        error.map_or(Ok(()), Err)
    }

    /// Dispatches `plan` as the GMP does and steps until it is done; the executed time, s.
    fn execute(&mut self, plan: &ExecutionPlan) -> Result<f64, String> {
        let exec = ExecOptions::default();
        let arms: Vec<&str> = plan.arms.iter().map(|a| a.arm.as_str()).collect();
        let missing =
            |c: &HashMap<String, f64>| arms.iter().find(|a| !c.contains_key(**a)).copied();
        while missing(&self.clock).is_some() && self.bridge.time() < CLOCK_WAIT_S {
            self.step()?;
        }
        if let Some(a) = missing(&self.clock) {
            return Err(format!(
                "no {} from the sim bridge within {CLOCK_WAIT_S} s of simulated time",
                channels::arm_status(a)
            ));
        }
        let now_s = self.clock.values().fold(f64::MIN, |m, t| m.max(*t));
        let start_s = now_s + exec.lead_s;
        let mut dispatch = Dispatch::new(plan, start_s, self.dwells, 0);
        self.monitor = Some(Monitor::new(
            &dispatch.arms,
            start_s,
            exec.tracking_tolerance_rad,
            exec.bridge_timeout,
            &dispatch.command_ids(true),
            &dispatch.command_ids(false),
            self.since,
        ));
        for (channel, m) in dispatch.trajectories() {
            self.send(&channel, &m)?;
        }
        let cap_s = start_s + plan.makespan_s() + MARGIN_S;
        let mut settle_until: Option<f64> = None;
        loop {
            self.step()?;
            let (clock, finished) = self
                .monitor
                .as_ref()
                .map_or((None, None), |m| (m.bridge_time(), m.finished_s()));
            if let Some(t) = clock {
                for (channel, cmd) in dispatch.due(t) {
                    self.send(&channel, &cmd)?;
                }
            }
            let now = self.bridge.time();
            if let (Some(done), true) = (finished, dispatch.all_sent()) {
                if now >= *settle_until.get_or_insert(now + SETTLE_S) {
                    return Ok(done);
                }
            } else if now >= cap_s {
                let what = if finished.is_none() {
                    "an arm has not finished its trajectory".to_string()
                } else {
                    "gripper commands are still unsent".to_string()
                };
                return Err(format!(
                    "not finished after {:.1} s of simulated time (planned makespan {:.1} s + {MARGIN_S} s): {what}",
                    now - start_s,
                    plan.makespan_s()
                ));
            }
        }
    }
}
