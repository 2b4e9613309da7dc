//! Unit tests of the translator: messages that cannot come off the wire as such
//! (inconsistent `Vec` sizes) and the start-time rules.

use super::translate::*;
use tma_lcmtypes::tma::{GripperCommand as GripperMsg, JointTrajectory};

use crate::physics::{ContactKind, GripperCommand};

fn limits() -> TrajectoryLimits {
    TrajectoryLimits {
        dof: 2,
        max_velocity: vec![1.0, 1.0],
        max_ahead_s: 10.0,
    }
}

fn msg() -> JointTrajectory {
    JointTrajectory {
        utime: 0,
        trajectory_id: 5,
        arm: "left".into(),
        start_utime: 0,
        num_points: 2,
        num_joints: 2,
        time_s: vec![0.0, 1.0],
        position: vec![vec![0.0, 0.0], vec![0.5, 0.5]],
        velocity: vec![vec![0.0, 0.0], vec![0.0, 0.0]],
    }
}

#[test]
fn inconsistent_sizes_are_refused_not_indexed() {
    let mut m = msg();
    m.time_s.pop();
    let e = trajectory(&m, "left", &limits(), 0.0).expect_err("refused");
    assert!(e.0.contains("inconsistent sizes"), "{e}");
    let mut m = msg();
    m.position[1].push(0.1);
    let e = trajectory(&m, "left", &limits(), 0.0).expect_err("refused");
    assert!(e.0.contains("inconsistent sizes"), "{e}");
    let mut m = msg();
    m.num_points = 3;
    assert!(trajectory(&m, "left", &limits(), 0.0).is_err());
    let mut m = msg();
    m.num_points = -4;
    assert!(trajectory(&m, "left", &limits(), 0.0).is_err());
}

#[test]
fn start_utime_is_on_the_bridge_clock_zero_is_now_and_a_past_one_starts_now_whole() {
    let a = trajectory(&msg(), "left", &limits(), 2.5).expect("ok");
    assert_eq!((a.start_time, a.late_s), (2.5, 0.0));
    let mut m = msg();
    m.start_utime = 4_000_000;
    let a = trajectory(&m, "left", &limits(), 2.5).expect("ok");
    assert_eq!((a.start_time, a.late_s), (4.0, 0.0));
    m.start_utime = 2_000_000;
    let a = trajectory(&m, "left", &limits(), 2.5).expect("ok");
    assert_eq!(a.start_time, 2.5);
    assert!((a.late_s - 0.5).abs() < 1e-12);
    m.start_utime = 13_000_000;
    assert!(
        trajectory(&m, "left", &limits(), 2.5).is_err(),
        "10.5 s ahead"
    );
}

#[test]
fn gripper_actions_map_to_open_and_close_and_unknown_ones_are_refused() {
    let g = |action, position| GripperMsg {
        utime: 0,
        command_id: 1,
        arm: "left".into(),
        action,
        position,
        speed: 1.0,
        force: 1.0,
    };
    assert_eq!(
        gripper(&g(GripperMsg::ACTION_OPEN, 0.0), "left"),
        Ok(GripperCommand::Open)
    );
    assert_eq!(
        gripper(&g(GripperMsg::ACTION_CLOSE, 0.0), "left"),
        Ok(GripperCommand::Close)
    );
    assert_eq!(
        gripper(&g(GripperMsg::ACTION_MOVE, 0.8), "left"),
        Ok(GripperCommand::Close)
    );
    assert_eq!(
        gripper(&g(GripperMsg::ACTION_MOVE, 0.2), "left"),
        Ok(GripperCommand::Open)
    );
    assert!(gripper(&g(GripperMsg::ACTION_MOVE, f64::NAN), "left").is_err());
    assert!(gripper(&g(9, 0.0), "left").is_err());
    assert!(gripper(&g(GripperMsg::ACTION_OPEN, 0.0), "right").is_err());
}

#[test]
fn resting_pieces_and_self_contacts_stay_out_of_cell_state() {
    use tma_lcmtypes::tma::Contact;
    assert_eq!(
        contact_kind(ContactKind::ArmArm),
        Some(Contact::KIND_ARM_ARM)
    );
    assert_eq!(
        contact_kind(ContactKind::ArmEnvironment),
        Some(Contact::KIND_ARM_ENV)
    );
    assert_eq!(
        contact_kind(ContactKind::GripperPiece),
        Some(Contact::KIND_GRIPPER_PIECE)
    );
    assert_eq!(contact_kind(ContactKind::PieceEnvironment), None);
    assert_eq!(contact_kind(ContactKind::ArmSelf), None);
    assert_eq!(
        contact_kind(ContactKind::ArmPiece),
        Some(Contact::KIND_OTHER)
    );
}
