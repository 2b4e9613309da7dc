//! A piece's grasp pose on the bus (`piece_t.pick` / `.place`, a top-down
//! TCP pose at the cell's grasp height) back to where the piece lies:
//! [`planar_grasp`], the one reading the global motion planner and the sim
//! bridge share, with their common tolerances.

use crate::convert::{frame_from_pose, FieldError};
use tma_cell::simple_round::PlanarPose;
use tma_cell::Cell;
use tma_lcmtypes::tma;

/// How far a grasp's height may be from the cell's grasp height, m.
pub const HEIGHT_TOLERANCE_M: f64 = 0.01;
/// How far a grasp's approach axis may be from straight down, rad.
pub const TILT_TOLERANCE_RAD: f64 = 0.02;

/// The planar pose (x, y, yaw) of a top-down grasp pose; `field` names it in
/// errors (`pieces[1].pick` → `pieces[1].pick.orientation`).
pub fn planar_grasp(cell: &Cell, p: &tma::Pose, field: &str) -> Result<PlanarPose, FieldError> {
    let frame = frame_from_pose(p, field)?;
    // The tool's approach axis (third column) must point down; yaw from the first column.
    let tilt = (-frame.r[(2, 2)]).clamp(-1.0, 1.0).acos();
    if tilt > TILT_TOLERANCE_RAD {
        return Err(FieldError::new(
            format!("{field}.orientation"),
            format!(
                "the gripper must point straight down; it is tilted {:.1}° from it",
                tilt.to_degrees()
            ),
        ));
    }
    let expected = cell.grasp_pose(0.0, 0.0, 0.0).p.z;
    if (p.position[2] - expected).abs() > HEIGHT_TOLERANCE_M {
        return Err(FieldError::new(
            format!("{field}.position[2]"),
            format!(
                "{:.4} m is not the cell's grasp height {expected:.4} m (±{HEIGHT_TOLERANCE_M} m)",
                p.position[2]
            ),
        ));
    }
    Ok(PlanarPose {
        x: p.position[0],
        y: p.position[1],
        yaw: frame.r[(1, 0)].atan2(frame.r[(0, 0)]),
    })
}
