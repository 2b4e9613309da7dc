//! A plan against the pieces lying on the table, with the plan's exact
//! times: each piece lies at its pick until the arm that handles it closes
//! its gripper on it, and at its place from the moment that arm opens it
//! (the gripper events of the timelines). Both arms, their grippers and
//! carried pieces are checked against every piece lying there, the arm that
//! picks or places it included (but for its gripper in the piece's column,
//! where the motion planner checked the descend), with the cell's guarantee
//! ([`tma_cell::Cell::check_trajectory_pieces`]).

use crate::plan::motion::GripperAction;
use crate::plan::timeline::ArmTimeline;
use tma_cell::trajectory_pair::ArmMotion;
use tma_cell::trajectory_pieces::{PieceContact, PieceWindow};
use tma_cell::Cell;

/// Shortest step of the check, s (as the pair check's).
const MIN_STEP_S: f64 = 1e-4;

/// When each piece of the task lies where, from both timelines' gripper events.
pub fn piece_windows(arms: &[ArmTimeline; 2]) -> Vec<PieceWindow> {
    let mut out = Vec::new();
    for a in arms {
        let Some(own) = a.table.per_arm.get(a.index) else {
            continue;
        };
        for p in own {
            let at = |action: GripperAction| {
                a.gripper
                    .iter()
                    .find(|e| e.piece == p.id && e.action == action)
                    .map(|e| e.time_s)
            };
            let closed = at(GripperAction::Close).unwrap_or(f64::INFINITY);
            out.push(PieceWindow {
                piece: p.pick,
                from: 0.0,
                to: closed,
                handled_by: Some(a.index),
            });
            if let Some(opened) = at(GripperAction::Open) {
                out.push(PieceWindow {
                    piece: p.place,
                    from: opened,
                    to: f64::INFINITY,
                    handled_by: Some(a.index),
                });
            }
        }
    }
    out
}

/// The first contact of either arm with a piece lying on the table (arm
/// name and contact), or the closest approach when there is none.
pub fn check_pieces(
    cell: &Cell,
    arms: &[ArmTimeline; 2],
) -> Result<Option<PieceContact>, (String, PieceContact)> {
    let windows = piece_windows(arms);
    let mut closest: Option<PieceContact> = None;
    for a in arms {
        let trajectory = a.trajectory();
        let carrying = a.carrying();
        let m = ArmMotion {
            arm: &cell.arms[a.index],
            trajectory: &trajectory,
            carrying: &carrying,
            piece: cell.carried_piece(),
        };
        let rep = cell.check_trajectory_pieces(&m, &windows, MIN_STEP_S);
        if let Some(c) = rep.contact {
            return Err((a.arm.clone(), c));
        }
        if let Some(c) = rep.closest {
            if closest.as_ref().is_none_or(|b| c.distance < b.distance) {
                closest = Some(c);
            }
        }
    }
    Ok(closest)
}
