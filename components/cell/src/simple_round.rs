//! A simple pick-and-place round for one arm: joint-space point-to-point moves
//! through IK waypoints, each a single cubic that starts and ends at rest.
//!
//! This is not the motion planner (which lives in `tma-motion-planner`); it is
//! the reference motion this crate uses for its own benchmarks and calibration,
//! and a baseline others may compare with. The cubic `q0 + Δ·(3s² − 2s³)` is
//! exactly one [`JointTrajectory`] Hermite segment with zero end velocities; its
//! duration is the shortest for which every joint respects the scaled velocity
//! (peak 1.5·Δ/T) and acceleration (peak 6·Δ/T²) limits.

use crate::arm_model::{JointVector, DOF};
use crate::cell::{Arm, Cell};
use crate::error::{CellError, Result};
use crate::frame::Frame;
use crate::trajectory::{JointTrajectory, TrajectorySample};

/// A planar piece pose: position on the table and yaw.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct PlanarPose {
    /// x, m (world).
    pub x: f64,
    /// y, m (world).
    pub y: f64,
    /// Yaw about z, rad.
    pub yaw: f64,
}

/// One arm's round: home → pick → place → home, with the carrying interval.
#[derive(Clone, Debug)]
pub struct Round {
    /// The motion, from t = 0.
    pub trajectory: JointTrajectory,
    /// When the piece is held, s.
    pub carrying: (f64, f64),
}

impl Arm {
    /// Rest-to-rest cubic from `q0` to `q1` within `scaling` × the URDF velocity
    /// and acceleration limits.
    pub fn point_to_point(
        &self,
        q0: &JointVector,
        q1: &JointVector,
        vel_scaling: f64,
        acc_scaling: f64,
    ) -> JointTrajectory {
        let mut t: f64 = 0.0;
        for k in 0..DOF {
            let d = (q1[k] - q0[k]).abs();
            let j = &self.model.joints[k];
            t = t
                .max(1.5 * d / (j.velocity * vel_scaling))
                .max((6.0 * d / (j.acceleration * acc_scaling)).sqrt());
        }
        if t <= 0.0 {
            return JointTrajectory::hold(*q0, 0.0);
        }
        let rest = [0.0; DOF];
        let samples = vec![
            TrajectorySample {
                t: 0.0,
                q: *q0,
                qd: rest,
            },
            TrajectorySample {
                t,
                q: *q1,
                qd: rest,
            },
        ];
        JointTrajectory::new(samples).unwrap_or_else(|_| JointTrajectory::hold(*q0, 0.0))
    }

    /// Joint angles reaching the world TCP pose `tcp` nearest `seed`, clear of the
    /// environment and of self-collision.
    pub fn solve(&self, cell: &Cell, tcp: &Frame, seed: &JointVector) -> Result<JointVector> {
        cell.reach(self, tcp, seed)
            .map(|s| s.q)
            .map_err(|why| CellError::InvalidScenario {
                file: "<round>".into(),
                message: format!(
                    "arm `{}` cannot reach ({:.3}, {:.3}, {:.3}): {why}",
                    self.name, tcp.p.x, tcp.p.y, tcp.p.z
                ),
            })
    }
}

impl Cell {
    /// The reference round of `arm` for a piece from `pick` to `place`: home,
    /// above pick, pick, above pick, above place, place, above place, home; the
    /// piece is carried from the pick to the place waypoint.
    pub fn simple_round(&self, arm: &Arm, pick: &PlanarPose, place: &PlanarPose) -> Result<Round> {
        let (vs, acc) = (
            self.config.velocity_scaling,
            self.config.acceleration_scaling,
        );
        let home = arm.home;
        let above_pick = arm.solve(self, &self.approach_pose(pick.x, pick.y, pick.yaw), &home)?;
        let at_pick = arm.solve(
            self,
            &self.grasp_pose(pick.x, pick.y, pick.yaw),
            &above_pick,
        )?;
        let above_place = arm.solve(
            self,
            &self.approach_pose(place.x, place.y, place.yaw),
            &above_pick,
        )?;
        let at_place = arm.solve(
            self,
            &self.grasp_pose(place.x, place.y, place.yaw),
            &above_place,
        )?;
        let way = [
            home,
            above_pick,
            at_pick,
            above_pick,
            above_place,
            at_place,
            above_place,
            home,
        ];
        let mut traj = JointTrajectory::hold(home, 0.0);
        let mut carry = (0.0, 0.0);
        for (i, w) in way.windows(2).enumerate() {
            if i == 2 {
                carry.0 = traj.end_time();
            }
            if i == 5 {
                carry.1 = traj.end_time();
            }
            traj = traj.then(&arm.point_to_point(&w[0], &w[1], vs, acc));
        }
        Ok(Round {
            trajectory: traj,
            carrying: carry,
        })
    }
}
