//! Contacts of the cell, classified by which parts touch ([`ContactKind`]).
//!
//! The pair of [`BodyOwner`]s of the two geoms decides the kind; a gripper
//! counts as part of its arm except against a piece, where touching with the
//! gripper is the normal grasp and touching with a link is not.

use super::layout::{BodyOwner, CellLayout};
use crate::mujoco::{Data, Model};

/// What touches what.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum ContactKind {
    /// Two different arms (links or grippers): a collision the planners must prevent.
    ArmArm,
    /// An arm (link or gripper) and the environment (table, fixtures, floor).
    ArmEnvironment,
    /// Two parts of the same arm.
    ArmSelf,
    /// An arm link (not its gripper) and a piece.
    ArmPiece,
    /// A gripper and a piece: grasping.
    GripperPiece,
    /// Two pieces.
    PiecePiece,
    /// A piece and the environment: a piece resting on the table.
    PieceEnvironment,
    /// Two environment bodies (normally excluded by MuJoCo; listed for completeness).
    EnvironmentEnvironment,
}

/// The kind of contact between bodies of these owners (symmetric).
pub fn classify(a: BodyOwner, b: BodyOwner) -> ContactKind {
    use BodyOwner::*;
    let arm_of = |o: BodyOwner| match o {
        Arm(k) | Gripper(k) => Some(k),
        _ => None,
    };
    match (a, b) {
        (Environment, Environment) => ContactKind::EnvironmentEnvironment,
        (Piece(_), Piece(_)) => ContactKind::PiecePiece,
        (Piece(_), Environment) | (Environment, Piece(_)) => ContactKind::PieceEnvironment,
        (Gripper(_), Piece(_)) | (Piece(_), Gripper(_)) => ContactKind::GripperPiece,
        (Arm(_), Piece(_)) | (Piece(_), Arm(_)) => ContactKind::ArmPiece,
        (x, Environment) | (Environment, x) if arm_of(x).is_some() => ContactKind::ArmEnvironment,
        _ => {
            if arm_of(a) == arm_of(b) {
                ContactKind::ArmSelf
            } else {
                ContactKind::ArmArm
            }
        }
    }
}

/// One classified contact; body names via [`CellLayout::body_names`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CellContact {
    /// What touches what.
    pub kind: ContactKind,
    /// Body of the first geom.
    pub body1: usize,
    /// Body of the second geom.
    pub body2: usize,
    /// Owner of `body1`.
    pub owner1: BodyOwner,
    /// Owner of `body2`.
    pub owner2: BodyOwner,
    /// Signed distance, m (negative: penetration).
    pub dist: f64,
    /// Contact point, world frame, m.
    pub pos: [f64; 3],
}

/// The classified form of one MuJoCo contact (`None` for a geom id out of range).
pub fn classify_contact(
    model: &Model,
    layout: &CellLayout,
    c: &crate::mujoco::Contact,
) -> Option<CellContact> {
    let geom_body = model.geom_bodyid();
    let (&b1, &b2) = (geom_body.get(c.geom1)?, geom_body.get(c.geom2)?);
    let (b1, b2) = (b1.max(0) as usize, b2.max(0) as usize);
    let (o1, o2) = (*layout.owner.get(b1)?, *layout.owner.get(b2)?);
    Some(CellContact {
        kind: classify(o1, o2),
        body1: b1,
        body2: b2,
        owner1: o1,
        owner2: o2,
        dist: c.dist,
        pos: c.pos,
    })
}

/// Appends the classified contacts of the last collision pass to `out`
/// (clearing it first); allocates only when `out` must grow.
pub fn collect(model: &Model, data: &Data, layout: &CellLayout, out: &mut Vec<CellContact>) {
    out.clear();
    out.extend(
        data.contacts()
            .filter_map(|c| classify_contact(model, layout, &c)),
    );
}

#[cfg(test)]
mod tests {
    use super::*;
    use BodyOwner::*;

    #[test]
    fn every_pair_of_owners_has_the_expected_kind_both_ways() {
        let cases = [
            (Arm(0), Arm(1), ContactKind::ArmArm),
            (Gripper(0), Arm(1), ContactKind::ArmArm),
            (Gripper(0), Gripper(1), ContactKind::ArmArm),
            (Arm(0), Arm(0), ContactKind::ArmSelf),
            (Gripper(1), Arm(1), ContactKind::ArmSelf),
            (Arm(1), Environment, ContactKind::ArmEnvironment),
            (Gripper(0), Environment, ContactKind::ArmEnvironment),
            (Gripper(0), Piece(3), ContactKind::GripperPiece),
            (Arm(0), Piece(3), ContactKind::ArmPiece),
            (Piece(0), Piece(1), ContactKind::PiecePiece),
            (Piece(2), Environment, ContactKind::PieceEnvironment),
            (
                Environment,
                Environment,
                ContactKind::EnvironmentEnvironment,
            ),
        ];
        for (a, b, kind) in cases {
            assert_eq!(classify(a, b), kind, "{a:?} {b:?}");
            assert_eq!(classify(b, a), kind, "{b:?} {a:?}");
        }
    }
}
