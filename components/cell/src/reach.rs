//! Reachability: an IK solution within joint limits that is clear of the
//! environment (by `safety.environment_margin_m`) and of self-collision.
//!
//! [`Cell::reach`] answers for one world TCP pose (nearest solution to a seed);
//! [`Cell::reach_piece`] for a piece's pick or place pose, over the grasp yaws
//! the piece's symmetry allows (a square box: four).

use crate::arm_model::JointVector;
use crate::cell::{Arm, Cell};
use crate::collision::Contact;
use crate::frame::Frame;
use crate::ik::{joint_distance, IkFailure, IkSolution};
use crate::simple_round::PlanarPose;
use std::f64::consts::PI;

/// Why an arm cannot take a pose.
#[derive(Clone, Debug, PartialEq)]
pub enum Unreachable {
    /// No IK solution (out of reach or joint limits).
    Ik(IkFailure),
    /// Every solution within limits collides; the contact of the one nearest the seed.
    Collision(Contact),
}

impl std::fmt::Display for Unreachable {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Unreachable::Ik(e) => e.fmt(f),
            Unreachable::Collision(c) => {
                write!(
                    f,
                    "every IK solution collides ({} with {}, {:.3} m)",
                    c.link_a, c.link_b, c.distance
                )
            }
        }
    }
}

/// Arm-angle steps tried when the nearest solution collides.
const FALLBACK_STEPS: usize = 36;

impl Cell {
    /// The collision-free IK solution for world TCP pose `tcp` nearest `seed`.
    pub fn reach(
        &self,
        arm: &Arm,
        tcp: &Frame,
        seed: &JointVector,
    ) -> Result<IkSolution, Unreachable> {
        let local = arm.base.inverse().compose(tcp);
        let first = arm
            .model
            .ik_nearest(&local, seed)
            .map_err(Unreachable::Ik)?;
        let contact = match self.check_static(arm, &first.q, None) {
            Ok(()) => return Ok(first),
            Err(c) => c,
        };
        let mut all = arm
            .model
            .ik_all(&local, FALLBACK_STEPS, seed)
            .map_err(Unreachable::Ik)?;
        all.sort_by(|a, b| joint_distance(&a.q, seed).total_cmp(&joint_distance(&b.q, seed)));
        all.into_iter()
            .find(|s| self.check_static(arm, &s.q, None).is_ok())
            .ok_or(Unreachable::Collision(contact))
    }

    /// Whether `arm` reaches world TCP pose `tcp` (from its home as seed).
    pub fn reachable(&self, arm: &Arm, tcp: &Frame) -> bool {
        self.reach(arm, tcp, &arm.home).is_ok()
    }

    /// How many yaws over a full turn this cell's piece looks the same at: 4
    /// for a square footprint (a quarter turn maps it onto itself), else 2 (a
    /// box after half a turn). The grasp ([`Cell::grasp_yaws`]) and the judge
    /// of a placed piece (`tma run`, `tma experiment --mujoco`) both use it.
    pub fn piece_symmetry(&self) -> usize {
        let size = self.piece_size();
        if (size.x - size.y).abs() < 1e-9 {
            4
        } else {
            2
        }
    }

    /// The grasp yaws equivalent to `yaw` for this cell's pieces
    /// ([`Cell::piece_symmetry`]): a box is the same after half a turn, a
    /// square-footprint box after a quarter turn.
    pub fn grasp_yaws(&self, yaw: f64) -> Vec<f64> {
        let n = self.piece_symmetry();
        (0..n)
            .map(|k| (yaw + k as f64 * 2.0 * PI / n as f64 + PI).rem_euclid(2.0 * PI) - PI)
            .collect()
    }

    /// Reaches the grasp pose of a piece lying at `pose` and its approach pose
    /// above, over the piece's symmetric grasp yaws ([`Cell::grasp_yaws`]),
    /// returning the grasp solution nearest `seed` and the yaw used.
    pub fn reach_piece(
        &self,
        arm: &Arm,
        pose: &PlanarPose,
        seed: &JointVector,
    ) -> Result<(IkSolution, f64), Unreachable> {
        let mut first_err = None;
        let mut best: Option<(f64, IkSolution, f64)> = None;
        for yaw in self.grasp_yaws(pose.yaw) {
            let attempt = self
                .reach(arm, &self.approach_pose(pose.x, pose.y, yaw), seed)
                .and_then(|above| self.reach(arm, &self.grasp_pose(pose.x, pose.y, yaw), &above.q));
            match attempt {
                Ok(s) => {
                    let d = joint_distance(&s.q, seed);
                    if best.as_ref().is_none_or(|b| d < b.0) {
                        best = Some((d, s, yaw));
                    }
                }
                Err(e) => {
                    first_err.get_or_insert(e);
                }
            }
        }
        match best {
            Some((_, s, yaw)) => Ok((s, yaw)),
            None => Err(first_err.unwrap_or(Unreachable::Ik(IkFailure::JointLimits))),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::cell::tests::cell;

    #[test]
    fn centre_reachable_by_both_far_side_by_one() {
        let c = cell();
        let centre = PlanarPose {
            x: 0.0,
            y: 0.0,
            yaw: 0.3,
        };
        for arm in &c.arms {
            assert!(
                c.reach_piece(arm, &centre, &arm.home).is_ok(),
                "{} misses the centre",
                arm.name
            );
        }
        // Towards the right end of the pick area only the right arm reaches:
        // it is beyond the left arm's span (the very end, x = 0.3 m at y = 0,
        // is too close to the right shoulder for either).
        let right_end = PlanarPose {
            x: 0.22,
            y: 0.0,
            yaw: 0.0,
        };
        let (Ok(l), Ok(r)) = (c.arm("left"), c.arm("right")) else {
            panic!("arms")
        };
        let miss = c.reach_piece(l, &right_end, &l.home);
        assert!(
            matches!(miss, Err(Unreachable::Ik(IkFailure::OutOfReach { .. }))),
            "{miss:?}"
        );
        assert!(c.reach_piece(r, &right_end, &r.home).is_ok());
    }

    #[test]
    fn centre_slots_are_shared_and_side_slots_belong_to_one_arm() {
        let c = cell();
        let reaches = |slot: &str| -> Vec<bool> {
            let s = c.config.slots.iter().find(|s| s.id == slot).expect("slot");
            let p = PlanarPose {
                x: s.x,
                y: s.y,
                yaw: s.yaw,
            };
            c.arms
                .iter()
                .map(|arm| c.reach_piece(arm, &p, &arm.home).is_ok())
                .collect()
        };
        assert_eq!(reaches("red"), [true, true]);
        assert_eq!(reaches("blue"), [true, true]);
        assert_eq!(reaches("green"), [true, false]);
        assert_eq!(reaches("yellow"), [false, true]);
    }

    #[test]
    fn symmetric_grasps_pick_the_one_nearest_the_seed() {
        let c = cell();
        assert_eq!(c.grasp_yaws(0.1).len(), 4, "square pieces");
        let arm = &c.arms[0];
        let p = PlanarPose {
            x: 0.0,
            y: 0.1,
            yaw: 2.9,
        };
        let Ok((sol, yaw)) = c.reach_piece(arm, &p, &arm.home) else {
            panic!("unreachable")
        };
        // Whatever yaw is used, joint 7 turns at most about 45° plus the arm's own turn.
        assert!(
            (sol.q[6] - arm.home[6]).abs() < 100f64.to_radians(),
            "q7 {} for yaw {yaw}",
            sol.q[6]
        );
        assert!(c.grasp_yaws(2.9).iter().any(|y| (y - yaw).abs() < 1e-12));
    }

    #[test]
    fn a_pose_inside_the_table_collides() {
        let c = cell();
        let arm = &c.arms[0];
        let sunk = crate::cell::top_down(0.0, 0.0, -0.02, 0.0);
        let r = c.reach(arm, &sunk, &arm.home);
        assert!(
            matches!(&r, Err(Unreachable::Collision(k)) if k.link_b == "table"),
            "{r:?}"
        );
        assert!(r
            .err()
            .map(|e| e.to_string())
            .unwrap_or_default()
            .contains("collides"));
    }
}
