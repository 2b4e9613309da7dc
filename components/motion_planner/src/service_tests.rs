//! Unit tests of the message translation (no network).

use super::*;
use crate::config::PlannerConfig;
use crate::test_cell::cell;
use std::sync::Arc;
use tma_cell::trajectory::JointTrajectory;
use tma_cell::Frame;
use tma_lcmtypes::Message;
use tma_wire::convert::{pose_from_frame, trajectory_from_msg};

fn service(arm: &str) -> Service {
    let planner = MotionPlanner::new(
        Arc::new(cell().clone()),
        arm,
        PlannerConfig::from_cell(cell()),
    );
    let Ok(planner) = planner else {
        panic!("planner for {arm}")
    };
    Service::new(planner)
}

fn node(id: i32, kind: i8, f: &Frame) -> tma::Node {
    tma::Node {
        id,
        kind,
        piece_id: if kind == tma::Node::KIND_HOME { -1 } else { id },
        pose: pose_from_frame(f),
    }
}

fn request(nodes: Vec<tma::Node>) -> tma::EstimateRequest {
    tma::EstimateRequest {
        utime: 1,
        request_id: 42,
        arm: "left".into(),
        num_nodes: nodes.len() as i32,
        nodes,
    }
}

#[test]
fn estimate_reply_echoes_the_id_and_marks_unreachable_nodes() {
    let mut s = service("left");
    let c = cell();
    let nodes = vec![
        node(0, tma::Node::KIND_HOME, &Frame::IDENTITY),
        node(1, tma::Node::KIND_PICK, &c.grasp_pose(0.0, 0.0, 0.2)),
        node(2, tma::Node::KIND_PICK, &c.grasp_pose(0.9, 0.0, 0.0)),
        node(3, tma::Node::KIND_PLACE, &c.grasp_pose(-0.1, 0.4, 0.0)),
    ];
    let r = s.estimate(&request(nodes));
    assert_eq!(
        (r.request_id, r.arm.as_str(), r.error.as_str(), r.num_nodes),
        (42, "left", "", 4)
    );
    assert_eq!(
        r.reach.iter().map(|x| x.reachable).collect::<Vec<_>>(),
        [true, true, false, true]
    );
    assert!(
        r.reach[2].reason.contains("out of reach"),
        "{}",
        r.reach[2].reason
    );
    assert_eq!(
        (r.time_s.len(), r.time_s[0].len(), r.distance_m[3].len()),
        (4, 4, 4)
    );
    assert_eq!(r.time_s[0][0], 0.0, "home to home is idle");
    assert!(r.time_s[0][1] > 0.0 && r.time_s[1][3] > r.time_s[0][1] * 0.1);
    assert!((0..4).all(|u| r.time_s[u][2] == -1.0 && r.time_s[2][u] == -1.0));
    assert!(
        (0..4).all(|u| u == 2 || r.distance_m[u][2] > 0.0),
        "an unreachable node still has straight-line distances (BILP ranks every arc)"
    );
    assert!(
        (r.distance_m[1][3] - 0.1f64.hypot(0.4)).abs() < 1e-9,
        "BILP's distance is the straight line between the grasps: {}",
        r.distance_m[1][3]
    );
    assert!(r.encode().is_ok());
}

#[test]
fn malformed_estimate_requests_name_the_field() {
    let mut s = service("left");
    let home = node(0, tma::Node::KIND_HOME, &Frame::IDENTITY);
    let mut nan = node(1, tma::Node::KIND_PICK, &cell().grasp_pose(0.0, 0.0, 0.0));
    nan.pose.position[0] = f64::NAN;
    let mut zero_q = nan.clone();
    zero_q.pose.position[0] = 0.0;
    zero_q.pose.quaternion = [0.0; 4];
    let mut kind = home.clone();
    kind.id = 5;
    kind.kind = 7;
    let cases = [
        (
            request(vec![home.clone(), nan]),
            "nodes[1].pose.position[0]",
        ),
        (
            request(vec![home.clone(), zero_q]),
            "nodes[1].pose.quaternion",
        ),
        (request(vec![home.clone(), kind]), "nodes[1].kind"),
        (request(vec![home.clone(), home.clone()]), "nodes[1].id"),
        (
            tma::EstimateRequest {
                num_nodes: 3,
                ..request(vec![home.clone()])
            },
            "num_nodes",
        ),
        (
            tma::EstimateRequest {
                arm: "middle".into(),
                ..request(vec![home.clone()])
            },
            "arm",
        ),
    ];
    for (req, field) in cases {
        let r = s.estimate(&req);
        assert!(
            r.error.contains(&format!("`{field}`")),
            "{field}: {}",
            r.error
        );
        assert_eq!((r.request_id, r.num_nodes, r.reach.len()), (42, 0, 0));
        assert!(r.encode().is_ok(), "an error reply is a valid message");
    }
    assert!(s.ignores("right") && !s.ignores("left") && !s.ignores("middle"));
}

fn segment(kind: i8, target: &Frame) -> tma::MotionSegment {
    tma::MotionSegment {
        kind,
        piece_id: 0,
        target: pose_from_frame(target),
        target_q: [0.0; 7],
        carrying: false,
        num_obstacles: 0,
        obstacles: vec![],
    }
}

#[test]
fn plan_reply_carries_one_trajectory_per_segment_that_round_trips() {
    let mut s = service("right");
    let c = cell();
    let home = c.arms[1].home;
    let segments = vec![
        segment(
            tma::MotionSegment::KIND_TO_PICK,
            &c.grasp_pose(0.1, -0.05, 0.7),
        ),
        tma::MotionSegment {
            carrying: true,
            ..segment(
                tma::MotionSegment::KIND_TO_PLACE,
                &c.grasp_pose(0.1, -0.4, 0.0),
            )
        },
        segment(tma::MotionSegment::KIND_TO_HOME, &Frame::IDENTITY),
    ];
    let req = tma::PlanRequest {
        utime: 1,
        request_id: 7,
        arm: "right".into(),
        start_q: home,
        num_segments: 3,
        segments,
    };
    let r = s.plan(&req);
    assert_eq!(
        (
            r.request_id,
            r.error.as_str(),
            r.num_segments,
            r.segments.len()
        ),
        (7, "", 3, 3)
    );
    let back: Vec<JointTrajectory> = r
        .segments
        .iter()
        .map(|m| trajectory_from_msg(m, "t"))
        .filter_map(|t| t.ok())
        .collect();
    assert_eq!(back.len(), 3);
    assert_eq!(back[0].start(), home);
    assert_eq!(back[2].end(), home);
    assert_eq!(back[0].end(), back[1].start());
    let Ok(pick) = frame_from_pose(&req.segments[0].target, "t") else {
        panic!()
    };
    let direct = s
        .planner()
        .plan(&home, &[Motion::ToPick(pick)])
        .map_err(|e| e.to_string());
    assert_eq!(
        direct.map(|d| d[0].clone()),
        Ok(back[0].clone()),
        "messages carry the trajectories exactly"
    );
    assert!(r.encode().is_ok());
}

#[test]
fn malformed_plan_requests_name_the_field() {
    let mut s = service("left");
    let c = cell();
    let home = c.arms[0].home;
    let ok = segment(
        tma::MotionSegment::KIND_TO_PICK,
        &c.grasp_pose(-0.1, 0.0, 0.0),
    );
    let base = tma::PlanRequest {
        utime: 1,
        request_id: 9,
        arm: "left".into(),
        start_q: home,
        num_segments: 1,
        segments: vec![ok.clone()],
    };
    let mut nan_start = base.clone();
    nan_start.start_q[2] = f64::NAN;
    let mut out_of_limits = base.clone();
    out_of_limits.start_q[1] = 3.0;
    let mut bad_kind = base.clone();
    bad_kind.segments[0].kind = 9;
    let mut bad_joints = base.clone();
    bad_joints.segments[0].kind = tma::MotionSegment::KIND_TO_JOINTS;
    bad_joints.segments[0].target_q[6] = f64::INFINITY;
    let mut bad_pose = base.clone();
    bad_pose.segments = vec![ok.clone(), ok];
    bad_pose.num_segments = 2;
    bad_pose.segments[1].target.quaternion[0] = f64::NAN;
    let cases = [
        (nan_start, "start_q[2]"),
        (out_of_limits, "start_q[1]"),
        (bad_kind, "segments[0].kind"),
        (bad_joints, "segments[0].target_q[6]"),
        (bad_pose, "segments[1].target.quaternion[0]"),
        (
            tma::PlanRequest {
                num_segments: 4,
                ..base.clone()
            },
            "num_segments",
        ),
    ];
    for (req, field) in cases {
        let r = s.plan(&req);
        assert!(
            r.error.contains(&format!("`{field}`")),
            "{field}: {}",
            r.error
        );
        assert_eq!((r.request_id, r.num_segments, r.segments.len()), (9, 0, 0));
    }
    let unreachable = s.plan(&tma::PlanRequest {
        segments: vec![segment(0, &c.grasp_pose(0.9, 0.0, 0.0))],
        ..base
    });
    assert!(
        unreachable.error.contains("segment 0") && unreachable.error.contains("unreachable"),
        "{}",
        unreachable.error
    );
}

#[test]
fn poses_round_trip_through_messages() {
    // Top-down grasps are half-turns; every yaw must survive the quaternion.
    for i in 0..720 {
        let yaw = -std::f64::consts::PI + i as f64 * 0.00873;
        let f = cell().grasp_pose(0.1, -0.2, yaw);
        let back = frame_from_pose(&pose_from_frame(&f), "p").map_err(|e| e.to_string());
        let Ok(back) = back else { panic!("{back:?}") };
        let (dp, da) = back.error_to(&f);
        assert!(dp < 1e-15 && da < 1e-12, "yaw {yaw}: {da} rad off");
    }
}
