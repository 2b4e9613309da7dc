//! The task planner as a process with both motion planners on one udpm URL:
//! a seeded 4-piece task gets estimates from both arms and a final sequence;
//! a bad request and a CR-BILP run without a GMP are clear errors, not hangs.

use std::time::Duration;
use tma_cell::scenario::Scenario;
use tma_cell::Cell;
use tma_cli::run::task::pieces;
use tma_integration_tests::{unique_url, Processes, Recorder};
use tma_lcmtypes::{channels, tma};

fn task(request_id: i64, algorithm: i8) -> tma::TaskRequest {
    let models = concat!(env!("CARGO_MANIFEST_DIR"), "/../models");
    let cell = Cell::load(models).expect("the committed cell loads");
    let sc = Scenario::random(&cell, 4, 3).expect("seeded scenario");
    let pieces = pieces(&cell, &sc);
    tma::TaskRequest {
        request_id,
        algorithm,
        num_pieces: pieces.len() as i32,
        pieces,
        ..Default::default()
    }
}

fn status(bus: &Recorder, id: i64, state: i8) -> Option<tma::TaskStatus> {
    bus.wait_for::<tma::TaskStatus>(channels::TASK_STATUS, Duration::from_secs(60), |s| {
        s.request_id == id && s.state == state
    })
}

#[test]
fn task_planner_plans_over_the_bus_and_reports_missing_peers() {
    let url = unique_url();
    let bus = Recorder::start(&url);
    let mut procs = Processes::new("tp_bus", &url);
    let models = concat!(env!("CARGO_MANIFEST_DIR"), "/../models");
    procs.spawn(
        "mp_left",
        "tma-motion-planner",
        &["--arm", "left", "--models", models],
    );
    procs.spawn(
        "mp_right",
        "tma-motion-planner",
        &["--arm", "right", "--models", models],
    );
    procs.spawn("tp", "tma-task-planner", &["--feedback-timeout-s", "2"]);
    assert!(
        bus.wait_heartbeat("tma-task-planner", Some("ready"), Duration::from_secs(60)),
        "{}",
        procs.stderr_of("tp")
    );

    // R-BILP: estimates from both arms, then a final sequence with every piece.
    bus.publish(
        channels::TASK_REQUEST,
        &task(1, tma::TaskRequest::ALGORITHM_R_BILP),
    );
    let done = status(&bus, 1, tma::TaskStatus::STATE_PLANNING).unwrap_or_else(|| {
        panic!(
            "no sequence: {:?}\n{}",
            bus.decoded::<tma::TaskStatus>(channels::TASK_STATUS),
            procs.stderr_of("tp")
        )
    });
    assert!(done.error.is_empty(), "{}", done.error);
    assert_eq!(done.pieces_total, 4);
    let plan: serde_json::Value =
        serde_json::from_str(&done.result_json).expect("result_json is the plan");
    assert_eq!(plan["algorithm"], "r-bilp");
    assert_eq!(
        bus.decoded::<tma::Estimate>(&channels::estimate("left"))
            .iter()
            .filter(|e| e.request_id == 1)
            .count(),
        1
    );
    let seq = bus
        .wait_for::<tma::Sequence>(channels::SEQUENCE, Duration::from_secs(5), |s| {
            s.request_id == 1
        })
        .expect("final sequence published");
    assert_eq!(seq.kind, tma::Sequence::KIND_FINAL);
    assert_eq!(seq.arms.iter().map(|a| a.num_pieces).sum::<i32>(), 4);

    // A malformed request names its field; the planner keeps serving.
    let mut bad = task(2, tma::TaskRequest::ALGORITHM_R_BILP);
    bad.pieces[2].pick.position[0] = f64::NAN;
    bus.publish(channels::TASK_REQUEST, &bad);
    let failed = status(&bus, 2, tma::TaskStatus::STATE_FAILED).expect("bad request answered");
    assert!(
        failed.error.contains("pieces[2].pick.position[0]"),
        "{}",
        failed.error
    );

    // CR-BILP without a GMP: a clear error after the feedback timeout.
    bus.publish(
        channels::TASK_REQUEST,
        &task(3, tma::TaskRequest::ALGORITHM_CR_BILP),
    );
    let failed =
        status(&bus, 3, tma::TaskStatus::STATE_FAILED).expect("CR-BILP without GMP answered");
    assert!(
        failed.error.contains("global motion planner"),
        "{}",
        failed.error
    );
    assert!(
        procs.is_running("tp"),
        "task planner died: {}",
        procs.stderr_of("tp")
    );
}
