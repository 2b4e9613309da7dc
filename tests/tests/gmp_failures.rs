//! The GMP process when execution goes wrong, with the real sim bridge, MPs
//! and TP on the test's own udpm URL:
//! * the bridge stops answering mid-run (SIGSTOP): the task fails naming the
//!   silent `ARM_STATUS_<ARM>` channel, the GMP sends no more motion but one
//!   hold per arm, and once the bridge resumes the arms stand still;
//! * an arm further from its plan than the tracking tolerance (a tolerance
//!   below the simulated servo's real lag): the task fails naming arm, joint
//!   and tolerance, and the arms are held;
//! * the bridge refuses the trajectories (`--max-ahead-s` below the GMP's
//!   start lead): the task fails with the bridge's reason, no gripper moves.

use std::time::{Duration, Instant};
use tma_integration_tests::cell_tasks::{outcome, planners, send_task, MODELS};
use tma_integration_tests::moves::max_abs_diff;
use tma_integration_tests::{unique_url, Processes, Recorder};
use tma_lcmtypes::{channels, tma};

/// A seed whose 4-piece task both arms share (the chain tests' seed).
const SEED: u64 = 3;
const ARMS: [&str; 2] = ["left", "right"];

/// The sim bridge on `procs`' URL with `extra` flags, and the planners; running.
fn cell(procs: &mut Processes, bus: &Recorder, extra: &[&str], gmp_args: &[&str]) {
    let seed = SEED.to_string();
    let mut args = vec!["--seed", &seed, "--models", MODELS];
    args.extend_from_slice(extra);
    procs.spawn("sim", "tma-sim-bridge", &args);
    planners(procs, bus, gmp_args);
    assert!(
        bus.wait_heartbeat("tma-sim-bridge", Some("ready"), Duration::from_secs(30)),
        "{}",
        procs.stderr_of("sim")
    );
}

/// Waits for task `id`'s `EXECUTING` progress with at least `executed_s`
/// of the plan behind it.
fn executing_past(bus: &Recorder, procs: &Processes, id: i64, executed_s: f64) {
    bus.wait_for::<tma::TaskStatus>(channels::TASK_STATUS, Duration::from_secs(60), |s| {
        s.request_id == id
            && s.state == tma::TaskStatus::STATE_EXECUTING
            && s.executed_s >= executed_s
    })
    .unwrap_or_else(|| panic!("task {id} not executing: {}", procs.stderr_of("gmp")));
}

/// After a failure: each arm got its plan's one trajectory and then one hold
/// (start now, every point the same), and no gripper command followed a hold.
fn only_holds_after_the_failure(bus: &Recorder) {
    // The holds go out with the failure; wait for stray commands.
    std::thread::sleep(Duration::from_millis(500));
    for arm in ARMS {
        let sent = bus.decoded::<tma::JointTrajectory>(&channels::arm_trajectory(arm));
        assert_eq!(sent.len(), 2, "{arm}: the plan, then a hold: {sent:?}");
        let hold = &sent[1];
        assert_eq!(hold.start_utime, 0, "{arm}: a hold starts now");
        assert!(
            hold.position.windows(2).all(|w| w[0] == w[1]),
            "{arm}: a hold stays at one position: {:?}",
            hold.position
        );
    }
    let all = bus.all();
    let first_hold = all
        .iter()
        .filter(|r| r.channel.starts_with("ARM_TRAJECTORY_"))
        .nth(2)
        .expect("two plans, then the holds")
        .at;
    let late: Vec<&str> = all
        .iter()
        .filter(|r| r.channel.starts_with("GRIPPER_COMMAND_") && r.at > first_hold)
        .map(|r| r.channel.as_str())
        .collect();
    assert!(late.is_empty(), "gripper commands after the hold: {late:?}");
}

/// Both arms' ARM_STATUS positions move less than 1e-3 rad over `over`.
fn arms_stand_still(bus: &Recorder, over: Duration) {
    let last = |arm: &str| {
        bus.decoded::<tma::ArmStatus>(&channels::arm_status(arm))
            .pop()
            .unwrap_or_else(|| panic!("no ARM_STATUS of {arm}"))
    };
    let first: Vec<tma::ArmStatus> = ARMS.iter().map(|a| last(a)).collect();
    std::thread::sleep(over);
    for (a, s0) in ARMS.iter().zip(&first) {
        let s1 = last(a);
        assert!(s1.bridge_time_s > s0.bridge_time_s, "{a}: the bridge runs");
        let moved = max_abs_diff(&s0.position, &s1.position);
        assert!(moved < 1e-3, "{a} moved {moved} rad while held");
    }
}

#[test]
fn a_bridge_that_stops_answering_mid_run_fails_the_task_and_motion_stops() {
    let url = unique_url();
    let bus = Recorder::start(&url);
    let mut procs = Processes::new("gmp_failures-silent", &url);
    // Real time, so that the run is well under way when the bridge pauses.
    cell(&mut procs, &bus, &["--speed", "1.0"], &[]);
    send_task(&bus, 11, SEED);
    executing_past(&bus, &procs, 11, 1.0);
    procs.signal("sim", libc::SIGSTOP);
    let paused = Instant::now();
    let failed = outcome(&bus, &procs, 11, Duration::from_secs(15));
    assert_eq!(failed.state, tma::TaskStatus::STATE_FAILED);
    assert!(
        failed
            .error
            .contains("bridge stopped answering: no ARM_STATUS_"),
        "{}",
        failed.error
    );
    let took = paused.elapsed();
    assert!(
        took < Duration::from_secs(6),
        "failed {took:?} after the pause (timeout 2 s)"
    );
    only_holds_after_the_failure(&bus);
    procs.signal("sim", libc::SIGCONT);
    std::thread::sleep(Duration::from_secs(1));
    arms_stand_still(&bus, Duration::from_secs(1));
    assert!(procs.is_running("gmp"), "{}", procs.stderr_of("gmp"));
}

#[test]
fn an_arm_off_its_plan_beyond_the_tolerance_stops_the_run() {
    let url = unique_url();
    let bus = Recorder::start(&url);
    let mut procs = Processes::new("gmp_failures-tracking", &url);
    // The simulated servo lags its setpoint by a few mrad while moving.
    cell(
        &mut procs,
        &bus,
        &["--speed", "max"],
        &["--tracking-tolerance-rad", "0.0005"],
    );
    send_task(&bus, 12, SEED);
    executing_past(&bus, &procs, 12, 0.0);
    let failed = outcome(&bus, &procs, 12, Duration::from_secs(30));
    assert_eq!(failed.state, tma::TaskStatus::STATE_FAILED);
    assert!(
        failed.error.contains("left its plan: joint")
            && failed
                .error
                .contains("(tolerance 0.0005 rad); motion stopped"),
        "{}",
        failed.error
    );
    assert!(
        failed.pieces_placed < failed.pieces_total,
        "stopped before the end: {}/{}",
        failed.pieces_placed,
        failed.pieces_total
    );
    only_holds_after_the_failure(&bus);
    std::thread::sleep(Duration::from_millis(500));
    arms_stand_still(&bus, Duration::from_millis(500));
}

#[test]
fn a_refused_trajectory_fails_the_task_with_the_bridges_reason() {
    let url = unique_url();
    let bus = Recorder::start(&url);
    let mut procs = Processes::new("gmp_failures-refused", &url);
    // The GMP starts plans 0.5 s ahead of the bridge clock.
    cell(
        &mut procs,
        &bus,
        &["--speed", "max", "--max-ahead-s", "0.1"],
        &[],
    );
    send_task(&bus, 13, SEED);
    let failed = outcome(&bus, &procs, 13, Duration::from_secs(60));
    assert_eq!(failed.state, tma::TaskStatus::STATE_FAILED);
    assert!(
        failed
            .error
            .contains("the bridge refused the trajectory of arm")
            && failed.error.contains("ahead of the bridge clock"),
        "{}",
        failed.error
    );
    for arm in ARMS {
        let gripper = channels::gripper_command(arm);
        assert_eq!(bus.count(&gripper), 0, "{gripper} after a refusal");
    }
    assert_eq!(failed.pieces_placed, 0);
}
