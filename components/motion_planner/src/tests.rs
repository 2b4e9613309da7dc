//! Properties of planned trajectories and estimates, on the committed cell.

use crate::benches::four_piece_nodes;
use crate::clearance::Checker;
use crate::planner::{Motion, MotionPlanner, NodeKind, NodeSpec};
use crate::test_cell::{cell, cell_with_post, SWEEP};
use crate::time_param::{peaks, Limits};
use crate::{PlanError, PlannerConfig};
use proptest::prelude::*;
use std::sync::Arc;
use tma_cell::trajectory::JointTrajectory;
use tma_cell::{Arm, Cell, Frame, JointVector, DOF};

fn planner(c: &Cell, arm: &str) -> MotionPlanner {
    match MotionPlanner::new(Arc::new(c.clone()), arm, PlannerConfig::from_cell(c)) {
        Ok(p) => p,
        Err(e) => panic!("{e}"),
    }
}

/// Every invariant a planned trajectory must have; `Err` says which broke.
fn check_trajectory(
    c: &Cell,
    arm: &Arm,
    t: &JointTrajectory,
    start: &JointVector,
) -> Result<(), String> {
    if &t.start() != start {
        return Err(format!("starts at {:?}, not {start:?}", t.start()));
    }
    let l = Limits::of(c, arm);
    let (v, a) = peaks(t);
    for k in 0..DOF {
        if v[k] > l.velocity[k] * (1.0 + 1e-9) || a[k] > l.acceleration[k] * (1.0 + 1e-9) {
            return Err(format!(
                "joint {k}: |qd| {} / {}, |qdd| {} / {}",
                v[k], l.velocity[k], a[k], l.acceleration[k]
            ));
        }
    }
    let s = t.samples();
    if s[0].qd != [0.0; DOF] || s[s.len() - 1].qd != [0.0; DOF] {
        return Err("does not start and end at rest".into());
    }
    let checker = Checker::new(c, arm);
    let n = (t.duration() / 0.01).ceil() as usize;
    for i in 0..=n {
        let time = t.duration() * i as f64 / n.max(1) as f64;
        let (q, qd) = t.sample(time);
        if !arm.model.within_limits(&q) {
            return Err(format!("outside position limits at t = {time}: {q:?}"));
        }
        // Finite-difference acceleration agrees with the exact peaks.
        let h = 1e-4;
        if time > h && time + h < t.duration() {
            let (_, q1) = t.sample(time + h);
            let (_, q0) = t.sample(time - h);
            for k in 0..DOF {
                let acc = (q1[k] - q0[k]) / (2.0 * h);
                if acc.abs() > l.acceleration[k] * 1.01
                    || qd[k].abs() > l.velocity[k] * (1.0 + 1e-9)
                {
                    return Err(format!("joint {k} at t = {time}: qd {} qdd {acc}", qd[k]));
                }
            }
        }
        checker
            .clearance(&q)
            .map_err(|e| format!("at t = {time}: {e}"))?;
    }
    Ok(())
}

/// TCP of `q` at `pose` within 1 mm, pointing the same way (up to the half turn
/// about the TCP axis that a box grasp allows).
fn at_pose(arm: &Arm, q: &JointVector, pose: &Frame) -> Result<(), String> {
    let tcp = arm.fk_tcp(q);
    let (dp, da) = tcp.error_to(pose);
    let (_, da_flip) = tcp.error_to(&pose.rotated_z(std::f64::consts::PI));
    if dp > 1e-3 || da.min(da_flip) > 1e-3 {
        return Err(format!(
            "TCP {dp} m / {} rad from the target",
            da.min(da_flip)
        ));
    }
    Ok(())
}

#[test]
fn pick_and_place_plans_respect_limits_reach_their_targets_and_stay_clear() {
    let c = cell();
    for (name, pick, place) in [
        ("left", (0.02, 0.08, 0.4), (-0.1, 0.4, 0.0)),
        ("right", (0.1, -0.1, -1.0), (0.1, -0.4, 0.0)),
    ] {
        let mut p = planner(c, name);
        let arm = p.arm().clone();
        let (pick, place) = (
            c.grasp_pose(pick.0, pick.1, pick.2),
            c.grasp_pose(place.0, place.1, place.2),
        );
        let plan = p.plan(
            &arm.home,
            &[Motion::ToPick(pick), Motion::ToPlace(place), Motion::ToHome],
        );
        let plan = plan.map_err(|e| e.to_string());
        let Ok(plan) = plan else {
            panic!("{name}: {plan:?}")
        };
        let mut start = arm.home;
        for (i, t) in plan.iter().enumerate() {
            check_trajectory(c, &arm, t, &start)
                .unwrap_or_else(|e| panic!("{name} segment {i}: {e}"));
            start = t.end();
        }
        at_pose(&arm, &plan[0].end(), &pick).unwrap_or_else(|e| panic!("{name} pick: {e}"));
        at_pose(&arm, &plan[1].end(), &place).unwrap_or_else(|e| panic!("{name} place: {e}"));
        assert_eq!(plan[2].end(), arm.home);
        // The end is the analytic IK of the (possibly half-turned) grasp pose.
        let node = p
            .node(&NodeSpec {
                kind: NodeKind::Pick,
                pose: pick,
            })
            .map_err(|e| e.to_string());
        let Ok(node) = node else { panic!("{node:?}") };
        let local = arm.base.inverse().compose(&node.grasp_pose);
        let ik = arm.model.ik_nearest(&local, &plan[0].end()).map(|s| s.q);
        let Ok(ik) = ik else {
            panic!("{name}: no IK at the grasp")
        };
        assert!(
            tma_cell::ik::joint_distance(&ik, &plan[0].end()) < 1e-9,
            "{name}: ends at the IK solution"
        );
        // The descend is a straight vertical line.
        let d = &node.descend;
        for i in 0..=100 {
            let p = arm.fk_tcp(&d.position(d.duration() * i as f64 / 100.0)).p;
            assert!(
                (p - node.grasp_pose.p).xy().norm() < 1e-3,
                "{name}: descend leaves the line at {i}%"
            );
        }
        // The gripper dwells at the pick: the last 0.5 s stand still.
        let dwell = p.config().grasp_dwell_s;
        assert_eq!(plan[0].position(plan[0].duration() - dwell), plan[0].end());
    }
}

#[test]
fn every_estimate_equals_the_planned_duration_of_its_motion() {
    let c = cell();
    for name in ["left", "right"] {
        let mut p = planner(c, name);
        let nodes = four_piece_nodes(c);
        let est = p.estimate(&nodes);
        let mut checked = 0;
        for (u, nu) in nodes.iter().enumerate() {
            let Ok(mu) = p.node(nu) else { continue };
            for (v, nv) in nodes.iter().enumerate() {
                let Some(t) = est.time_s[u][v] else { continue };
                let motion = match nv.kind {
                    NodeKind::Home => Motion::ToHome,
                    NodeKind::Pick => Motion::ToPick(nv.pose),
                    NodeKind::Place => Motion::ToPlace(nv.pose),
                };
                // A fresh planner: equality must not depend on the cache.
                let mut fresh = planner(c, name);
                if nu.kind != NodeKind::Home {
                    let _ = fresh.node(nu);
                }
                let plan = fresh
                    .plan(&mu.grasp_q, &[motion])
                    .map_err(|e| e.to_string());
                let Ok(plan) = plan else {
                    panic!("{name} {u}→{v}: {plan:?}")
                };
                assert_eq!(plan[0].duration(), t, "{name} {u}→{v}");
                checked += 1;
            }
        }
        let reachable = est.reach.iter().filter(|r| r.is_ok()).count();
        assert_eq!(
            checked,
            reachable * reachable,
            "{name}: every pair of reachable nodes has an estimate"
        );
        assert!(
            reachable >= 6,
            "{name}: home, the slots and most picks are reachable"
        );
    }
}

#[test]
fn estimates_cover_the_motion_legs() {
    let c = cell();
    let mut p = planner(c, "left");
    let nodes = four_piece_nodes(c);
    let est = p.estimate(&nodes);
    let (pick, place) = (1, 5);
    let (Some(hp), Some(pd), Some(dh)) = (
        est.time_s[0][pick],
        est.time_s[pick][place],
        est.time_s[place][0],
    ) else {
        panic!("arcs missing: {:?}", est.reach)
    };
    let (Ok(mp), Ok(md)) = (p.node(&nodes[pick]), p.node(&nodes[place])) else {
        panic!()
    };
    let cfg = p.config().clone();
    assert!(hp > mp.descend.duration() + cfg.grasp_dwell_s);
    assert!(pd > mp.descend.duration() + md.descend.duration() + cfg.release_dwell_s);
    assert!(
        dh > md.descend.duration(),
        "home from a place is the retreat plus a transfer"
    );
    assert_eq!(est.time_s[0][0], Some(0.0));
    // At 10 % speed a 0.1 m descend takes seconds, as the paper's MoveIt times do.
    assert!(
        (1.0..20.0).contains(&mp.descend.duration()),
        "{}",
        mp.descend.duration()
    );
}

#[test]
fn unreachable_nodes_say_why() {
    let c = cell();
    let mut p = planner(c, "left");
    let far = NodeSpec {
        kind: NodeKind::Pick,
        pose: c.grasp_pose(0.95, 0.0, 0.0),
    };
    let sunk = NodeSpec {
        kind: NodeKind::Place,
        pose: tma_cell::top_down(-0.1, 0.0, -0.05, 0.0),
    };
    let est = p.estimate(&[far, sunk]);
    let why: Vec<String> = est
        .reach
        .iter()
        .map(|r| r.as_ref().err().map(|e| e.to_string()).unwrap_or_default())
        .collect();
    assert!(
        why[0].contains("pick pose is unreachable") && why[0].contains("out of reach"),
        "{}",
        why[0]
    );
    assert!(
        why[1].contains("place pose is unreachable") && why[1].contains("table"),
        "{}",
        why[1]
    );
    assert!(est.time_s.iter().flatten().all(Option::is_none));
}

#[test]
fn a_transfer_blocked_by_a_post_goes_around_it() {
    let c = cell_with_post();
    let mut p = MotionPlanner::new(
        Arc::new(c.clone()),
        "left",
        PlannerConfig {
            rrt_time_limit_s: 5.0,
            ..PlannerConfig::from_cell(c)
        },
    );
    let Ok(p) = p.as_mut() else { panic!() };
    let arm = p.arm().clone();
    let (a, b) = SWEEP;
    let plan = p
        .plan(&a, &[Motion::ToJoints(b)])
        .map_err(|e| e.to_string());
    let Ok(plan) = plan else { panic!("{plan:?}") };
    check_trajectory(c, &arm, &plan[0], &a).unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(plan[0].end(), b);
    // A target inside the post: a clear failure naming the contact, not a trajectory.
    let inside = [0.0, 0.75, 0.0, -1.0, 0.0, 1.2, 0.0];
    let e = p.plan(&a, &[Motion::ToJoints(inside)]);
    assert!(
        matches!(&e, Err(PlanError::Segment { index: 0, error }) if matches!(**error, PlanError::Collision { .. })),
        "{e:?}"
    );
}

#[test]
fn a_start_at_a_foreign_grasp_lifts_first() {
    let c = cell();
    let mut p = planner(c, "left");
    let arm = p.arm().clone();
    let grasp = c.grasp_pose(0.05, 0.0, 0.0);
    let Ok(q) = c.reach(&arm, &grasp, &arm.home).map(|s| s.q) else {
        panic!()
    };
    let plan = p.plan(&q, &[Motion::ToHome]).map_err(|e| e.to_string());
    let Ok(plan) = plan else { panic!("{plan:?}") };
    check_trajectory(c, &arm, &plan[0], &q).unwrap_or_else(|e| panic!("{e}"));
    let t = &plan[0];
    // Straight up first: early on the TCP is above the grasp, not beside it.
    let early = arm.fk_tcp(&t.position(0.3 * t.duration() * 0.2)).p;
    assert!(
        (early - grasp.p).xy().norm() < 1e-3 && early.z > grasp.p.z,
        "{early:?}"
    );
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 12, .. ProptestConfig::default() })]
    #[test]
    fn random_picks_plan_within_limits_and_estimates_match(x in -0.25f64..0.25, y in -0.2f64..0.2, yaw in -3.1f64..3.1, right in any::<bool>()) {
        let c = cell();
        let name = if right { "right" } else { "left" };
        let mut p = planner(c, name);
        let arm = p.arm().clone();
        let pose = c.grasp_pose(x, y, yaw);
        let spec = NodeSpec { kind: NodeKind::Pick, pose };
        let home = NodeSpec { kind: NodeKind::Home, pose: Frame::IDENTITY };
        let est = p.estimate(&[home, spec]);
        match (&est.reach[1], est.time_s[0][1]) {
            (Ok(()), Some(t)) => {
                let plan = p.plan(&arm.home, &[Motion::ToPick(pose)]);
                prop_assert!(plan.is_ok(), "{plan:?}");
                let plan = plan.unwrap_or_default();
                prop_assert_eq!(plan[0].duration(), t);
                let checked = check_trajectory(c, &arm, &plan[0], &arm.home);
                prop_assert!(checked.is_ok(), "{checked:?}");
                prop_assert!(at_pose(&arm, &plan[0].end(), &pose).is_ok());
            }
            (Err(e), None) => prop_assert!(!e.to_string().is_empty()),
            other => prop_assert!(false, "reach and time disagree: {other:?}"),
        }
    }
}
