//! Unit tests of the translator: gripper commands and the contact kinds
//! `CELL_STATE` carries (trajectories are `tma_wire`'s admission, tested there
//! and in `core_tests.rs`).

use super::translate::*;
use tma_lcmtypes::tma::GripperCommand as GripperMsg;

use crate::physics::{ContactKind, GripperCommand};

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
        ..Default::default()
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
fn resting_pieces_and_self_contacts_stay_out_of_cell_state_and_piece_contacts_say_if_planned() {
    use tma_lcmtypes::tma::Contact;
    for planned in [false, true] {
        assert_eq!(
            contact_kind(ContactKind::ArmArm, planned),
            Some(Contact::KIND_ARM_ARM)
        );
        assert_eq!(
            contact_kind(ContactKind::ArmEnvironment, planned),
            Some(Contact::KIND_ARM_ENV)
        );
        assert_eq!(contact_kind(ContactKind::PieceEnvironment, planned), None);
        assert_eq!(contact_kind(ContactKind::ArmSelf, planned), None);
        assert_eq!(
            contact_kind(ContactKind::ArmPiece, planned),
            Some(Contact::KIND_ARM_PIECE)
        );
        assert_eq!(
            contact_kind(ContactKind::PiecePiece, planned),
            Some(Contact::KIND_PIECE_PIECE)
        );
    }
    assert_eq!(
        contact_kind(ContactKind::GripperPiece, true),
        Some(Contact::KIND_GRIPPER_PIECE)
    );
    assert_eq!(
        contact_kind(ContactKind::GripperPiece, false),
        Some(Contact::KIND_ARM_PIECE)
    );
}
