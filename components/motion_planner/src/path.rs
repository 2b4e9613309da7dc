//! Joint-space transfers between two configurations: the straight joint line
//! when it is clear of the environment, otherwise an RRT-Connect path
//! ([`crate::rrt`]), time-parameterised ([`crate::time_param`]).
//!
//! An RRT path is executed waypoint to waypoint, each piece the time-optimal
//! rest-to-rest motion along its straight line (after shortcutting there are
//! only a few). A transfer is computed for an *unordered* pair of
//! configurations and played backwards for the other direction, so `a → b` and
//! `b → a` take exactly the same time.

use crate::clearance::{Checker, Scene};
use crate::config::PlannerConfig;
use crate::error::Result;
use crate::rrt::rrt_connect;
use crate::time_param::{line, Limits};
use tma_cell::trajectory::JointTrajectory;
use tma_cell::{Arm, Cell, JointVector};

/// FK samples per straight piece for the TCP path length.
const LENGTH_SAMPLES: usize = 16;

/// A planned transfer from `from` to `to`.
#[derive(Clone, Debug)]
pub struct Transfer {
    /// Joint waypoints, `from` first, `to` last (two when the direct line is clear).
    pub waypoints: Vec<JointVector>,
    /// The timed motion, from t = 0, rest to rest.
    pub trajectory: JointTrajectory,
    /// Length of the TCP's path, m (FK sampled along each straight piece).
    pub tcp_length_m: f64,
    /// Whether RRT-Connect was needed.
    pub sampled: bool,
}

/// Plans the transfer `from → to` for `arm`, clear of `scene`.
pub fn plan_transfer(
    cell: &Cell,
    arm: &Arm,
    from: &JointVector,
    to: &JointVector,
    scene: &Scene,
    limits: &Limits,
    cfg: &PlannerConfig,
) -> Result<Transfer> {
    let checker = Checker::with_scene(cell, arm, scene);
    let (waypoints, sampled) = match checker.segment(from, to) {
        Ok(()) => (vec![*from, *to], false),
        Err(direct) => {
            let lower = arm.model.joints.each_ref().map(|j| j.lower);
            let upper = arm.model.joints.each_ref().map(|j| j.upper);
            checker.clearance(from)?;
            checker.clearance(to).map_err(|_| direct)?;
            (rrt_connect(&checker, &lower, &upper, from, to, cfg)?, true)
        }
    };
    let mut trajectory = JointTrajectory::hold(*from, 0.0);
    for w in waypoints.windows(2) {
        trajectory = trajectory.then(&line(&w[0], &w[1], limits));
    }
    let tcp_length_m = tcp_length(arm, &waypoints);
    Ok(Transfer {
        waypoints,
        trajectory,
        tcp_length_m,
        sampled,
    })
}

/// Length of the TCP path along the joint polyline `path`, m.
pub fn tcp_length(arm: &Arm, path: &[JointVector]) -> f64 {
    let mut total = 0.0;
    for w in path.windows(2) {
        let mut prev = arm.fk_tcp(&w[0]).p;
        for i in 1..=LENGTH_SAMPLES {
            let s = i as f64 / LENGTH_SAMPLES as f64;
            let q: JointVector = std::array::from_fn(|k| w[0][k] + s * (w[1][k] - w[0][k]));
            let p = arm.fk_tcp(&q).p;
            total += (p - prev).norm();
            prev = p;
        }
    }
    total
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::test_cell::{cell, cell_with_post, SWEEP};

    #[test]
    fn direct_when_clear_sampled_around_a_post() {
        let c = cell();
        let arm = &c.arms[0];
        let l = Limits::of(c, arm);
        let (a, b) = SWEEP;
        let cfg = PlannerConfig {
            rrt_time_limit_s: 5.0,
            ..PlannerConfig::from_cell(c)
        };
        let direct =
            plan_transfer(c, arm, &a, &b, &Scene::default(), &l, &cfg).map_err(|e| e.to_string());
        assert!(
            matches!(&direct, Ok(t) if !t.sampled && t.waypoints.len() == 2),
            "{direct:?}"
        );
        let around = plan_transfer(
            cell_with_post(),
            &cell_with_post().arms[0],
            &a,
            &b,
            &Scene::default(),
            &l,
            &cfg,
        )
        .map_err(|e| e.to_string());
        let Ok(around) = around else {
            panic!("{around:?}")
        };
        assert!(around.sampled && around.waypoints.len() >= 3);
        assert_eq!((around.trajectory.start(), around.trajectory.end()), (a, b));
        if let Ok(d) = direct {
            assert!(around.trajectory.duration() > d.trajectory.duration());
            // The TCP swings on a circle of radius > 0.3 m through 1.8 rad.
            assert!(d.tcp_length_m > 0.5, "{}", d.tcp_length_m);
        }
    }
}
