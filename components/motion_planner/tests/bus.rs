//! Both arms' planners as processes on their own LCM URL: estimates, plans,
//! malformed requests (answered with an error, the process stays up), requests
//! for the other arm (ignored), heartbeats.

use rand::Rng;
use std::path::Path;
use std::process::{Child, Command, Stdio};
use std::sync::mpsc::Receiver;
use std::time::{Duration, Instant};
use tma_bus::{Lcm, Received};
use tma_lcmtypes::channels;
use tma_lcmtypes::tma::{
    Estimate, EstimateRequest, Heartbeat, MotionSegment, Node, Plan, PlanRequest, Pose,
};
use tma_motion_planner::service::trajectory_from_msg;

/// A planner process, killed when dropped.
struct Planner(Child);

impl Planner {
    fn spawn(arm: &str, url: &str) -> Planner {
        let models = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../models");
        let child = Command::new(env!("CARGO_BIN_EXE_tma-motion-planner"))
            .args(["--arm", arm, "--lcm-url", url, "--log", "warn"])
            .arg("--models")
            .arg(models)
            .stdin(Stdio::null())
            .stdout(Stdio::null())
            .spawn();
        match child {
            Ok(c) => Planner(c),
            Err(e) => panic!("cannot start the planner: {e}"),
        }
    }

    fn running(&mut self) -> bool {
        matches!(self.0.try_wait(), Ok(None))
    }
}

impl Drop for Planner {
    fn drop(&mut self) {
        let _ = self.0.kill();
        let _ = self.0.wait();
    }
}

fn unique_url() -> String {
    let x: u32 = rand::thread_rng().gen();
    format!(
        "udpm://239.255.{}.{}:{}?ttl=0",
        (x >> 8) & 0xff,
        (x & 0xfe) | 1,
        20000 + (x >> 16) % 30000
    )
}

/// Handles the bus until `rx` yields a message satisfying `pred`, or `timeout`.
fn wait<M>(
    lcm: &mut Lcm,
    rx: &Receiver<Received<M>>,
    timeout: Duration,
    pred: impl Fn(&M) -> bool,
) -> Option<M> {
    let end = Instant::now() + timeout;
    while Instant::now() < end {
        let _ = lcm.handle_timeout(Duration::from_millis(20));
        while let Ok(r) = rx.try_recv() {
            if pred(&r.msg) {
                return Some(r.msg);
            }
        }
    }
    None
}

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
    let mut lcm = match Lcm::new(&url) {
        Ok(l) => l,
        Err(e) => panic!("{url}: {e}"),
    };
    let subscribe = |lcm: &mut Lcm, ch: &str| match lcm.inbox::<Estimate>(ch) {
        Ok((_, rx)) => rx,
        Err(e) => panic!("{e}"),
    };
    let est_rx = [
        subscribe(&mut lcm, &channels::estimate("left")),
        subscribe(&mut lcm, &channels::estimate("right")),
    ];
    let plan_rx = ["left", "right"].map(|a| match lcm.inbox::<Plan>(&channels::plan(a)) {
        Ok((_, rx)) => rx,
        Err(e) => panic!("{e}"),
    });
    let Ok((_, beats)) = lcm.inbox::<Heartbeat>(channels::HEARTBEAT) else {
        panic!("heartbeat inbox")
    };
    let mut procs = [Planner::spawn("left", &url), Planner::spawn("right", &url)];
    for arm in ["left", "right"] {
        let name = format!("tma-motion-planner-{arm}");
        let ready = wait(&mut lcm, &beats, Duration::from_secs(60), |h| {
            h.name == name && h.state == "ready"
        });
        assert!(ready.is_some(), "{name} never said it was ready");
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
        assert!(lcm.publish(&channels::estimate_request(arm), &req).is_ok());
        let got = wait(&mut lcm, &est_rx[i], Duration::from_secs(30), |e| {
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
        assert!(lcm.publish(&channels::plan_request(arm), &req).is_ok());
        let got = wait(&mut lcm, &plan_rx[i], Duration::from_secs(30), |p| {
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
    assert!(lcm
        .publish(&channels::estimate_request("left"), &req)
        .is_ok());
    let got = wait(&mut lcm, &est_rx[0], Duration::from_secs(30), |e| {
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
    assert!(lcm.publish(&channels::plan_request("right"), &req).is_ok());
    let got = wait(&mut lcm, &plan_rx[1], Duration::from_secs(30), |p| {
        p.request_id == 201
    });
    assert!(
        got.is_some_and(|p| p.error.contains("segments[0].kind")),
        "unknown segment kind"
    );
    // Garbage bytes on a request channel are counted, not fatal.
    assert!(lcm
        .publish_raw(&channels::plan_request("left"), b"not a message")
        .is_ok());

    // A request naming the other arm is ignored, and a later good one still answered.
    let wrong = EstimateRequest {
        utime: 1,
        request_id: 300,
        arm: "right".into(),
        num_nodes: 1,
        nodes: nodes[..1].to_vec(),
    };
    assert!(lcm
        .publish(&channels::estimate_request("left"), &wrong)
        .is_ok());
    let ignored = wait(&mut lcm, &est_rx[0], Duration::from_secs(2), |e| {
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
    assert!(lcm
        .publish(&channels::estimate_request("left"), &good)
        .is_ok());
    assert!(wait(&mut lcm, &est_rx[0], Duration::from_secs(30), |e| e
        .request_id
        == 301
        && e.error.is_empty())
    .is_some());
    for p in &mut procs {
        assert!(p.running(), "a planner died");
    }
}
