//! One arm's trajectory against the pieces lying on the table, each for a
//! window of time ([`PieceWindow`]): links, gripper and carried piece (as
//! its box), by the cell's piece margin ([`Cell::piece_margin`]).
//!
//! Conservative advancement as in the pair check ([`crate::trajectory_pair`]):
//! at time t the exact distance `d` from the arm to the pieces lying there is
//! computed, and no point of the arm moves faster than its point-speed bound
//! `V` over the step, so the check jumps to `t + (d − margin) / V`; steps are
//! never shorter than `min_step` and never cross the start of a window or of
//! a carrying interval (a piece appears there and is sampled).
//!
//! The arm that picks or places a piece ([`PieceWindow::handled_by`]) has its
//! gripper (palm, fingers) exempt from that piece while its TCP is in the
//! piece's column (within [`COLUMN_RADIUS_M`] of its vertical axis, below the
//! approach height): there its open fingers descend around the piece, 5 mm
//! from it by design, which the motion planner checks exactly on the
//! descend's path; checked here, those millimetres would cost thousands of
//! steps per grasp. The rest of that arm, and the other arm, are checked
//! against it throughout.

use crate::arm_model::FrameId;
use crate::arm_shapes::ArmShapes;
use crate::cell::Cell;
use crate::environment::{box_box_distance, capsule_box_distance, face_bound, Obstacle};
use crate::frame::Frame;
use crate::table_pieces::TablePiece;
use crate::trajectory_pair::{safe_step, speed_buckets, ArmMotion};

/// Horizontal distance from a piece's axis within which the TCP of the arm
/// handling it is grasping or releasing it, m.
pub const COLUMN_RADIUS_M: f64 = 0.02;

/// Beyond this clearance over the margin a lower bound stands for the
/// distance (it only sets the step), m.
const NEAR_M: f64 = 0.02;

/// A piece lying on the table from `from` to just before `to` (s, plan
/// time): at `to` the arm holding it has it, and the held piece is checked
/// on `[start, end)` of its carrying intervals, so a piece is never both.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PieceWindow {
    /// The piece and where it lies.
    pub piece: TablePiece,
    /// When it is there, s.
    pub from: f64,
    /// Until when, s (`f64::INFINITY`: to the end).
    pub to: f64,
    /// The arm (cell index) that picks or places it: its gripper is exempt
    /// in the piece's column.
    pub handled_by: Option<usize>,
}

/// The nearest piece at one time.
#[derive(Clone, Debug, PartialEq)]
pub struct PieceContact {
    /// Time, s.
    pub time: f64,
    /// Distance, m.
    pub distance: f64,
    /// The arm's link (URDF name or `carried_piece`).
    pub link: String,
    /// The piece's id.
    pub piece: i32,
}

/// Result of [`Cell::check_trajectory_pieces`].
#[derive(Clone, Debug, PartialEq)]
pub struct PieceReport {
    /// The first time the clearance fell to or below the margin, if it did.
    pub contact: Option<PieceContact>,
    /// The smallest distance seen, exact within 2 cm of the margin, a lower
    /// bound beyond (`None`: no piece ever lay on the table).
    pub closest: Option<PieceContact>,
    /// States evaluated.
    pub steps: usize,
}

impl Cell {
    /// Checks `m` against the pieces of `windows` (see the module docs); stops
    /// at the first contact.
    pub fn check_trajectory_pieces(
        &self,
        m: &ArmMotion,
        windows: &[PieceWindow],
        min_step: f64,
    ) -> PieceReport {
        let margin = self.piece_margin();
        // Past its end the arm holds still: pieces appearing later are sampled too.
        let end = windows
            .iter()
            .map(|w| w.from)
            .filter(|t| t.is_finite())
            .fold(m.trajectory.end_time().max(0.0), f64::max);
        const BUCKET: f64 = 0.05;
        let buckets = ((end / BUCKET).ceil() as usize).max(1) + 1;
        let speeds = speed_buckets(m, BUCKET, buckets);
        let speed = |t0: f64, t1: f64| {
            let i0 = ((t0 / BUCKET).floor().max(0.0) as usize).min(buckets - 1);
            let i1 = ((t1 / BUCKET).floor().max(0.0) as usize).min(buckets - 1);
            (i0..=i1).map(|i| speeds[i]).fold(0.0, f64::max)
        };
        let half = self.piece_size() * 0.5;
        let column_top = self.table_top() + half.z + self.config.approach_height + 0.01;
        let boxes: Vec<(Frame, Obstacle)> = windows
            .iter()
            .map(|w| (w.piece.frame.inverse(), self.piece_obstacle(&w.piece)))
            .collect();
        let mut breaks: Vec<f64> = windows
            .iter()
            .map(|w| w.from)
            .chain(m.carrying.iter().map(|c| c.0))
            .filter(|t| t.is_finite() && *t > 0.0)
            .collect();
        breaks.sort_by(f64::total_cmp);
        let nearest = |t: f64| -> Option<PieceContact> {
            let q = m.trajectory.position(t);
            let held = m
                .carrying
                .iter()
                .any(|(a, b)| (*a..*b).contains(&t))
                .then_some(m.piece);
            let s: ArmShapes = m.arm.shapes(&q, held.as_ref());
            let mut best: Option<PieceContact> = None;
            let tcp = m.arm.fk_tcp(&q);
            for (w, (inv, o)) in windows.iter().zip(&boxes) {
                if t < w.from || t >= w.to {
                    continue;
                }
                let axis = (tcp.p.xy() - w.piece.frame.p.xy()).norm();
                let exempt = w.handled_by == Some(m.arm.index)
                    && axis <= COLUMN_RADIUS_M
                    && tcp.p.z <= column_top;
                for c in 0..s.len {
                    if exempt && s.frames[c] >= FrameId::PALM && !(s.carrying && c + 1 == s.len) {
                        continue;
                    }
                    // A cheap lower bound first (exact above the piece); the
                    // exact distance only near it. The carried piece as its box
                    // (its capsule covers the corners and reaches 3.5 cm below it).
                    let bound = face_bound(inv, &half, &s.capsules[c]);
                    let d = if bound > margin + NEAR_M {
                        bound
                    } else if s.carrying && c + 1 == s.len {
                        box_box_distance(&tcp, &half, o)
                    } else {
                        capsule_box_distance(&s.capsules[c], o)
                    };
                    if best.as_ref().is_none_or(|b| d < b.distance) {
                        best = Some(PieceContact {
                            time: t,
                            distance: d,
                            link: s.link_name(&m.arm.model, c).to_string(),
                            piece: w.piece.id,
                        });
                    }
                }
            }
            best
        };
        let mut t = 0.0;
        let mut steps = 0;
        let mut closest: Option<PieceContact> = None;
        loop {
            let here = nearest(t);
            steps += 1;
            let gap = here.as_ref().map_or(f64::INFINITY, |h| h.distance - margin);
            if let Some(h) = here {
                if closest.as_ref().is_none_or(|c| h.distance < c.distance) {
                    closest = Some(h.clone());
                }
                if h.distance <= margin {
                    return PieceReport {
                        contact: Some(h),
                        closest,
                        steps,
                    };
                }
            }
            if t >= end {
                break;
            }
            let next_break = breaks.iter().copied().find(|b| *b > t).unwrap_or(end);
            let mut dt = if gap.is_finite() {
                safe_step(gap, t, end, min_step, &speed).max(min_step)
            } else {
                end - t
            };
            dt = dt.min(next_break - t).max(1e-9);
            t = (t + dt).min(end);
        }
        PieceReport {
            contact: None,
            closest,
            steps,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::cell::tests::cell;

    /// The left arm lowered from home onto a piece, straight down at the
    /// end: the open fingers clear it (in far fewer steps when the gripper is
    /// exempt); a piece 3 cm aside is hit by the gripper, unless its window
    /// has ended; one appearing at the end is sampled.
    #[test]
    fn the_gripper_clears_its_piece_and_hits_one_beside_it() {
        let c = cell();
        let arm = &c.arms[0];
        let (x, y) = (-0.2, 0.0);
        let grasp = c.reach_piece(
            arm,
            &crate::simple_round::PlanarPose { x, y, yaw: 0.0 },
            &arm.home,
        );
        let Ok((_, yaw)) = grasp else {
            panic!("{grasp:?}")
        };
        // Home → above the piece, then straight down in 1 cm IK steps.
        let mut q = arm.home;
        let mut traj = crate::trajectory::JointTrajectory::hold(q, 0.0);
        let h = c.config.approach_height;
        for k in 0..=10 {
            let mut pose = c.grasp_pose(x, y, yaw);
            pose.p.z += h * (1.0 - k as f64 / 10.0);
            let next = c.reach(arm, &pose, &q);
            let Ok(next) = next else { panic!("{next:?}") };
            traj = traj.then(&arm.point_to_point(&q, &next.q, 0.1, 0.1));
            q = next.q;
        }
        let motion = ArmMotion {
            arm,
            trajectory: &traj,
            carrying: &[],
            piece: c.carried_piece(),
        };
        let at = |dx: f64, from: f64, to: f64| PieceWindow {
            piece: TablePiece {
                id: 5,
                frame: c.piece_frame(x + dx, y, yaw),
            },
            from,
            to,
            handled_by: None,
        };
        let own = c.check_trajectory_pieces(&motion, &[at(0.0, 0.0, f64::INFINITY)], 1e-4);
        assert_eq!(own.contact, None);
        let d = own.closest.map_or(0.0, |h| h.distance);
        assert!(d > c.config.environment_margin && d < 0.05, "{d}");
        let beside = c.check_trajectory_pieces(&motion, &[at(0.03, 0.0, f64::INFINITY)], 1e-4);
        let hit = beside.contact.map(|h| (h.piece, h.link));
        assert!(
            hit.as_ref()
                .is_some_and(|(p, l)| *p == 5 && (l.starts_with("finger") || l == "palm")),
            "{hit:?}"
        );
        let gone = c.check_trajectory_pieces(&motion, &[at(0.03, 0.0, 0.5)], 1e-4);
        assert_eq!(gone.contact, None);
        // The arm handling it: exempt in its column, not beside it.
        let handled = PieceWindow {
            handled_by: Some(arm.index),
            ..at(0.0, 0.0, f64::INFINITY)
        };
        let own = c.check_trajectory_pieces(&motion, &[handled], 1e-4);
        assert!(
            own.steps * 4
                < c.check_trajectory_pieces(&motion, &[at(0.0, 0.0, f64::INFINITY)], 1e-4)
                    .steps
        );
        let beside = PieceWindow {
            handled_by: Some(arm.index),
            ..at(0.03, 0.0, f64::INFINITY)
        };
        assert!(c
            .check_trajectory_pieces(&motion, &[beside], 1e-4)
            .contact
            .is_some());
        let late = traj.duration() - 1e-3;
        let appears = c.check_trajectory_pieces(&motion, &[at(0.03, late, f64::INFINITY)], 1e-4);
        assert!(appears.contact.is_some_and(|h| h.time >= late));
    }
}
