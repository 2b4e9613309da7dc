//! [`CellLayout`]: what the physics needs to know about the model, found from its structure.
//!
//! Each arm is given by two body names ([`ArmSpec`]): its base and its
//! gripper root. Everything else is discovered:
//! * the arm's joints: hinge/slide joints in the base's subtree outside the
//!   gripper's, in tree order; each must be driven by exactly one `<general>`
//!   actuator that is a position servo or a torque motor ([`Drive`]); gravity
//!   compensation is computed in code, since 2.2 has no `gravcomp`;
//! * the TCP: an optional site ([`ArmSpec::tcp_site`]) from which grasp reach is measured;
//! * the fingers: actuators on joints inside the gripper subtree; closed is
//!   the lower end of their `ctrlrange` and open the upper, or the other way
//!   round with [`ArmSpec::fingers_close_at_upper`];
//! * the pieces: free-jointed children of the world;
//! * grasp welds: weld equalities between a body of an arm's gripper and a
//!   piece (MuJoCo 2.2 cannot add constraints at run time, so the MJCF must
//!   declare one, `active="false"`, per arm and piece);
//! * who owns every body ([`BodyOwner`]), for contact classification.

use crate::mujoco::{Model, ObjType};

use super::error::PhysicsError;
use super::servo::Drive;

/// How to find one arm in the model.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct ArmSpec {
    /// The arm's name (`left`, `right`).
    pub name: String,
    /// The arm's root body; its subtree is the arm.
    pub base_body: String,
    /// The gripper's root body; its subtree is the gripper (part of the arm).
    pub gripper_body: String,
    /// Whether the fingers close towards the upper end of their actuators'
    /// `ctrlrange` (default: towards the lower end; open is the other end).
    pub fingers_close_at_upper: bool,
    /// The tool-centre-point site; grasp reach is measured from it (else from the weld's gripper body).
    pub tcp_site: Option<String>,
}

impl ArmSpec {
    /// An arm with explicit body names.
    pub fn new(name: &str, base_body: &str, gripper_body: &str) -> Self {
        ArmSpec {
            name: name.into(),
            base_body: base_body.into(),
            gripper_body: gripper_body.into(),
            fingers_close_at_upper: false,
            tcp_site: None,
        }
    }

    /// The same arm with a TCP site.
    pub fn with_tcp_site(mut self, site: &str) -> Self {
        self.tcp_site = Some(site.into());
        self
    }

    /// The same arm with fingers that close towards the upper end of their `ctrlrange`.
    pub fn fingers_close_at_upper(mut self) -> Self {
        self.fingers_close_at_upper = true;
        self
    }

    /// The naming of `tma-cell`'s generated MJCF (`tma_cell::mjcf`): bodies
    /// `<arm>_link0` (base) and `<arm>_palm` (gripper root), site `<arm>_tcp`,
    /// fingers 0 = open (closing towards the upper end).
    pub fn standard(name: &str) -> Self {
        Self::new(name, &format!("{name}_link0"), &format!("{name}_palm"))
            .fingers_close_at_upper()
            .with_tcp_site(&format!("{name}_tcp"))
    }
}

/// Which part of the cell a body belongs to.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum BodyOwner {
    /// The world, the table, fixtures: anything not an arm or a piece.
    Environment,
    /// A link of arm `k` (outside its gripper).
    Arm(usize),
    /// A body of arm `k`'s gripper.
    Gripper(usize),
    /// Piece `i`.
    Piece(usize),
}

/// One arm as found in the model.
#[derive(Debug, Clone)]
pub struct ArmLayout {
    /// The arm's name.
    pub name: String,
    /// Joint ids, in chain order.
    pub joints: Vec<usize>,
    /// `qpos` index of each joint.
    pub qpos: Vec<usize>,
    /// `qvel` index of each joint.
    pub dofs: Vec<usize>,
    /// The actuator of each joint.
    pub actuators: Vec<usize>,
    /// How each actuator drives its joint.
    pub drives: Vec<Drive>,
    /// Each motor's control range, when limited.
    pub ctrl_range: Vec<Option<(f64, f64)>>,
    /// Joint limits `(min, max)`, rad; infinite when the joint is unlimited.
    pub limits: Vec<(f64, f64)>,
    /// Finger actuators with their (open, closed) controls.
    pub fingers: Vec<(usize, f64, f64)>,
    /// The TCP site, if the spec names one.
    pub tcp_site: Option<usize>,
    /// Grasp welds of this arm: `(piece index, equality id, gripper-side body)`.
    pub grasp_welds: Vec<(usize, usize, usize)>,
}

/// One piece as found in the model.
#[derive(Debug, Clone)]
pub struct PieceLayout {
    /// The body's name.
    pub name: String,
    /// The body id.
    pub body: usize,
    /// `qpos` index of its free joint (3 position + 4 quaternion values).
    pub qpos: usize,
    /// `qvel` index of its free joint (6 values).
    pub dof: usize,
}

/// The whole cell as found in the model (see the module doc).
#[derive(Debug, Clone)]
pub struct CellLayout {
    /// The arms, in the order of the specs.
    pub arms: Vec<ArmLayout>,
    /// The pieces, in body order.
    pub pieces: Vec<PieceLayout>,
    /// Owner of each body id.
    pub owner: Vec<BodyOwner>,
    /// Name of each body id (`body<id>` for unnamed ones).
    pub body_names: Vec<String>,
}

fn idx(v: i32) -> Option<usize> {
    usize::try_from(v).ok()
}

fn structure(reason: String) -> PhysicsError {
    PhysicsError::Structure { reason }
}

/// Whether `body` is `root` or below it.
fn in_subtree(model: &Model, mut body: usize, root: usize) -> bool {
    let parent = model.body_parentid();
    loop {
        if body == root {
            return true;
        }
        if body == 0 {
            return false;
        }
        match parent.get(body).copied().and_then(idx) {
            Some(p) => body = p,
            None => return false,
        }
    }
}

const JNT_FREE: i32 = 0;
const JNT_SLIDE: i32 = 2;
const JNT_HINGE: i32 = 3;
const WELD: i32 = 1;

impl CellLayout {
    /// Discovers the layout; every structural problem is an error naming the body, joint or actuator.
    pub fn discover(model: &Model, specs: &[ArmSpec]) -> Result<Self, PhysicsError> {
        let nbody = model.nbody();
        let body_names: Vec<String> = (0..nbody)
            .map(|b| {
                model
                    .id_to_name(ObjType::Body, b)
                    .map_or_else(|| format!("body{b}"), str::to_string)
            })
            .collect();

        // Pieces: free-jointed children of the world.
        let mut pieces = Vec::new();
        for (b, name) in body_names.iter().enumerate().skip(1) {
            let (parent, nj, adr) = (
                model.body_parentid()[b],
                model.body_jntnum()[b],
                model.body_jntadr()[b],
            );
            if parent == 0 && nj >= 1 {
                if let Some(j) = idx(adr) {
                    if model.jnt_type()[j] == JNT_FREE {
                        let qpos = idx(model.jnt_qposadr()[j])
                            .ok_or_else(|| structure("bad qpos address".into()))?;
                        let dof = idx(model.jnt_dofadr()[j])
                            .ok_or_else(|| structure("bad dof address".into()))?;
                        pieces.push(PieceLayout {
                            name: name.clone(),
                            body: b,
                            qpos,
                            dof,
                        });
                    }
                }
            }
        }

        let mut owner = vec![BodyOwner::Environment; nbody];
        for (i, p) in pieces.iter().enumerate() {
            for (b, o) in owner.iter_mut().enumerate() {
                if in_subtree(model, b, p.body) {
                    *o = BodyOwner::Piece(i);
                }
            }
        }

        let mut arms = Vec::new();
        for (k, spec) in specs.iter().enumerate() {
            let base = model.require(ObjType::Body, &spec.base_body)?;
            let grip = model.require(ObjType::Body, &spec.gripper_body)?;
            if !in_subtree(model, grip, base) {
                return Err(structure(format!(
                    "gripper {} is not inside arm {}",
                    spec.gripper_body, spec.base_body
                )));
            }
            for (b, o) in owner.iter_mut().enumerate() {
                if in_subtree(model, b, grip) {
                    *o = BodyOwner::Gripper(k);
                } else if in_subtree(model, b, base) {
                    if *o != BodyOwner::Environment {
                        return Err(structure(format!(
                            "body {} belongs to two arms",
                            body_names[b]
                        )));
                    }
                    *o = BodyOwner::Arm(k);
                }
            }
            arms.push(Self::arm(model, spec, k, &owner, &pieces)?);
        }
        Ok(CellLayout {
            arms,
            pieces,
            owner,
            body_names,
        })
    }

    fn arm(
        model: &Model,
        spec: &ArmSpec,
        k: usize,
        owner: &[BodyOwner],
        pieces: &[PieceLayout],
    ) -> Result<ArmLayout, PhysicsError> {
        let jname = |j: usize| {
            model
                .id_to_name(ObjType::Joint, j)
                .unwrap_or("(unnamed)")
                .to_string()
        };
        let aname = |a: usize| {
            model
                .id_to_name(ObjType::Actuator, a)
                .unwrap_or("(unnamed)")
                .to_string()
        };
        let joint_owner = |j: usize| idx(model.jnt_bodyid()[j]).map(|b| owner[b]);
        let actuator_of = |j: usize| -> Vec<usize> {
            (0..model.nu())
                .filter(|&a| {
                    model.actuator_trntype()[a] == 0
                        && idx(model.actuator_trnid()[2 * a]) == Some(j)
                })
                .collect()
        };
        let mut arm = ArmLayout {
            name: spec.name.clone(),
            joints: vec![],
            qpos: vec![],
            dofs: vec![],
            actuators: vec![],
            drives: vec![],
            ctrl_range: vec![],
            limits: vec![],
            fingers: vec![],
            grasp_welds: vec![],
            tcp_site: match &spec.tcp_site {
                Some(site) => Some(model.require(ObjType::Site, site)?),
                None => None,
            },
        };
        for j in 0..model.njnt() {
            let ty = model.jnt_type()[j];
            match joint_owner(j) {
                Some(BodyOwner::Arm(a)) if a == k => {
                    if ty != JNT_HINGE && ty != JNT_SLIDE {
                        return Err(structure(format!(
                            "arm {} joint {} is not a hinge or slide",
                            spec.name,
                            jname(j)
                        )));
                    }
                    let acts = actuator_of(j);
                    let [a] = acts[..] else {
                        return Err(structure(format!(
                            "arm {} joint {} has {} actuators, needs exactly one",
                            spec.name,
                            jname(j),
                            acts.len()
                        )));
                    };
                    let drive = Drive::of_actuator(model, a)
                        .map_err(|why| structure(format!("actuator {} {why}", aname(a))))?;
                    let range = (model.actuator_ctrllimited()[a] != 0).then(|| {
                        (
                            model.actuator_ctrlrange()[2 * a],
                            model.actuator_ctrlrange()[2 * a + 1],
                        )
                    });
                    let limits = if model.jnt_limited()[j] != 0 {
                        (model.jnt_range()[2 * j], model.jnt_range()[2 * j + 1])
                    } else {
                        (f64::NEG_INFINITY, f64::INFINITY)
                    };
                    arm.joints.push(j);
                    arm.qpos.push(
                        idx(model.jnt_qposadr()[j])
                            .ok_or_else(|| structure("bad qpos address".into()))?,
                    );
                    arm.dofs.push(
                        idx(model.jnt_dofadr()[j])
                            .ok_or_else(|| structure("bad dof address".into()))?,
                    );
                    arm.actuators.push(a);
                    arm.drives.push(drive);
                    arm.ctrl_range.push(range);
                    arm.limits.push(limits);
                }
                Some(BodyOwner::Gripper(g)) if g == k => {
                    for a in actuator_of(j) {
                        if model.actuator_ctrllimited()[a] == 0 {
                            return Err(structure(format!(
                                "finger actuator {} needs a ctrlrange (one end open, the other closed)",
                                aname(a)
                            )));
                        }
                        let (lo, hi) = (
                            model.actuator_ctrlrange()[2 * a],
                            model.actuator_ctrlrange()[2 * a + 1],
                        );
                        let (open, closed) = if spec.fingers_close_at_upper {
                            (lo, hi)
                        } else {
                            (hi, lo)
                        };
                        arm.fingers.push((a, open, closed));
                    }
                }
                _ => {}
            }
        }
        if arm.joints.is_empty() {
            return Err(structure(format!("arm {} has no joints", spec.name)));
        }
        for eq in 0..model.neq() {
            if model.eq_type()[eq] != WELD {
                continue;
            }
            let (Some(b1), Some(b2)) = (idx(model.eq_obj1id()[eq]), idx(model.eq_obj2id()[eq]))
            else {
                continue;
            };
            let piece_of = |b: usize| pieces.iter().position(|p| p.body == b);
            let pair = match (owner[b1], owner[b2]) {
                (BodyOwner::Gripper(g), _) if g == k => piece_of(b2).map(|p| (p, b1)),
                (_, BodyOwner::Gripper(g)) if g == k => piece_of(b1).map(|p| (p, b2)),
                _ => None,
            };
            if let Some((p, gripper_side)) = pair {
                arm.grasp_welds.push((p, eq, gripper_side));
            }
        }
        Ok(arm)
    }

    /// The arm's index by name.
    pub fn arm_index(&self, name: &str) -> Result<usize, PhysicsError> {
        self.arms
            .iter()
            .position(|a| a.name == name)
            .ok_or_else(|| PhysicsError::UnknownArm { name: name.into() })
    }

    /// The piece's index by body name.
    pub fn piece_index(&self, name: &str) -> Option<usize> {
        self.pieces.iter().position(|p| p.name == name)
    }
}
