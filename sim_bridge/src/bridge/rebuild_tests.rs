//! The model follows the task (on the real cell, in process): an idle bridge
//! rebuilds at once; a busy one says `waiting` naming both piece sets and
//! rebuilds once idle; a model that already is the task's stays; bad and
//! plan-only requests change nothing.

use std::path::Path;

use tma_cell::scenario::{Scenario, ScenarioPiece};
use tma_cell::simple_round::PlanarPose;
use tma_cell::Cell;
use tma_lcmtypes::tma::{CellState, JointTrajectory, Piece, TaskRequest};
use tma_lcmtypes::{channels, Message};
use tma_wire::convert::pose_from_frame;
use tma_wire::AdmissionConfig;

use super::super::SimBridge;
use super::REBUILD_SETTLE_S;
use crate::bridge::setup::{admission, build_in};
use crate::bridge::BridgeOptions;

const T0: i64 = 1_700_000_000_000_000;

fn cell() -> Cell {
    Cell::load(Path::new(env!("CARGO_MANIFEST_DIR")).join("../models")).expect("the cell")
}

fn pose(x: f64, y: f64, yaw: f64) -> PlanarPose {
    PlanarPose { x, y, yaw }
}

/// A task of `names` in a row across the pick area.
fn task(names: &[&str]) -> Scenario {
    let pieces = names
        .iter()
        .enumerate()
        .map(|(i, n)| ScenarioPiece {
            id: n.to_string(),
            pick: pose(-0.15 + 0.15 * i as f64, -0.05, 0.1),
            place: pose(-0.15 + 0.15 * i as f64, 0.4, 0.0),
        })
        .collect();
    Scenario { pieces }
}

/// A following bridge whose model holds `names`.
fn bridge(cell: &Cell, names: &[&str]) -> SimBridge {
    let (sim, pieces) = build_in(cell, &task(names), None).expect("model");
    let options = BridgeOptions {
        admission: admission(cell, AdmissionConfig::default()).expect("admission"),
        ..BridgeOptions::default()
    };
    let mut b = SimBridge::new(sim, pieces, options);
    b.follow_tasks(cell.clone());
    b
}

fn request(cell: &Cell, id: i64, s: &Scenario) -> TaskRequest {
    let pieces: Vec<Piece> = s
        .pieces
        .iter()
        .enumerate()
        .map(|(i, p)| Piece {
            id: i as i32 + 1,
            name: p.id.clone(),
            pick: pose_from_frame(&cell.grasp_pose(p.pick.x, p.pick.y, p.pick.yaw)),
            place: pose_from_frame(&cell.grasp_pose(p.place.x, p.place.y, p.place.yaw)),
        })
        .collect();
    TaskRequest {
        request_id: id,
        num_pieces: pieces.len() as i32,
        pieces,
        ..Default::default()
    }
}

fn send(b: &mut SimBridge, r: &TaskRequest) {
    b.on_message_at(channels::TASK_REQUEST, &r.encode().expect("encode"), T0);
}

/// Steps until `t`; the last `CELL_STATE`.
fn run_until(b: &mut SimBridge, t: f64) -> CellState {
    let mut last = CellState::default();
    while b.time() < t {
        b.step(T0, &mut |ch, bytes| {
            if ch == channels::CELL_STATE {
                last = CellState::decode(bytes).expect("CELL_STATE");
            }
        })
        .expect("step");
    }
    last
}

/// A 2 s out-and-back move of the left arm's joint 1 from where it stands.
fn swing(b: &SimBridge) -> JointTrajectory {
    let q0 = b.sim().arm_status(0).expect("left").q;
    let mut away = q0.clone();
    away[0] += 0.2;
    JointTrajectory {
        utime: T0,
        trajectory_id: 7,
        arm: "left".into(),
        num_points: 3,
        num_joints: 7,
        time_s: vec![0.0, 1.0, 2.0],
        position: vec![q0.clone(), away, q0],
        velocity: vec![vec![0.0; 7]; 3],
        ..Default::default()
    }
}

#[test]
fn the_listen_pattern_has_task_requests_only_when_following() {
    let c = cell();
    let b = bridge(&c, &["red"]);
    assert!(b.listen_pattern().contains(channels::TASK_REQUEST));
    let (sim, pieces) = build_in(&c, &task(&["red"]), None).expect("model");
    let plain = SimBridge::new(sim, pieces, BridgeOptions::default());
    assert!(!plain.listen_pattern().contains(channels::TASK_REQUEST));
}

#[test]
fn an_idle_bridge_rebuilds_for_other_pieces_at_once_keeping_the_clock_and_the_arms() {
    let c = cell();
    let mut b = bridge(&c, &["red", "green", "blue", "yellow"]);
    run_until(&mut b, 0.3);
    let (t, q) = (b.time(), b.sim().arm_status(1).expect("right").q);
    let eight: Vec<String> = (1..=8).map(|i| format!("p{i}")).collect();
    let names: Vec<&str> = eight.iter().map(String::as_str).collect();
    let mut wide = task(&names);
    for (i, p) in wide.pieces.iter_mut().enumerate() {
        let (col, row) = ((i % 4) as f64, (i / 4) as f64);
        p.pick = pose(-0.21 + 0.14 * col, -0.08 + 0.16 * row, 0.0);
        p.place = pose(-0.3 + 0.2 * col, if row == 0.0 { 0.4 } else { -0.4 }, 0.0);
    }
    send(&mut b, &request(&c, 5, &wide));
    assert_eq!(b.model_pieces(), eight, "rebuilt before the next message");
    assert_eq!(b.time(), t, "the bridge clock goes on");
    assert_eq!(b.sim().arm_status(1).expect("right").q, q, "the arms stay");
    assert_eq!(b.heartbeat_state(), "ready");
    let state = run_until(&mut b, t + 0.5);
    let ids: Vec<i32> = state.pieces.iter().map(|p| p.id).collect();
    assert_eq!(ids, (1..=8).collect::<Vec<i32>>());
    for (p, want) in state.pieces.iter().zip(&wide.pieces) {
        let d = (p.pose.position[0] - want.pick.x).hypot(p.pose.position[1] - want.pick.y);
        assert!(d < 1e-3, "{} {d} m from its pick", want.id);
    }
}

#[test]
fn a_busy_bridge_waits_naming_both_piece_sets_and_rebuilds_once_idle() {
    let c = cell();
    let mut b = bridge(&c, &["red", "green"]);
    run_until(&mut b, 0.1);
    let traj = swing(&b);
    b.on_trajectory(0, &traj);
    run_until(&mut b, 0.3);
    assert!(b.busy());
    send(&mut b, &request(&c, 6, &task(&["p1", "p2", "p3"])));
    assert_eq!(b.model_pieces(), ["red", "green"], "no rebuild while busy");
    let state = b.heartbeat_state().to_string();
    assert!(
        state.starts_with("waiting: ")
            && state.contains("\"red\"")
            && state.contains("\"p3\"")
            && state.contains("task 6"),
        "{state}"
    );
    let end = 0.1 + 2.0;
    run_until(&mut b, end - 0.05);
    assert_eq!(b.model_pieces(), ["red", "green"], "still moving");
    run_until(&mut b, end + 0.5 * REBUILD_SETTLE_S);
    assert_eq!(b.model_pieces(), ["red", "green"], "idle, not yet settled");
    assert!(b.heartbeat_state().starts_with("waiting: "));
    run_until(&mut b, end + REBUILD_SETTLE_S + 0.3);
    assert_eq!(b.model_pieces(), ["p1", "p2", "p3"]);
    assert_eq!(b.heartbeat_state(), "ready");
}

#[test]
fn the_same_pieces_keep_the_model_and_take_the_tasks_ids() {
    let c = cell();
    let mut b = bridge(&c, &["red", "green"]);
    run_until(&mut b, 0.5);
    let mut s = task(&["red", "green"]);
    s.pieces.reverse();
    let before = run_until(&mut b, 0.6);
    send(&mut b, &request(&c, 8, &s));
    let after = run_until(&mut b, 0.62);
    assert!(after.sim_time_s > before.sim_time_s);
    let id_of = |st: &CellState, x: f64| {
        st.pieces
            .iter()
            .find(|p| (p.pose.position[0] - x).abs() < 1e-3)
            .map(|p| p.id)
    };
    // red (x = -0.15) was bus piece 1 and is the task's piece 2 now.
    assert_eq!(id_of(&before, -0.15), Some(1));
    assert_eq!(id_of(&after, -0.15), Some(2));
    assert_eq!(b.model_pieces(), ["red", "green"]);
}

#[test]
fn bad_and_plan_only_requests_change_nothing() {
    let c = cell();
    let mut b = bridge(&c, &["red"]);
    let other = task(&["p1"]);
    let mut tilted = request(&c, 1, &other);
    tilted.pieces[0].pick.position[2] += 0.2;
    let mut count = request(&c, 2, &other);
    count.num_pieces = 3;
    let mut twice = request(&c, 3, &task(&["p1", "p1"]));
    twice.pieces[1].id = 2;
    let mut nan = request(&c, 4, &other);
    nan.pieces[0].place.quaternion[0] = f64::NAN;
    let mut plan_only = request(&c, 5, &other);
    plan_only.plan_only = true;
    // (A count that disagrees with the array does not encode: checked below.)
    for r in [&tilted, &twice, &nan, &plan_only] {
        send(&mut b, r);
        assert_eq!(b.model_pieces(), ["red"], "request {}", r.request_id);
        assert_eq!(b.heartbeat_state(), "ready");
    }
    b.on_message_at(channels::TASK_REQUEST, b"\x00\x01 not a task", T0);
    assert_eq!(b.model_pieces(), ["red"]);
    // The errors name the field.
    let err = |r: &TaskRequest| {
        crate::bridge::task::task_pieces(&c, r)
            .expect_err("bad")
            .to_string()
    };
    assert!(
        err(&tilted).contains("pieces[0].pick.position[2]"),
        "{}",
        err(&tilted)
    );
    assert!(err(&count).contains("num_pieces"));
    assert!(err(&twice).contains("pieces[1].name"), "{}", err(&twice));
    assert!(
        err(&nan).contains("pieces[0].place.quaternion[0]"),
        "{}",
        err(&nan)
    );
}
