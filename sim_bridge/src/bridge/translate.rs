//! The pure translator between bus messages and the simulated cell (no I/O).
//!
//! Trajectories are not translated here: `ARM_TRAJECTORY_<ARM>` goes through
//! the admission check both bridges share ([`tma_wire::Admission`], called by
//! [`super::SimBridge::on_trajectory`]), whose curve becomes the
//! [`crate::physics::ArmTrajectory`] the cell executes.
//!
//! * [`gripper`]: a `gripper_command_t` → open or close.
//! * [`arm_status`], [`gripper_status`], [`cell_state`]: the cell → status messages.
//!
//! Nothing here panics on bus input: every index is checked.

use tma_lcmtypes::tma::{
    ArmStatus, CellState, Contact, GripperCommand as GripperMsg, GripperStatus, PieceState, Pose,
};

use crate::physics::{BodyOwner, CellContact, CellSim, ContactKind, GripperCommand};

/// Why a gripper command is not executed; the text goes to `GRIPPER_STATUS.message`.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("{0}")]
pub struct Refusal(pub String);

/// A gripper command for `arm` → open or close. `MOVE` closes at a target
/// position of 0.5 or more and opens below (the simulated gripper has two states).
pub fn gripper(msg: &GripperMsg, arm: &str) -> Result<GripperCommand, Refusal> {
    if msg.arm != arm {
        return Err(Refusal(format!(
            "arm {:?} on the channel of {arm:?}",
            msg.arm
        )));
    }
    match msg.action {
        GripperMsg::ACTION_OPEN => Ok(GripperCommand::Open),
        GripperMsg::ACTION_CLOSE => Ok(GripperCommand::Close),
        GripperMsg::ACTION_MOVE if msg.position.is_finite() => Ok(if msg.position >= 0.5 {
            GripperCommand::Close
        } else {
            GripperCommand::Open
        }),
        GripperMsg::ACTION_MOVE => Err(Refusal(format!("move to {}", msg.position))),
        a => Err(Refusal(format!("unknown action {a}"))),
    }
}

/// What the bridge tracks of an arm besides the physics: its `ARM_STATUS` state.
#[derive(Debug, Clone, PartialEq)]
pub struct ArmReport {
    /// One of `ArmStatus::STATE_*`.
    pub state: i8,
    /// Trajectory executing, last executed, or last refused; 0 for none.
    pub trajectory_id: i64,
    /// Detail: the refusal's reason, "executing", …
    pub message: String,
}

/// Fills `out` (an `ARM_STATUS_<ARM>` message, reused) for arm `k` of the cell.
/// Progress is the running trajectory's fraction; `state` `EXECUTING` turns
/// `IDLE` once the trajectory has finished (the caller keeps `report`).
pub fn arm_status(
    sim: &CellSim,
    k: usize,
    arm: &str,
    report: &mut ArmReport,
    utime: i64,
    out: &mut ArmStatus,
) {
    out.utime = utime;
    if out.arm != arm {
        out.arm.clear();
        out.arm.push_str(arm);
    }
    out.bridge_time_s = sim.time();
    let dof = sim.layout().arms.get(k).map_or(0, |a| a.joints.len());
    for v in [
        &mut out.position,
        &mut out.velocity,
        &mut out.commanded,
        &mut out.torque,
    ] {
        v.resize(dof, 0.0);
    }
    let _ = sim.arm_joints_into(k, &mut out.position);
    let _ = sim.arm_velocities_into(k, &mut out.velocity);
    let _ = sim.arm_setpoint_into(k, &mut out.commanded);
    let _ = sim.arm_torques_into(k, &mut out.torque);
    out.num_joints = dof as i32;
    let progress = sim.progress(k).filter(|p| p.id == report.trajectory_id);
    if report.state == ArmStatus::STATE_EXECUTING && progress.is_none_or(|p| p.finished) {
        report.state = ArmStatus::STATE_IDLE;
        report.message.clear();
        report.message.push_str("finished; holding the last point");
    }
    out.progress = match (report.state, progress) {
        (ArmStatus::STATE_REFUSED, _) => 0.0,
        (_, Some(p)) => p.fraction,
        (ArmStatus::STATE_IDLE, None) if report.trajectory_id != 0 => 1.0,
        _ => 0.0,
    };
    out.trajectory_id = report.trajectory_id;
    out.state = report.state;
    if out.message != report.message {
        out.message.clear();
        out.message.push_str(&report.message);
    }
}

/// `GRIPPER_STATUS_<ARM>` of arm `k`: `HOLDING` when a piece is welded to it,
/// `MOVING` while a finger moves faster than 5 mm/s, else `OPEN`/`CLOSED` as commanded.
pub fn gripper_status(
    sim: &CellSim,
    k: usize,
    arm: &str,
    command_id: i64,
    fault: Option<&str>,
    utime: i64,
) -> GripperStatus {
    let mut fingers = [0.0; 8];
    let (n, speed) = sim.fingers_into(k, &mut fingers).unwrap_or((0, 0.0));
    let commanded = sim.gripper_command(k).unwrap_or_default();
    let holding = sim.holding(k).is_some();
    let state = if fault.is_some() {
        GripperStatus::STATE_FAULT
    } else if holding {
        GripperStatus::STATE_HOLDING
    } else if speed > 0.005 {
        GripperStatus::STATE_MOVING
    } else if commanded == GripperCommand::Close {
        GripperStatus::STATE_CLOSED
    } else {
        GripperStatus::STATE_OPEN
    };
    GripperStatus {
        utime,
        arm: arm.to_string(),
        command_id,
        state,
        object_detected: holding,
        num_fingers: n as i32,
        finger_position: fingers[..n].to_vec(),
        message: fault.unwrap_or("").to_string(),
    }
}

/// The wire kind of a classified contact; `None` for the ones `CELL_STATE`
/// leaves out (pieces resting on the table, contacts within one arm).
/// `planned`: a gripper–piece contact the task means ([`planned`]); any
/// other contact of an arm with a piece is `KIND_ARM_PIECE`, of two pieces
/// `KIND_PIECE_PIECE` (both unplanned).
pub fn contact_kind(kind: ContactKind, planned: bool) -> Option<i8> {
    match kind {
        ContactKind::ArmArm => Some(Contact::KIND_ARM_ARM),
        ContactKind::ArmEnvironment => Some(Contact::KIND_ARM_ENV),
        ContactKind::GripperPiece if planned => Some(Contact::KIND_GRIPPER_PIECE),
        ContactKind::GripperPiece | ContactKind::ArmPiece => Some(Contact::KIND_ARM_PIECE),
        ContactKind::PiecePiece => Some(Contact::KIND_PIECE_PIECE),
        ContactKind::PieceEnvironment | ContactKind::ArmSelf => None,
        ContactKind::EnvironmentEnvironment => Some(Contact::KIND_OTHER),
    }
}

/// Whether `c` is a planned contact: arm A's gripper (palm or fingers) and
/// the piece A holds, or the piece in A's grasp reach that no other arm
/// holds — the one A's close there grasps or its open there has just
/// released ([`CellSim::in_grasp_reach`]). Anything else is unplanned.
pub fn planned(sim: &CellSim, c: &CellContact) -> bool {
    let (arm, piece) = match (c.owner1, c.owner2) {
        (BodyOwner::Gripper(k), BodyOwner::Piece(i))
        | (BodyOwner::Piece(i), BodyOwner::Gripper(k)) => (k, i),
        _ => return false,
    };
    let held_by = (0..sim.layout().arms.len()).find(|&k| sim.holding(k) == Some(piece));
    match held_by {
        Some(k) => k == arm,
        None => sim.in_grasp_reach(arm, piece),
    }
}

/// One piece of the cell as the bus knows it.
#[derive(Debug, Clone, PartialEq)]
pub struct BusPiece {
    /// Index in [`crate::physics::CellLayout::pieces`].
    pub index: usize,
    /// Id on the bus (1-based scenario order; -1 for a model piece outside the scenario).
    pub id: i32,
}

/// `CELL_STATE`: every piece's pose and holder, and the contacts other than
/// pieces resting on the table and an arm touching itself, bodies by name,
/// contacts with pieces as planned or not ([`contact_kind`], [`planned`]).
/// `depth_m` is MuJoCo's `-dist` (positive: penetration).
pub fn cell_state(
    sim: &CellSim,
    arms: &[String],
    pieces: &[BusPiece],
    contacts: &[CellContact],
    utime: i64,
) -> CellState {
    let pieces: Vec<PieceState> = pieces
        .iter()
        .filter_map(|p| {
            let (position, quaternion) = sim.piece_pose(p.index).ok()?;
            let held_by = (0..arms.len())
                .find(|&k| sim.holding(k) == Some(p.index))
                .map_or(String::new(), |k| arms[k].clone());
            Some(PieceState {
                id: p.id,
                pose: Pose {
                    position,
                    quaternion,
                },
                held_by,
            })
        })
        .collect();
    let contacts: Vec<Contact> = contacts
        .iter()
        .filter_map(|c| {
            Some(Contact {
                kind: contact_kind(c.kind, planned(sim, c))?,
                body_a: sim.body_name(c.body1).to_string(),
                body_b: sim.body_name(c.body2).to_string(),
                depth_m: -c.dist,
                position: c.pos,
            })
        })
        .collect();
    CellState {
        utime,
        sim_time_s: sim.time(),
        num_pieces: pieces.len() as i32,
        pieces,
        num_contacts: contacts.len() as i32,
        contacts,
    }
}
