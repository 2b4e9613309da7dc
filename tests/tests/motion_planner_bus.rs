//! Both arms' motion planners as processes on their own LCM URL: estimates,
//! plans, malformed requests (answered with an error, the process stays up),
//! requests for the other arm (ignored), heartbeats.

use std::time::Duration;
use tma_integration_tests::{unique_url, Processes, Recorder};
use tma_lcmtypes::channels;
use tma_lcmtypes::tma::{Estimate, EstimateRequest, MotionSegment, Node, Plan, PlanRequest, Pose};
use tma_wire::convert::trajectory_from_msg;

const MODELS: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/../models");

fn pose(x: f64, y: f64, z: f64, yaw: f64) -> Pose {
    // Top-down: Rz(yaw)·Rx(π) as a quaternion (w, x, y, z).
    let (s, c) = (0.5 * yaw).sin_cos();
    Pose {
        position: [x, y, z],
        quaternion: [0.0, c, s, 0.0],
    }
}

fn node(id: i32, kind: i8, p: Pose) -> Node {
    Node {
        id,
        kind,
        piece_id: if kind == Node::KIND_HOME { -1 } else { id },
        pose: p,
    }
}

#[test]
fn both_planners_answer_estimates_and_plans_on_the_bus() {
    let url = unique_url();
    let bus = Recorder::start(&url);
    let mut procs = Processes::new("motion-planner-bus", &url);
    for arm in ["left", "right"] {
        procs.spawn(
            arm,
            "tma-motion-planner",
            &["--arm", arm, "--log", "warn", "--models", MODELS],
        );
    }
    for arm in ["left", "right"] {
        let name = format!("tma-motion-planner-{arm}");
        let ready = bus.wait_heartbeat(&name, Some("ready"), Duration::from_secs(60));
        assert!(ready, "{name} never said it was ready");
    }
    let z = 0.03; // grasp height: table top + half the piece
    let nodes = vec![
        node(10, Node::KIND_HOME, pose(0.0, 0.0, 0.0, 0.0)),
        node(11, Node::KIND_PICK, pose(0.0, -0.05, z, 0.3)),
        // The two slots both arms reach (red and blue of models/cell.toml).
        node(12, Node::KIND_PLACE, pose(0.0, 0.3, z, 0.0)),
        node(13, Node::KIND_PLACE, pose(0.0, -0.3, z, 0.0)),
    ];
    for (i, arm) in ["left", "right"].into_iter().enumerate() {
        let id = 100 + i as i64;
        let req = EstimateRequest {
            utime: 1,
            request_id: id,
            arm: arm.into(),
            num_nodes: nodes.len() as i32,
            nodes: nodes.clone(),
        };
        bus.publish(&channels::estimate_request(arm), &req);
        let got =
            bus.wait_for::<Estimate>(&channels::estimate(arm), Duration::from_secs(30), |e| {
                e.request_id == id
            });
        let Some(e) = got else {
            panic!("{arm}: no estimate")
        };
        assert_eq!(
            (e.arm.as_str(), e.error.as_str(), e.num_nodes),
            (arm, "", 4)
        );
        assert!(e.reach.iter().all(|r| r.reachable), "{arm}: {:?}", e.reach);
        assert_eq!(e.time_s[0][0], 0.0);
        assert!(
            e.time_s[0][1] > 1.0 && e.time_s[1][2] > 1.0 && e.distance_m[1][2] > 0.3,
            "{arm}: {:?}",
            e.time_s
        );

        // The plan of home → pick → place lasts exactly what the estimate said.
        let seg = |kind: i8, p: &Pose| MotionSegment {
            kind,
            piece_id: 11,
            target: p.clone(),
            target_q: [0.0; 7],
            carrying: kind == MotionSegment::KIND_TO_PLACE,
            num_obstacles: 0,
            obstacles: vec![],
        };
        // Start anywhere clear: segment 0 goes home, segments 1 and 2 are the arcs H → P, P → D.
        let start_q = [0.2, 0.3, 0.0, -1.4, 0.0, 1.2, 0.0];
        let segments = vec![
            seg(MotionSegment::KIND_TO_HOME, &nodes[0].pose),
            seg(MotionSegment::KIND_TO_PICK, &nodes[1].pose),
            seg(MotionSegment::KIND_TO_PLACE, &nodes[2].pose),
        ];
        let req = PlanRequest {
            utime: 1,
            request_id: id,
            arm: arm.into(),
            start_q,
            num_segments: 3,
            segments,
        };
        bus.publish(&channels::plan_request(arm), &req);
        let got = bus.wait_for::<Plan>(&channels::plan(arm), Duration::from_secs(30), |p| {
            p.request_id == id
        });
        let Some(p) = got else {
            panic!("{arm}: no plan")
        };
        assert_eq!(
            (p.arm.as_str(), p.error.as_str(), p.num_segments),
            (arm, "", 3),
            "{arm}"
        );
        let trajs: Vec<_> = p
            .segments
            .iter()
            .filter_map(|t| trajectory_from_msg(t, "segment").ok())
            .collect();
        assert_eq!(trajs.len(), 3);
        assert_eq!(trajs[0].start(), start_q);
        assert_eq!(trajs[0].end(), trajs[1].start());
        assert_eq!(trajs[1].end(), trajs[2].start());
        assert_eq!(
            trajs[1].duration(),
            e.time_s[0][1],
            "{arm}: H → P estimate = plan"
        );
        assert_eq!(
            trajs[2].duration(),
            e.time_s[1][2],
            "{arm}: P → D estimate = plan"
        );
    }

    // Malformed: a NaN pose gets an error reply naming the field; the process stays up.
    let mut bad = nodes.clone();
    bad[2].pose.position[1] = f64::NAN;
    let req = EstimateRequest {
        utime: 1,
        request_id: 200,
        arm: "left".into(),
        num_nodes: 4,
        nodes: bad,
    };
    bus.publish(&channels::estimate_request("left"), &req);
    let got = bus.wait_for::<Estimate>(&channels::estimate("left"), Duration::from_secs(30), |e| {
        e.request_id == 200
    });
    let Some(e) = got else {
        panic!("no error reply")
    };
    assert!(e.error.contains("nodes[2].pose.position[1]"), "{}", e.error);
    let req = PlanRequest {
        utime: 1,
        request_id: 201,
        arm: "right".into(),
        start_q: [0.0; 7],
        num_segments: 1,
        segments: vec![MotionSegment {
            kind: 9,
            ..Default::default()
        }],
    };
    bus.publish(&channels::plan_request("right"), &req);
    let got = bus.wait_for::<Plan>(&channels::plan("right"), Duration::from_secs(30), |p| {
        p.request_id == 201
    });
    assert!(
        got.is_some_and(|p| p.error.contains("segments[0].kind")),
        "unknown segment kind"
    );
    // Garbage bytes on a request channel are counted, not fatal.
    bus.publish_raw(&channels::plan_request("left"), b"not a message");

    // A request naming the other arm is ignored, and a later good one still answered.
    let wrong = EstimateRequest {
        utime: 1,
        request_id: 300,
        arm: "right".into(),
        num_nodes: 1,
        nodes: nodes[..1].to_vec(),
    };
    bus.publish(&channels::estimate_request("left"), &wrong);
    let ignored =
        bus.wait_for::<Estimate>(&channels::estimate("left"), Duration::from_secs(2), |e| {
            e.request_id == 300
        });
    assert!(
        ignored.is_none(),
        "the left planner answered a request for the right arm"
    );
    let good = EstimateRequest {
        request_id: 301,
        arm: "left".into(),
        ..wrong
    };
    bus.publish(&channels::estimate_request("left"), &good);
    assert!(bus
        .wait_for::<Estimate>(&channels::estimate("left"), Duration::from_secs(30), |e| e
            .request_id
            == 301
            && e.error.is_empty())
        .is_some());
    for arm in ["left", "right"] {
        assert!(
            procs.is_running(arm),
            "the {arm} planner died: {}",
            procs.stderr_of(arm)
        );
    }
}
