//! [`CellSim`]: the cell in physics — arms tracking trajectories, grippers, grasp welds, pieces.
//!
//! A `CellSim` owns its [`Model`] (a grasp switches a weld, which in MuJoCo 2.2
//! is a model field) and one [`Data`]. Each [`CellSim::step`] is
//! `mj_step1` (kinematics, inertia, bias forces, collisions at the current
//! state), the servo of every arm ([`super::servo`]), then `mj_step2`.
//!
//! Startup and idle behaviour: at construction every arm holds the position it
//! has in the model (`qpos0`, or what [`CellSim::set_arm_joints`] put there);
//! it never servos towards zero. A trajectory runs from its start time; before
//! it the arm holds the trajectory's first position (which
//! [`CellSim::execute`] has checked is near the measured one), after it the
//! last. A braking stop ([`CellSim::brake`], [`super::Braking`]) ends a
//! trajectory as the hardware bridge's holds do: the setpoint decelerates
//! from its current velocity at the acceleration limits and then holds where
//! it came to rest. Steady-state stepping allocates nothing.
//!
//! Pieces resting on the table sleep until something touches them
//! ([`super::resting`]): held still without their table contacts, which would
//! otherwise be most of every step's collision and constraint work. A step
//! after one without contacts and with every equality off has only joint-limit
//! rows (the fingers resting on their stops): it is solved with PGS, whose
//! fixed cost is a fraction of Newton's for a handful of independent rows;
//! every other step with the model's own solver (both solve the same convex
//! problem to the model's tolerance; for the steps with a grasp weld and the
//! fingers' contacts Newton stays: it converges in one iteration there, where
//! PGS runs into its 100 and CG takes 10 to 20, each slower overall).
//!
//! Each collision pass is culled ([`super::culling`]): the pairs that cannot
//! touch in it are dropped before MuJoCo's exact tests, and the whole pass
//! when nothing can touch; the same contacts, bit for bit the same simulation.

use std::path::Path;

use super::braking::Braking;
use super::contacts::{collect, CellContact};
use super::culling::Culling;
use super::error::PhysicsError;
use super::layout::{ArmSpec, CellLayout};
use super::resting::RestingPieces;
use super::servo::{joint_ctrl, position_feedforward, Drive, ServoGains};
use super::status::{GripperCommand, TrajectoryProgress};
use super::trajectory::{ArmTrajectory, Setpoint};
use crate::mujoco::{Data, Model};

mod io;

/// `mjSOL_PGS`.
const PGS: i32 = 0;

/// How far beyond a model joint range [`CellSim::execute`] lets a sample be,
/// rad: rounding only, so the guard is never stricter than an admission
/// whose range lies within the model's (`bridge::setup::check_admission`).
pub const LIMIT_SLACK_RAD: f64 = 1e-6;

/// Tuning of the simulated cell.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SimOptions {
    /// Joint servo gains.
    pub gains: ServoGains,
    /// How far (rad, any joint) a trajectory's first sample may be from the measured position.
    pub start_tolerance_rad: f64,
    /// A closing gripper grasps the nearest piece whose centre is within this
    /// distance of the arm's TCP site (or, without one, of the gripper-side
    /// body of its weld), m.
    pub grasp_radius_m: f64,
    /// Whether pieces at rest sleep ([`super::resting`]); off: every piece is
    /// simulated in contact with the table in every step (the reference the
    /// sleeping is checked against).
    pub resting_pieces_sleep: bool,
    /// Whether steps after a step without contacts or active equalities use
    /// PGS (see the module doc); off: always the model's solver.
    pub pgs_without_contacts: bool,
    /// Whether each collision pass skips the pairs that cannot touch and the
    /// whole pass when nothing can ([`super::culling`], bit for bit the same
    /// simulation); off: MuJoCo's full pass in every step.
    pub cull_collisions: bool,
}

impl Default for SimOptions {
    fn default() -> Self {
        SimOptions {
            gains: ServoGains::default(),
            start_tolerance_rad: 0.05,
            grasp_radius_m: 0.05,
            resting_pieces_sleep: true,
            pgs_without_contacts: true,
            cull_collisions: true,
        }
    }
}

struct Running {
    trajectory: ArmTrajectory,
    start_time: f64,
    id: i64,
}

struct ArmRuntime {
    /// Held when no trajectory runs and no braking stop is under way.
    hold: Vec<f64>,
    running: Option<Running>,
    /// A braking stop under way (never together with `running`).
    braking: Option<Braking>,
    gripper: GripperCommand,
    /// `(piece, equality)` held by a weld.
    holding: Option<(usize, usize)>,
    /// Setpoints of the last step (scratch, one per joint).
    setpoint: Vec<Setpoint>,
}

impl ArmRuntime {
    /// The setpoint at simulated time `t` into `out`: the running
    /// trajectory's, the braking stop's, or the hold. Allocates nothing.
    fn setpoint_at(&self, t: f64, out: &mut [Setpoint]) {
        match (&self.running, &self.braking) {
            (Some(r), _) => r.trajectory.sample_into(t - r.start_time, out),
            (None, Some(b)) => b.sample_into(t, out),
            (None, None) => {
                for (s, &h) in out.iter_mut().zip(&self.hold) {
                    *s = Setpoint {
                        q: h,
                        qd: 0.0,
                        qdd: 0.0,
                    };
                }
            }
        }
    }

    /// Drops the trajectory and any braking stop (the hold is set by the caller).
    fn stop_motion(&mut self) {
        self.running = None;
        self.braking = None;
    }
}

/// The simulated cell (see the module doc).
pub struct CellSim {
    model: Model,
    data: Data,
    layout: CellLayout,
    options: SimOptions,
    arms: Vec<ArmRuntime>,
    resting: RestingPieces,
    culling: Culling,
    /// The model's own constraint solver (`mjtSolver`).
    solver: i32,
}

impl CellSim {
    /// Loads an MJCF file and finds the arms of `specs` in it.
    pub fn from_file(
        path: impl AsRef<Path>,
        specs: &[ArmSpec],
        options: SimOptions,
    ) -> Result<Self, PhysicsError> {
        Self::new(Model::from_xml_file(path)?, specs, options)
    }

    /// Builds the cell around a loaded model.
    pub fn new(
        mut model: Model,
        specs: &[ArmSpec],
        options: SimOptions,
    ) -> Result<Self, PhysicsError> {
        let layout = CellLayout::discover(&model, specs)?;
        // Before the sleeping pieces take their collision bit: culling takes one too.
        let culling = Culling::new(&mut model, &layout, options.cull_collisions)?;
        let resting = RestingPieces::new(&mut model, &layout, options.resting_pieces_sleep)?;
        let model_solver = model.solver();
        let mut data = Data::new(&model)?;
        model.forward(&mut data)?;
        let arms = layout
            .arms
            .iter()
            .map(|a| ArmRuntime {
                hold: a.qpos.iter().map(|&i| data.qpos()[i]).collect(),
                running: None,
                braking: None,
                gripper: GripperCommand::Open,
                holding: None,
                setpoint: vec![Setpoint::default(); a.joints.len()],
            })
            .collect();
        let mut sim = CellSim {
            model,
            data,
            layout,
            options,
            arms,
            resting,
            culling,
            solver: model_solver,
        };
        for k in 0..sim.arms.len() {
            sim.apply_fingers(k);
        }
        Ok(sim)
    }

    /// The model (read-only; grasps change it through the sim only).
    pub fn model(&self) -> &Model {
        &self.model
    }
    /// The simulation state.
    pub fn data(&self) -> &Data {
        &self.data
    }
    /// The model with the state mutably, for callers that need `&mut Data`
    /// (e.g. the renderer's `mjv_updateScene`); the model stays read-only.
    pub fn model_and_data_mut(&mut self) -> (&Model, &mut Data) {
        (&self.model, &mut self.data)
    }
    /// What was found in the model.
    pub fn layout(&self) -> &CellLayout {
        &self.layout
    }
    /// Simulated time, s.
    pub fn time(&self) -> f64 {
        self.data.time()
    }
    /// Physics timestep, s.
    pub fn timestep(&self) -> f64 {
        self.model.timestep()
    }
    /// Index of the arm named `name`.
    pub fn arm_index(&self, name: &str) -> Result<usize, PhysicsError> {
        self.layout.arm_index(name)
    }
    /// Name of body `id` (`body<id>` when unnamed, `?` when out of range).
    pub fn body_name(&self, id: usize) -> &str {
        self.layout.body_names.get(id).map_or("?", String::as_str)
    }

    fn arm_checked(&self, arm: usize) -> Result<(), PhysicsError> {
        if arm < self.arms.len() {
            Ok(())
        } else {
            Err(PhysicsError::UnknownArm {
                name: format!("#{arm}"),
            })
        }
    }

    fn joint_count_checked(&self, arm: usize, got: usize) -> Result<(), PhysicsError> {
        self.arm_checked(arm)?;
        let l = &self.layout.arms[arm];
        if got != l.joints.len() {
            return Err(PhysicsError::WrongJointCount {
                arm: l.name.clone(),
                got,
                expected: l.joints.len(),
            });
        }
        Ok(())
    }

    /// Back to the model's reference state (`mj_resetData`): time 0, every arm
    /// holding its `qpos0`, no trajectories, grippers open, every grasp weld off.
    /// Also the way out after a MuJoCo error has poisoned the state.
    pub fn reset(&mut self) -> Result<(), PhysicsError> {
        self.model.reset(&mut self.data)?;
        for p in 0..self.layout.pieces.len() {
            self.resting.wake(&mut self.model, p)?;
        }
        for k in 0..self.arms.len() {
            for &(_, eq, _) in &self.layout.arms[k].grasp_welds {
                self.model.set_eq_active(eq, false)?;
            }
            let rt = &mut self.arms[k];
            for (h, &i) in rt.hold.iter_mut().zip(&self.layout.arms[k].qpos) {
                *h = self.data.qpos()[i];
            }
            rt.stop_motion();
            rt.holding = None;
            rt.gripper = GripperCommand::Open;
            self.apply_fingers(k);
        }
        self.model.forward(&mut self.data)?;
        Ok(())
    }

    /// Places an arm at `q` at rest and makes it hold there (drops any trajectory).
    pub fn set_arm_joints(&mut self, arm: usize, q: &[f64]) -> Result<(), PhysicsError> {
        self.joint_count_checked(arm, q.len())?;
        let l = &self.layout.arms[arm];
        for (i, &v) in q.iter().enumerate() {
            self.data.qpos_mut()[l.qpos[i]] = v;
            self.data.qvel_mut()[l.dofs[i]] = 0.0;
        }
        let rt = &mut self.arms[arm];
        rt.hold.copy_from_slice(q);
        rt.stop_motion();
        self.model.forward(&mut self.data)?;
        Ok(())
    }

    fn piece(&self, piece: usize) -> Result<&super::layout::PieceLayout, PhysicsError> {
        self.layout
            .pieces
            .get(piece)
            .ok_or(PhysicsError::UnknownPiece { index: piece })
    }

    /// Places a piece at `pos` (m) with orientation `quat` (`[w x y z]`), at rest.
    pub fn set_piece_pose(
        &mut self,
        piece: usize,
        pos: [f64; 3],
        quat: [f64; 4],
    ) -> Result<(), PhysicsError> {
        let p = self.piece(piece)?;
        let (qa, da) = (p.qpos, p.dof);
        self.resting.wake(&mut self.model, piece)?;
        self.data.qpos_mut()[qa..qa + 3].copy_from_slice(&pos);
        self.data.qpos_mut()[qa + 3..qa + 7].copy_from_slice(&quat);
        self.data.qvel_mut()[da..da + 6].fill(0.0);
        self.model.forward(&mut self.data)?;
        Ok(())
    }

    /// Places a piece upright at `(x, y, z)` (m) turned by `yaw` (rad) about the vertical, at rest.
    pub fn set_piece_planar(
        &mut self,
        piece: usize,
        x: f64,
        y: f64,
        z: f64,
        yaw: f64,
    ) -> Result<(), PhysicsError> {
        let (h, c) = ((0.5 * yaw).sin(), (0.5 * yaw).cos());
        self.set_piece_pose(piece, [x, y, z], [c, 0.0, 0.0, h])
    }

    /// A piece's position (m) and orientation (`[w x y z]`), world frame.
    pub fn piece_pose(&self, piece: usize) -> Result<([f64; 3], [f64; 4]), PhysicsError> {
        let p = self.piece(piece)?;
        let q = &self.data.qpos()[p.qpos..p.qpos + 7];
        Ok(([q[0], q[1], q[2]], [q[3], q[4], q[5], q[6]]))
    }

    /// Measured joint positions of an arm into `out` (no allocation).
    pub fn arm_joints_into(&self, arm: usize, out: &mut [f64]) -> Result<(), PhysicsError> {
        self.arm_checked(arm)?;
        for (o, &i) in out.iter_mut().zip(&self.layout.arms[arm].qpos) {
            *o = self.data.qpos()[i];
        }
        Ok(())
    }

    /// Starts tracking `trajectory` on `arm`, its time 0 at simulated time `start_time`.
    ///
    /// Refused (the arm keeps what it was doing) when the joint count differs,
    /// a sample breaks a joint limit of the model (by more than
    /// [`LIMIT_SLACK_RAD`]), or the first sample is more than
    /// `start_tolerance_rad` from the measured position. A library guard: the
    /// bridge admits trajectories with `tma_wire`'s stricter check first.
    pub fn execute(
        &mut self,
        arm: usize,
        trajectory: ArmTrajectory,
        start_time: f64,
        id: i64,
    ) -> Result<(), PhysicsError> {
        self.arm_checked(arm)?;
        let l = &self.layout.arms[arm];
        let name = || l.name.clone();
        if trajectory.dof() != l.joints.len() {
            return Err(PhysicsError::WrongJointCount {
                arm: name(),
                got: trajectory.dof(),
                expected: l.joints.len(),
            });
        }
        if !start_time.is_finite() {
            return Err(PhysicsError::Malformed {
                reason: format!("start time {start_time}"),
            });
        }
        for (s, &time) in trajectory.times().iter().enumerate() {
            for (j, (&v, &(min, max))) in
                trajectory.position_row(s).iter().zip(&l.limits).enumerate()
            {
                if v < min - LIMIT_SLACK_RAD || v > max + LIMIT_SLACK_RAD {
                    return Err(PhysicsError::OutOfLimit {
                        arm: name(),
                        joint: j,
                        time,
                        value: v,
                        min,
                        max,
                    });
                }
            }
        }
        let (mut worst, mut gap) = (0, 0.0);
        for (j, (&qa, &s)) in l.qpos.iter().zip(trajectory.position_row(0)).enumerate() {
            let d = (self.data.qpos()[qa] - s).abs();
            if d > gap {
                (worst, gap) = (j, d);
            }
        }
        if gap > self.options.start_tolerance_rad {
            return Err(PhysicsError::StartsAway {
                arm: name(),
                joint: worst,
                distance: gap,
                tolerance: self.options.start_tolerance_rad,
            });
        }
        let rt = &mut self.arms[arm];
        rt.braking = None;
        rt.running = Some(Running {
            trajectory,
            start_time,
            id,
        });
        Ok(())
    }

    fn apply_fingers(&mut self, arm: usize) {
        let close = self.arms[arm].gripper == GripperCommand::Close;
        for &(a, open, closed) in &self.layout.arms[arm].fingers {
            self.data.ctrl_mut()[a] = if close { closed } else { open };
        }
    }

    /// Opens or closes a gripper. Closing grasps the nearest piece in reach
    /// (see [`SimOptions::grasp_radius_m`]) that is not held by another arm,
    /// switching its weld on at the current relative pose; opening releases.
    /// Returns the piece now held, if any.
    pub fn gripper(
        &mut self,
        arm: usize,
        command: GripperCommand,
    ) -> Result<Option<usize>, PhysicsError> {
        self.arm_checked(arm)?;
        self.arms[arm].gripper = command;
        self.apply_fingers(arm);
        match command {
            GripperCommand::Open => {
                if let Some((_, eq)) = self.arms[arm].holding.take() {
                    self.model.set_eq_active(eq, false)?;
                }
                Ok(None)
            }
            GripperCommand::Close => {
                if let Some((piece, _)) = self.arms[arm].holding {
                    return Ok(Some(piece));
                }
                self.model.kinematics(&mut self.data)?;
                let mut best: Option<(f64, usize, usize)> = None;
                for &(piece, eq, body) in &self.layout.arms[arm].grasp_welds {
                    if self
                        .arms
                        .iter()
                        .any(|a| a.holding.map(|h| h.0) == Some(piece))
                    {
                        continue;
                    }
                    let g = match self.layout.arms[arm].tcp_site {
                        Some(site) => self.data.site_xpos(site)?,
                        None => self.data.xpos(body)?,
                    };
                    let p = self.data.xpos(self.layout.pieces[piece].body)?;
                    let d = ((g[0] - p[0]).powi(2) + (g[1] - p[1]).powi(2) + (g[2] - p[2]).powi(2))
                        .sqrt();
                    if d <= self.options.grasp_radius_m && best.is_none_or(|b| d < b.0) {
                        best = Some((d, piece, eq));
                    }
                }
                if let Some((_, piece, eq)) = best {
                    self.resting.wake(&mut self.model, piece)?;
                    self.model.activate_weld_in_place(&mut self.data, eq)?;
                    self.arms[arm].holding = Some((piece, eq));
                    tracing::debug!(arm = %self.layout.arms[arm].name, piece = %self.layout.pieces[piece].name, "grasp");
                }
                Ok(best.map(|b| b.1))
            }
        }
    }

    /// One physics step: state-dependent terms, servo of every arm and
    /// support of the sleeping pieces, integration, then which pieces sleep.
    pub fn step(&mut self) -> Result<(), PhysicsError> {
        if self.options.pgs_without_contacts {
            let light = self.data.ncon() == 0 && self.model.eq_active().iter().all(|&a| a == 0);
            let solver = if light { PGS } else { self.solver };
            if self.model.solver() != solver {
                self.model.set_solver(solver)?;
            }
        }
        let resting = &self.resting;
        self.culling
            .prepare(&mut self.model, &self.data, |p| resting.is_asleep(p))?;
        let step1 = self.model.step1(&mut self.data);
        self.culling.restore(&mut self.model)?;
        step1?;
        self.resting
            .support(&mut self.model, &mut self.data, &self.layout)?;
        let (kp, kd) = self.options.gains.per_unit_inertia();
        let t = self.data.time();
        let madr = self.model.dof_Madr();
        for (rt, l) in self.arms.iter_mut().zip(&self.layout.arms) {
            if let Some(b) = rt.braking.as_ref().filter(|b| t >= b.end_time()) {
                b.rest_into(&mut rt.hold);
                rt.braking = None;
            }
            // Taken out and put back (moves, no allocation) to sample into it.
            let mut setpoint = std::mem::take(&mut rt.setpoint);
            rt.setpoint_at(t, &mut setpoint);
            rt.setpoint = setpoint;
            for i in 0..l.joints.len() {
                let dof = l.dofs[i];
                let inertia = madr
                    .get(dof)
                    .and_then(|&a| self.data.qm().get(a.max(0) as usize))
                    .copied()
                    .unwrap_or(1.0);
                let target = rt.setpoint[i];
                let bias = self.data.qfrc_bias()[dof];
                let (ctrl, applied) = match l.drives[i] {
                    Drive::Torque { gain } => {
                        let q = self.data.qpos()[l.qpos[i]];
                        let qd = self.data.qvel()[dof];
                        let u =
                            joint_ctrl(kp, kd, q, qd, target, inertia, bias, gain, l.ctrl_range[i]);
                        (u, 0.0)
                    }
                    Drive::Position { kv, .. } => {
                        let u = match l.ctrl_range[i] {
                            Some((lo, hi)) => target.q.clamp(lo, hi),
                            None => target.q,
                        };
                        (u, position_feedforward(kv, target, inertia, bias))
                    }
                };
                self.data.ctrl_mut()[l.actuators[i]] = ctrl;
                self.data.qfrc_applied_mut()[dof] = applied;
            }
        }
        self.model.step2(&mut self.data)?;
        let arms = &self.arms;
        self.resting
            .settle(&mut self.model, &mut self.data, &self.layout, |piece| {
                arms.iter().any(|a| a.holding.map(|h| h.0) == Some(piece))
            })?;
        Ok(())
    }

    /// Steps until the simulated time reaches `time` (to within half a step); returns the steps taken.
    pub fn run_until(&mut self, time: f64) -> Result<usize, PhysicsError> {
        let half = 0.5 * self.model.timestep();
        let mut n = 0;
        while self.data.time() + half < time {
            self.step()?;
            n += 1;
        }
        Ok(n)
    }

    /// The classified contacts of the last step's collision pass into `out`
    /// (cleared first), with the table contacts of the sleeping pieces as they
    /// were when the pieces fell asleep.
    pub fn contacts_into(&self, out: &mut Vec<CellContact>) {
        collect(&self.model, &self.data, &self.layout, out);
        out.extend(self.resting.contacts().copied());
    }

    /// The collision culling ([`super::culling`]): what it tests and how often it skipped a pass.
    pub fn culling(&self) -> &Culling {
        &self.culling
    }

    /// Whether a piece sleeps at rest ([`super::resting`]); false for an unknown piece.
    pub fn piece_asleep(&self, piece: usize) -> bool {
        self.resting.is_asleep(piece)
    }

    /// The classified contacts of the last step's collision pass.
    pub fn contacts(&self) -> Vec<CellContact> {
        let mut v = Vec::new();
        self.contacts_into(&mut v);
        v
    }

    /// Progress of an arm's trajectory at the current time.
    pub fn progress(&self, arm: usize) -> Option<TrajectoryProgress> {
        let r = self.arms.get(arm)?.running.as_ref()?;
        let elapsed = self.data.time() - r.start_time - r.trajectory.start_time();
        let duration = r.trajectory.duration();
        let fraction = if duration > 0.0 {
            (elapsed / duration).clamp(0.0, 1.0)
        } else if elapsed >= 0.0 {
            1.0
        } else {
            0.0
        };
        Some(TrajectoryProgress {
            id: r.id,
            start_time: r.start_time,
            elapsed,
            duration,
            fraction,
            finished: elapsed >= duration,
        })
    }

    /// The piece an arm holds, if any.
    pub fn holding(&self, arm: usize) -> Option<usize> {
        self.arms.get(arm)?.holding.map(|h| h.0)
    }
}
