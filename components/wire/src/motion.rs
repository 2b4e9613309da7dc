//! [`Motion`]: one motion a motion planner is asked for, the in-process form
//! of `tma.motion_segment_t` — the motion planner plans it
//! (`tma-motion-planner`), the global motion planner asks for it, in process
//! or on `TMA_PLAN_REQUEST_<ARM>`.
//!
//! [`motion_segment`] and [`motion_from_segment`] / [`scene_from_segment`]
//! convert both ways (the scene: the pieces on the table, whether it carries); whether a
//! joint target lies inside the arm's limits is the planner's check.

use crate::convert::{frame_from_pose, pose_from_frame, FieldError};
use tma_cell::table_pieces::Scene;
use tma_cell::{Frame, JointVector, TablePiece};
use tma_lcmtypes::tma;

/// One motion to plan (a segment of a plan request).
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Motion {
    /// To the grasp pose of a piece, ending after the grasp dwell.
    ToPick(Frame),
    /// To the place pose of a piece, ending after the release dwell.
    ToPlace(Frame),
    /// To the arm's home configuration.
    ToHome,
    /// To a joint configuration, rad.
    ToJoints(JointVector),
}

/// The pose a segment without a TCP target carries (home, joints).
const IDENTITY: tma::Pose = tma::Pose {
    position: [0.0; 3],
    quaternion: [1.0, 0.0, 0.0, 0.0],
};

/// The `motion_segment_t` asking for `motion` in `scene` (the pieces on the
/// table and whether the gripper carries one); `piece_id` is the bus id of
/// the piece it handles (`-1`: none).
pub fn motion_segment(motion: &Motion, piece_id: i32, scene: &Scene) -> tma::MotionSegment {
    let (kind, target, target_q) = match motion {
        Motion::ToPick(f) => (
            tma::MotionSegment::KIND_TO_PICK,
            pose_from_frame(f),
            [0.0; 7],
        ),
        Motion::ToPlace(f) => (
            tma::MotionSegment::KIND_TO_PLACE,
            pose_from_frame(f),
            [0.0; 7],
        ),
        Motion::ToHome => (tma::MotionSegment::KIND_TO_HOME, IDENTITY, [0.0; 7]),
        Motion::ToJoints(q) => (tma::MotionSegment::KIND_TO_JOINTS, IDENTITY, *q),
    };
    let obstacles: Vec<tma::Obstacle> = scene
        .pieces
        .iter()
        .map(|p| tma::Obstacle {
            piece_id: p.id,
            pose: pose_from_frame(&p.frame),
        })
        .collect();
    tma::MotionSegment {
        kind,
        piece_id,
        target,
        target_q,
        carrying: scene.carrying,
        num_obstacles: obstacles.len() as i32,
        obstacles,
    }
}

/// The scene of a `motion_segment_t`: its obstacles (each pose a valid
/// frame) and whether it carries; `field` names the segment in errors.
pub fn scene_from_segment(s: &tma::MotionSegment, field: &str) -> Result<Scene, FieldError> {
    let mut pieces = Vec::with_capacity(s.obstacles.len());
    for (i, o) in s.obstacles.iter().enumerate() {
        let frame = frame_from_pose(&o.pose, &format!("{field}.obstacles[{i}].pose"))?;
        if frame.p.iter().any(|x| x.abs() > 10.0) {
            return Err(FieldError::new(
                format!("{field}.obstacles[{i}].pose.position"),
                format!(
                    "{:?} is beyond ±10 m of the cell's origin",
                    frame.p.as_slice()
                ),
            ));
        }
        pieces.push(TablePiece {
            id: o.piece_id,
            frame,
        });
    }
    Ok(Scene {
        pieces,
        carrying: s.carrying,
    })
}

/// The motion a `motion_segment_t` asks for: its kind, and its target pose
/// or (finite) joint target; `field` names the segment in errors (`segments[2]`).
pub fn motion_from_segment(s: &tma::MotionSegment, field: &str) -> Result<Motion, FieldError> {
    let target = || frame_from_pose(&s.target, &format!("{field}.target"));
    Ok(match s.kind {
        tma::MotionSegment::KIND_TO_PICK => Motion::ToPick(target()?),
        tma::MotionSegment::KIND_TO_PLACE => Motion::ToPlace(target()?),
        tma::MotionSegment::KIND_TO_HOME => Motion::ToHome,
        tma::MotionSegment::KIND_TO_JOINTS => {
            for (i, x) in s.target_q.iter().enumerate() {
                if !x.is_finite() {
                    return Err(FieldError::new(
                        format!("{field}.target_q[{i}]"),
                        format!("not finite ({x})"),
                    ));
                }
            }
            Motion::ToJoints(s.target_q)
        }
        k => {
            return Err(FieldError::new(
                format!("{field}.kind"),
                format!(
                    "unknown kind {k} (expected 0 to pick, 1 to place, 2 to home, 3 to joints)"
                ),
            ))
        }
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use tma_cell::top_down;

    #[test]
    fn every_motion_round_trips_through_its_segment() {
        let pick = top_down(0.1, 0.2, 0.3, 0.4);
        let place = top_down(-0.1, 0.5, 0.3, -2.0);
        let q = [0.1, -0.2, 0.3, -0.4, 0.5, -0.6, 0.7];
        for (m, piece) in [
            (Motion::ToPick(pick), 3),
            (Motion::ToPlace(place), 3),
            (Motion::ToHome, -1),
            (Motion::ToJoints(q), -1),
        ] {
            let scene = Scene {
                pieces: vec![TablePiece {
                    id: 4,
                    frame: top_down(0.2, -0.1, 0.03, 1.0),
                }],
                carrying: matches!(m, Motion::ToPlace(_)),
            };
            let s = motion_segment(&m, piece, &scene);
            assert_eq!(s.piece_id, piece);
            let back = scene_from_segment(&s, "segments[0]").expect("scene converts back");
            assert_eq!(back.carrying, scene.carrying);
            assert_eq!(back.pieces.len(), 1);
            assert_eq!(back.pieces[0].id, 4);
            assert!((back.pieces[0].frame.p - scene.pieces[0].frame.p).norm() < 1e-15);
            let back = motion_from_segment(&s, "segments[0]").expect("converts back");
            match (m, back) {
                (Motion::ToPick(a), Motion::ToPick(b))
                | (Motion::ToPlace(a), Motion::ToPlace(b)) => {
                    assert!((a.r - b.r).norm() < 1e-12 && (a.p - b.p).norm() < 1e-15)
                }
                (a, b) => assert_eq!(a, b),
            }
        }
    }

    #[test]
    fn a_bad_segment_names_its_field() {
        let mut s = motion_segment(&Motion::ToJoints([0.0; 7]), -1, &Scene::default());
        s.target_q[4] = f64::INFINITY;
        let e = motion_from_segment(&s, "segments[1]").unwrap_err();
        assert_eq!(
            e.to_string(),
            "field `segments[1].target_q[4]`: not finite (inf)"
        );
        s.kind = 9;
        let e = motion_from_segment(&s, "segments[1]").unwrap_err();
        assert_eq!(e.field, "segments[1].kind");
        let scene = Scene {
            pieces: vec![TablePiece {
                id: 1,
                frame: top_down(0.0, 11.0, 0.0, 0.0),
            }],
            carrying: false,
        };
        let mut s = motion_segment(&Motion::ToPick(top_down(0.0, 0.0, 0.0, 0.0)), 1, &scene);
        let e = scene_from_segment(&s, "segments[0]").unwrap_err();
        assert_eq!(e.field, "segments[0].obstacles[0].pose.position");
        s.obstacles[0].pose.quaternion = [f64::NAN; 4];
        let e = scene_from_segment(&s, "segments[0]").unwrap_err();
        assert_eq!(e.field, "segments[0].obstacles[0].pose.quaternion[0]");
        s.target.quaternion = [0.5; 4];
        s.target.quaternion[0] = 2.0;
        let e = motion_from_segment(&s, "segments[0]").unwrap_err();
        assert_eq!(e.field, "segments[0].target.quaternion");
    }
}
