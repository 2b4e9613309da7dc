//! [`Motion`]: one motion a motion planner is asked for, the in-process form
//! of `tma.motion_segment_t` — the motion planner plans it
//! (`tma-motion-planner`), the global motion planner asks for it, in process
//! or on `TMA_PLAN_REQUEST_<ARM>`.
//!
//! [`motion_segment`] and [`motion_from_segment`] convert both ways; whether a
//! joint target lies inside the arm's limits is the planner's check.

use crate::convert::{frame_from_pose, pose_from_frame, FieldError};
use tma_cell::{Frame, JointVector};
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

/// The `motion_segment_t` asking for `motion`; `piece_id` is the bus id of
/// the piece it handles (`-1`: none). A place carries the piece.
pub fn motion_segment(motion: &Motion, piece_id: i32) -> tma::MotionSegment {
    let (kind, target, target_q, carrying) = match motion {
        Motion::ToPick(f) => (
            tma::MotionSegment::KIND_TO_PICK,
            pose_from_frame(f),
            [0.0; 7],
            false,
        ),
        Motion::ToPlace(f) => (
            tma::MotionSegment::KIND_TO_PLACE,
            pose_from_frame(f),
            [0.0; 7],
            true,
        ),
        Motion::ToHome => (tma::MotionSegment::KIND_TO_HOME, IDENTITY, [0.0; 7], false),
        Motion::ToJoints(q) => (tma::MotionSegment::KIND_TO_JOINTS, IDENTITY, *q, false),
    };
    tma::MotionSegment {
        kind,
        piece_id,
        target,
        target_q,
        carrying,
    }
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
            let s = motion_segment(&m, piece);
            assert_eq!(s.piece_id, piece);
            assert_eq!(s.carrying, matches!(m, Motion::ToPlace(_)));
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
        let mut s = motion_segment(&Motion::ToJoints([0.0; 7]), -1);
        s.target_q[4] = f64::INFINITY;
        let e = motion_from_segment(&s, "segments[1]").unwrap_err();
        assert_eq!(
            e.to_string(),
            "field `segments[1].target_q[4]`: not finite (inf)"
        );
        s.kind = 9;
        let e = motion_from_segment(&s, "segments[1]").unwrap_err();
        assert_eq!(e.field, "segments[1].kind");
        let mut s = motion_segment(&Motion::ToPick(top_down(0.0, 0.0, 0.0, 0.0)), 1);
        s.target.quaternion = [0.5; 4];
        s.target.quaternion[0] = 2.0;
        let e = motion_from_segment(&s, "segments[0]").unwrap_err();
        assert_eq!(e.field, "segments[0].target.quaternion");
    }
}
