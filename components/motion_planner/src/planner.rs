//! [`MotionPlanner`]: one arm's planner — node configurations (IK once per
//! node, cached), the legs between them, and [`MotionPlanner::plan`].
//!
//! # The motions
//! A *node* is the arm's home or a pick / place grasp pose (the TCP pose that
//! grasps the piece, e.g. [`Cell::grasp_pose`]). A pick or place node has an
//! *approach* configuration (IK of the grasp pose raised by the cell's
//! `grasp.approach_height_m`, solved from home, so it depends on the pose only)
//! and a *grasp* configuration at the end of the straight-line Cartesian
//! *descend* from the approach ([`crate::diff_ik`]). The *lift* is the descend
//! played backwards. Pieces are boxes, so the grasp rotated by half a turn about
//! the TCP axis is tried too; the one whose approach is nearer home wins.
//!
//! A planned segment towards a node is
//! `lift (if starting at a grasp) + transfer to the node's approach + descend + dwell`,
//! where the dwell (`grasp_dwell_s` at a pick, `release_dwell_s` at a place)
//! holds the arm at the grasp while the gripper closes or opens. A segment
//! home or to joints has no descend or dwell. Every leg starts and ends at rest.
//! The estimate of `u → v` ([`crate::estimate`]) is made of exactly the same
//! legs, so it equals the planned duration bit for bit.
//!
//! # Among pieces
//! A motion's [`Scene`] (the pieces lying on the table, whether a piece is
//! carried) checks the lift and the descend, which fail rather than change,
//! and chooses the transfer: the one planned without the pieces (the same
//! `carrying`) whenever it is clear of them, else one planned among them
//! ([`MotionPlanner::transfer`]). So a motion planned among pieces is exactly
//! the one planned without them whenever that one is clear of them — the
//! scene contract of the global motion planner's `ArmPlanner`.

use crate::clearance::{Checker, Scene};
use crate::config::PlannerConfig;
use crate::diff_ik::straight_line;
use crate::error::{PlanError, Result};
use crate::path::{plan_transfer, Transfer};
use crate::time_param::{along_path, Limits};
use std::collections::HashMap;
use std::f64::consts::PI;
use std::sync::Arc;
use tma_cell::ik::joint_distance;
use tma_cell::trajectory::JointTrajectory;
use tma_cell::{Arm, Cell, Frame, JointVector, DOF};

/// What a node of the task planner's graph is.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum NodeKind {
    /// The arm's home configuration (the node's pose is not used).
    Home,
    /// Where a piece is picked: the pose is the grasp pose of the TCP.
    Pick,
    /// Where a piece is placed: the pose is the TCP pose at release.
    Place,
}

/// A node to estimate between: its kind and TCP pose (world frame).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct NodeSpec {
    /// Home, pick or place.
    pub kind: NodeKind,
    /// TCP pose at the grasp (ignored for [`NodeKind::Home`]).
    pub pose: Frame,
}

/// One motion to plan (a segment of a plan request): the one type the
/// global motion planner asks for and `motion_segment_t` converts to.
pub use tma_wire::motion::Motion;

/// What the planner computed for one node.
#[derive(Clone, Debug)]
pub struct NodeMotion {
    /// Home, pick or place.
    pub kind: NodeKind,
    /// The grasp pose used (the requested one or it turned by π about the TCP z).
    pub grasp_pose: Frame,
    /// Where transfers start and end: the approach configuration (home: home).
    pub approach_q: JointVector,
    /// Where the arm grasps or releases (home: home).
    pub grasp_q: JointVector,
    /// Approach → grasp, from t = 0 (home: a zero-length hold).
    pub descend: JointTrajectory,
    /// The descend's joint path (checked against each motion's pieces).
    pub descend_path: Vec<JointVector>,
    /// Length of the descend, m.
    pub descend_length_m: f64,
    /// Dwell at the grasp, s.
    pub dwell_s: f64,
}

impl NodeMotion {
    /// Grasp → approach: the descend played backwards (so a lift and its
    /// descend have bit-identical durations).
    pub fn lift(&self) -> JointTrajectory {
        self.descend.reversed()
    }
}

type QKey = [u64; DOF];
type PoseKey = (NodeKind, [u64; 12]);

fn qkey(q: &JointVector) -> QKey {
    q.map(f64::to_bits)
}

fn pose_key(kind: NodeKind, f: &Frame) -> PoseKey {
    let mut k = [0u64; 12];
    for (i, x) in f.r.iter().chain(f.p.iter()).enumerate() {
        k[i] = x.to_bits();
    }
    (kind, if kind == NodeKind::Home { [0; 12] } else { k })
}

/// Entries each cache may hold before it is emptied (a long-running process
/// sees new pick poses every task).
const CACHE_LIMIT: usize = 20_000;

/// One arm's motion planner (see the module docs).
#[derive(Clone, Debug)]
pub struct MotionPlanner {
    cell: Arc<Cell>,
    arm: usize,
    config: PlannerConfig,
    limits: Limits,
    nodes: HashMap<PoseKey, Result<Arc<NodeMotion>>>,
    by_grasp: HashMap<QKey, Arc<NodeMotion>>,
    transfers: HashMap<(QKey, QKey, Vec<u64>), Result<Arc<Transfer>>>,
}

impl MotionPlanner {
    /// The planner of arm `arm` (`left`, `right`) of `cell`.
    pub fn new(cell: Arc<Cell>, arm: &str, config: PlannerConfig) -> Result<MotionPlanner> {
        let index = cell.arm(arm)?.index;
        let limits = Limits::of(&cell, &cell.arms[index]);
        Ok(MotionPlanner {
            cell,
            arm: index,
            config,
            limits,
            nodes: HashMap::new(),
            by_grasp: HashMap::new(),
            transfers: HashMap::new(),
        })
    }

    /// The cell.
    pub fn cell(&self) -> &Arc<Cell> {
        &self.cell
    }

    /// The arm planned for.
    pub fn arm(&self) -> &Arm {
        &self.cell.arms[self.arm]
    }

    /// The parameters.
    pub fn config(&self) -> &PlannerConfig {
        &self.config
    }

    /// The velocity and acceleration limits every trajectory respects.
    pub fn limits(&self) -> &Limits {
        &self.limits
    }

    /// Forgets every cached node and transfer (results do not change: they
    /// depend on the query only).
    pub fn clear_cache(&mut self) {
        self.nodes.clear();
        self.by_grasp.clear();
        self.transfers.clear();
    }

    /// The node's configurations and descend, computed once per pose.
    pub fn node(&mut self, spec: &NodeSpec) -> Result<Arc<NodeMotion>> {
        let key = pose_key(spec.kind, &spec.pose);
        if let Some(found) = self.nodes.get(&key) {
            return found.clone();
        }
        if self.nodes.len() >= CACHE_LIMIT {
            self.nodes.clear();
            self.by_grasp.clear();
        }
        let cell = self.cell.clone();
        let made = compute_node(
            &cell,
            &cell.arms[self.arm],
            spec,
            &self.config,
            &self.limits,
        )
        .map(Arc::new);
        if let Ok(n) = &made {
            if n.kind != NodeKind::Home {
                self.by_grasp.insert(qkey(&n.grasp_q), n.clone());
            }
        }
        self.nodes.insert(key, made.clone());
        made
    }

    /// The transfer `from → to` clear of `scene` (cached per unordered pair
    /// and scene), and the TCP path length, m.
    ///
    /// With pieces in `scene` it is the transfer planned without them (the
    /// same `carrying`) whenever that one's path is clear of them, and only
    /// otherwise one planned among them: a piece that is not in the way does
    /// not change the motion (the scene contract of the global motion
    /// planner's `ArmPlanner`, on which its conflict keys rely).
    pub fn transfer(
        &mut self,
        from: &JointVector,
        to: &JointVector,
        scene: &Scene,
    ) -> Result<(JointTrajectory, f64)> {
        let (forward, t) = if qkey(from) <= qkey(to) {
            (true, self.ordered_transfer(from, to, scene)?)
        } else {
            (false, self.ordered_transfer(to, from, scene)?)
        };
        let traj = if forward {
            t.trajectory.clone()
        } else {
            t.trajectory.reversed()
        };
        Ok((traj, t.tcp_length_m))
    }

    /// [`MotionPlanner::transfer`] from `a` to `b` (`a` first by key).
    fn ordered_transfer(
        &mut self,
        a: &JointVector,
        b: &JointVector,
        scene: &Scene,
    ) -> Result<Arc<Transfer>> {
        let key = (qkey(a), qkey(b), scene.key());
        if let Some(t) = self.transfers.get(&key) {
            return t.clone();
        }
        let cell = self.cell.clone();
        let arm = &cell.arms[self.arm];
        let free = if scene.pieces.is_empty() {
            None
        } else {
            let bare = Scene {
                pieces: Vec::new(),
                carrying: scene.carrying,
            };
            self.ordered_transfer(a, b, &bare).ok().filter(|t| {
                Checker::with_scene(&cell, arm, scene)
                    .polyline(&t.waypoints)
                    .is_ok()
            })
        };
        let t = match free {
            Some(t) => Ok(t),
            None => {
                plan_transfer(&cell, arm, a, b, scene, &self.limits, &self.config).map(Arc::new)
            }
        };
        if self.transfers.len() >= CACHE_LIMIT {
            self.transfers.clear();
        }
        self.transfers.insert(key, t.clone());
        t
    }

    /// How a segment starting at `start` leaves it: the lift of the node whose
    /// grasp `start` is, a fresh lift when `start` looks like a grasp (TCP
    /// pointing down, lower than the approach height above the grasp height),
    /// or nothing. Returns the lift (from t = 0) and where it ends, clear of
    /// `scene` (the open fingers clear the piece just placed).
    pub fn departure(
        &mut self,
        start: &JointVector,
        scene: &Scene,
    ) -> Result<(JointTrajectory, JointVector)> {
        let cell = self.cell.clone();
        let arm = &cell.arms[self.arm];
        let tcp = arm.fk_tcp(start);
        if let Some(n) = self.by_grasp.get(&qkey(start)) {
            if !scene.is_empty() {
                Checker::with_scene(&cell, arm, scene).polyline(&n.descend_path)?;
            }
            return Ok((n.lift(), n.approach_q));
        }
        let grasp_z = cell.table_top() + 0.5 * cell.piece_size().z;
        let height = cell.config.approach_height;
        let pointing_down = tcp.z_axis().dot(&-nalgebra::Vector3::z()) > 0.02f64.cos();
        if !pointing_down || tcp.p.z >= grasp_z + height - 5e-3 || height <= 0.0 {
            return Ok((JointTrajectory::hold(*start, 0.0), *start));
        }
        let mut to = tcp.p;
        to.z += height;
        let path = straight_line(arm, start, &to, &tcp.r, "lift", &self.config)?;
        Checker::with_scene(&cell, arm, scene).polyline(&path)?;
        let traj = along_path(&path, &self.limits)?;
        let end = traj.end();
        Ok((traj, end))
    }

    /// Plans `motions` one after the other from `start` with no pieces on
    /// the table ([`MotionPlanner::plan_in`] with empty scenes).
    pub fn plan(
        &mut self,
        start: &JointVector,
        motions: &[Motion],
    ) -> Result<Vec<JointTrajectory>> {
        let scened: Vec<(Motion, Scene)> = motions.iter().map(|m| (*m, Scene::default())).collect();
        self.plan_in(start, &scened)
    }

    /// Plans `motions` one after the other from `start`, each clear of its
    /// scene: one trajectory per motion, each from t = 0, each starting where
    /// the previous one ended.
    pub fn plan_in(
        &mut self,
        start: &JointVector,
        motions: &[(Motion, Scene)],
    ) -> Result<Vec<JointTrajectory>> {
        let arm = self.arm().clone();
        if let Err(e) = arm.model.check_limits(start) {
            return Err(PlanError::InvalidInput {
                field: "start_q".into(),
                reason: e.to_string(),
            });
        }
        let mut q = *start;
        let mut out = Vec::with_capacity(motions.len());
        for (index, (m, scene)) in motions.iter().enumerate() {
            let traj = self
                .plan_one_in(&q, m, scene)
                .map_err(|e| PlanError::Segment {
                    index,
                    error: Box::new(e),
                })?;
            q = traj.end();
            out.push(traj);
        }
        Ok(out)
    }

    /// One motion from `start` with no pieces on the table.
    pub fn plan_one(&mut self, start: &JointVector, motion: &Motion) -> Result<JointTrajectory> {
        self.plan_one_in(start, motion, &Scene::default())
    }

    /// One motion from `start` clear of `scene` (see the module docs for what
    /// it contains), the piece a pick goes to included: the open fingers
    /// descend around it clear of it.
    pub fn plan_one_in(
        &mut self,
        start: &JointVector,
        motion: &Motion,
        scene: &Scene,
    ) -> Result<JointTrajectory> {
        let node = match motion {
            Motion::ToPick(pose) => Some(self.node(&NodeSpec {
                kind: NodeKind::Pick,
                pose: *pose,
            })?),
            Motion::ToPlace(pose) => Some(self.node(&NodeSpec {
                kind: NodeKind::Place,
                pose: *pose,
            })?),
            Motion::ToHome => Some(self.node(&NodeSpec {
                kind: NodeKind::Home,
                pose: Frame::IDENTITY,
            })?),
            Motion::ToJoints(q) => {
                if let Err(e) = self.arm().model.check_limits(q) {
                    return Err(PlanError::InvalidInput {
                        field: "target_q".into(),
                        reason: e.to_string(),
                    });
                }
                None
            }
        };
        let target = match (&node, motion) {
            (Some(n), _) => n.approach_q,
            (None, Motion::ToJoints(q)) => *q,
            (None, _) => *start,
        };
        let (lift, from) = self.departure(start, scene)?;
        let (transfer, _) = self.transfer(&from, &target, scene)?;
        if let Some(n) = node.as_ref().filter(|_| !scene.is_empty()) {
            let cell = self.cell.clone();
            Checker::with_scene(&cell, &cell.arms[self.arm], scene).polyline(&n.descend_path)?;
        }
        let mut traj = JointTrajectory::hold(*start, 0.0)
            .then(&lift)
            .then(&transfer);
        if let Some(n) = &node {
            traj = traj
                .then(&n.descend)
                .then(&JointTrajectory::hold(n.grasp_q, n.dwell_s));
        }
        Ok(traj)
    }
}

/// IK, descend and checks of one node (pure: depends on the pose only).
fn compute_node(
    cell: &Cell,
    arm: &Arm,
    spec: &NodeSpec,
    cfg: &PlannerConfig,
    limits: &Limits,
) -> Result<NodeMotion> {
    let checker = Checker::new(cell, arm);
    let what = match spec.kind {
        NodeKind::Home => {
            checker.clearance(&arm.home)?;
            return Ok(NodeMotion {
                kind: NodeKind::Home,
                grasp_pose: arm.fk_tcp(&arm.home),
                approach_q: arm.home,
                grasp_q: arm.home,
                descend: JointTrajectory::hold(arm.home, 0.0),
                descend_path: vec![arm.home],
                descend_length_m: 0.0,
                dwell_s: 0.0,
            });
        }
        NodeKind::Pick => "pick pose",
        NodeKind::Place => "place pose",
    };
    let unreachable = |reason: String| PlanError::Unreachable {
        target: what.into(),
        reason,
    };
    let mut candidates = Vec::with_capacity(2);
    let mut first_err = None;
    for grasp in [spec.pose, spec.pose.rotated_z(PI)] {
        let mut above = grasp;
        above.p.z += cell.config.approach_height;
        match cell.reach(arm, &above, &arm.home) {
            Ok(s) => candidates.push((grasp, s.q)),
            Err(e) => {
                first_err.get_or_insert_with(|| unreachable(format!("approach: {e}")));
            }
        }
    }
    candidates.sort_by(|a, b| {
        joint_distance(&a.1, &arm.home).total_cmp(&joint_distance(&b.1, &arm.home))
    });
    for (grasp, approach_q) in candidates {
        let descended = straight_line(arm, &approach_q, &grasp.p, &grasp.r, "descend", cfg)
            .and_then(|path| checker.polyline(&path).map(|()| path))
            .and_then(|path| along_path(&path, limits).map(|t| (t, path)));
        match descended {
            Ok((descend, descend_path)) => {
                let dwell_s = if spec.kind == NodeKind::Pick {
                    cfg.grasp_dwell_s
                } else {
                    cfg.release_dwell_s
                };
                return Ok(NodeMotion {
                    kind: spec.kind,
                    grasp_pose: grasp,
                    approach_q,
                    grasp_q: descend.end(),
                    descend_length_m: cell.config.approach_height,
                    descend,
                    descend_path,
                    dwell_s,
                });
            }
            Err(e) => {
                // Name the IK reason when the grasp itself has no clear solution.
                let reason = match cell.reach(arm, &grasp, &approach_q) {
                    Err(why) => format!("grasp: {why}"),
                    Ok(_) => e.to_string(),
                };
                first_err.get_or_insert_with(|| unreachable(reason));
            }
        }
    }
    Err(first_err.unwrap_or_else(|| unreachable("no IK solution".into())))
}
