//! Processes killed mid-task with SIGKILL, on a cell started by `tma
//! launch` from `launch/cell.toml` (its sim bridge at twice real time, so a
//! one-piece task executes for a few seconds), each task sent by `tma run
//! --attach`:
//!
//! * a motion planner, then the task planner, killed while the arms move:
//!   the GMP names it lost within its 1 s peer timeout and fails the task,
//!   both arms come to rest (the GMP's hold), nothing is commanded after the
//!   failure, `tma run` ends failed naming it; `tma launch` starts it again
//!   (`restart = true`); the arms are brought back to where the task found
//!   them (as an operator would: the plan starts there), and the same task
//!   sent again is done;
//! * the sim bridge killed while the arms move: `tma run` names it within
//!   1 s (its heartbeat), and the GMP fails the task when its statuses stop;
//! * (the bridge started again) the GMP killed while the arms move: `tma
//!   run` names it within 1 s, the bridge holds both arms naming it, and
//!   nothing is commanded after (the GMP holds the task, so it is not
//!   restarted). On the hardware bridge: `hw_safety.rs`.
//!
//! Real time: one at a time.

use serde_json::Value;
use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};
use tma_integration_tests::realtime::one_at_a_time;
use tma_integration_tests::{hw, launched, log_dir, unique_url, Processes, Recorder};
use tma_lcmtypes::channels;
use tma_lcmtypes::tma::{ArmStatus, Heartbeat, TaskStatus};

const LONG: Duration = Duration::from_secs(60);

/// `launch/cell.toml` with its sim bridge at twice real time, and restarted
/// when it dies (so the GMP case can follow the bridge case).
fn launch_file(dir: &Path) -> PathBuf {
    let speed = (r#""--speed", "max""#, r#""--speed", "2""#);
    let restart = (
        "bridge = \"sim\"\nready = true",
        "bridge = \"sim\"\nready = true\nrestart = true",
    );
    launched::variant(dir, "cell-x2.toml", &[speed, restart])
}

/// The latest heartbeat of `name`.
fn heartbeat(bus: &Recorder, name: &str) -> Option<Heartbeat> {
    bus.decoded::<Heartbeat>(channels::HEARTBEAT)
        .into_iter()
        .rev()
        .find(|h| h.name == name)
}

/// Starts `tma run --attach` for a one-piece task (seed 5, coordinated).
fn send_task(procs: &mut Processes, launch: &Path, label: &str) {
    let args = [
        "--pieces",
        "1",
        "--seed",
        "5",
        "--strategy",
        "coordinated",
        "--timeout-s",
        "120",
    ];
    launched::send(procs, launch, label, &args);
}

/// `tma run`'s exit code and JSON report.
fn report(procs: &mut Processes, label: &str) -> (Option<i32>, Value) {
    launched::report(procs, label, Duration::from_secs(150))
}

/// Waits for the arms to move under task execution, SIGKILLs `victim` (by
/// the pid in its heartbeat) and returns when.
fn kill_mid_task(bus: &Recorder, victim: &str) -> (Instant, i32) {
    bus.wait_for::<TaskStatus>(channels::TASK_STATUS, LONG, |s| {
        s.state == TaskStatus::STATE_EXECUTING && s.executed_s > 0.2
    })
    .expect("the task executing");
    let pid = heartbeat(bus, victim).expect("the victim's heartbeat").pid;
    // SAFETY: a plain kill(2) of a child of the launcher.
    assert_eq!(
        unsafe { libc::kill(pid, libc::SIGKILL) },
        0,
        "kill {victim} ({pid})"
    );
    (Instant::now(), pid)
}

/// Trajectories and gripper commands recorded (since the last clear).
fn commands(bus: &Recorder) -> usize {
    ["ARM_TRAJECTORY_", "GRIPPER_COMMAND_"]
        .iter()
        .flat_map(|c| ["LEFT", "RIGHT"].map(|arm| format!("{c}{arm}")))
        .map(|c| bus.count(&c))
        .sum()
}

/// Both arms at rest (every joint below 1e-3 rad/s) in a status after `from`.
fn arms_rest(bus: &Recorder) -> bool {
    ["left", "right"].iter().all(|arm| {
        bus.wait_for::<ArmStatus>(&channels::arm_status(arm), Duration::from_secs(3), |s| {
            s.num_joints == 7 && s.velocity.iter().all(|v| v.abs() < 1e-3)
        })
        .is_some()
    })
}

/// Every arm's measured joints now.
fn positions(bus: &Recorder) -> Vec<(String, Vec<f64>)> {
    ["left", "right"]
        .iter()
        .map(|arm| {
            let s = bus
                .wait_for::<ArmStatus>(&channels::arm_status(arm), LONG, |s| s.num_joints == 7)
                .expect("an arm status");
            (arm.to_string(), s.position)
        })
        .collect()
}

/// Brings every arm back to `home` in a 2 s move (signed by the harness).
fn go_back(bus: &Recorder, home: &[(String, Vec<f64>)], id: i64) {
    bus.clear();
    for ((arm, from), (_, to)) in positions(bus).iter().zip(home) {
        bus.publish(
            &channels::arm_trajectory(arm),
            &hw::segment(id, arm, from, to, 2.0, 0),
        );
    }
    for (arm, to) in home {
        let back = bus.wait_for::<ArmStatus>(&channels::arm_status(arm), LONG, |s| {
            s.trajectory_id == id
                && s.progress >= 1.0
                && s.position.iter().zip(to).all(|(a, b)| (a - b).abs() < 1e-3)
        });
        assert!(back.is_some(), "{arm} did not go back");
    }
}

/// A planner killed while the arms move: lost, held, failed, restarted, served.
fn a_planner_dies(procs: &mut Processes, bus: &Recorder, launch: &Path, victim: &str) {
    bus.clear();
    let home = positions(bus);
    send_task(procs, launch, &format!("run-{victim}"));
    let (killed, pid) = kill_mid_task(bus, victim);
    let failed = bus
        .wait_for::<TaskStatus>(channels::TASK_STATUS, Duration::from_secs(5), |s| {
            s.state == TaskStatus::STATE_FAILED
        })
        .unwrap_or_else(|| panic!("no FAILED after {victim} was killed"));
    let detected = killed.elapsed();
    assert!(failed.error.contains(victim), "{victim}: {}", failed.error);
    let sent = commands(bus);
    bus.clear();
    assert!(arms_rest(bus), "{victim}: the arms did not come to rest");
    std::thread::sleep(Duration::from_millis(500));
    let after = commands(bus);
    assert_eq!(after, 0, "{victim}: commanded after the failure");
    let (code, r) = report(procs, &format!("run-{victim}"));
    assert_ne!(code, Some(0), "{r}");
    assert!(r["error"].as_str().unwrap_or("").contains(victim), "{r}");
    eprintln!(
        "{victim} killed: FAILED after {:.2} s ({}), {sent} commands before it",
        detected.as_secs_f64(),
        failed.error
    );
    assert!(
        detected < Duration::from_millis(1600),
        "{victim}: detected after {detected:?}"
    );

    let back = bus.wait_for::<Heartbeat>(channels::HEARTBEAT, LONG, |h| {
        h.name == victim && h.pid != pid && h.state == "ready"
    });
    assert!(back.is_some(), "tma launch did not restart {victim}");
    go_back(bus, &home, 900 + victim.len() as i64);
    send_task(procs, launch, &format!("again-{victim}"));
    let (code, r) = report(procs, &format!("again-{victim}"));
    assert_eq!(
        code,
        Some(0),
        "{victim} restarted, the task sent again: {r}"
    );
    assert_eq!(r["state"], "done", "{r}");
}

#[test]
fn killed_planners_fail_the_task_and_hold_then_restart_and_serve_and_a_killed_bridge_or_gmp_is_named(
) {
    let _rt = one_at_a_time();
    let url = unique_url();
    let mut procs = Processes::new("process_kill", &url);
    let bus = Recorder::start(&url);
    let launch = launch_file(&log_dir("process_kill"));
    launched::launch(&mut procs, &bus, &launch);
    for victim in ["motion-planner-left", "task-planner"] {
        a_planner_dies(&mut procs, &bus, &launch, victim);
    }

    bus.clear();
    send_task(&mut procs, &launch, "run-bridge");
    let (killed, _) = kill_mid_task(&bus, "sim-bridge");
    let (code, r) = report(&mut procs, "run-bridge");
    let named = killed.elapsed();
    assert_ne!(code, Some(0), "{r}");
    assert!(
        r["error"].as_str().unwrap_or("").contains("sim-bridge"),
        "{r}"
    );
    let gmp = bus.wait_for::<TaskStatus>(channels::TASK_STATUS, Duration::from_secs(5), |s| {
        s.state == TaskStatus::STATE_FAILED
    });
    let gmp = gmp.expect("the GMP's FAILED once the bridge's statuses stopped");
    eprintln!(
        "sim-bridge killed: tma run ended after {:.2} s ({}); the GMP: {}",
        named.as_secs_f64(),
        r["error"],
        gmp.error
    );
    assert!(
        named < Duration::from_millis(1600),
        "tma run named the bridge after {named:?}"
    );

    let bridge = bus.wait_for::<Heartbeat>(channels::HEARTBEAT, LONG, |h| {
        h.name == "sim-bridge" && h.state == "ready"
    });
    assert!(
        bridge.is_some(),
        "tma launch did not restart the sim bridge: {}",
        procs.stderr_of("launch")
    );
    bus.clear();
    send_task(&mut procs, &launch, "run-gmp");
    let (killed, _) = kill_mid_task(&bus, "global-motion-planner");
    let holding = |s: &ArmStatus| {
        s.state == ArmStatus::STATE_HOLDING && s.message.contains("global-motion-planner")
    };
    for arm in ["left", "right"] {
        let held =
            bus.wait_for::<ArmStatus>(&channels::arm_status(arm), Duration::from_secs(3), holding);
        assert!(held.is_some(), "{arm} not held after the GMP was killed");
    }
    let held_after = killed.elapsed();
    let (code, r) = report(&mut procs, "run-gmp");
    let named = killed.elapsed();
    assert_ne!(code, Some(0), "{r}");
    assert!(
        r["error"]
            .as_str()
            .unwrap_or("")
            .contains("global-motion-planner"),
        "{r}"
    );
    bus.clear();
    assert!(arms_rest(&bus), "the arms did not come to rest");
    std::thread::sleep(Duration::from_millis(500));
    let after = commands(&bus);
    assert_eq!(after, 0, "commanded after the GMP died");
    eprintln!(
        "global-motion-planner killed: both arms held after {:.2} s, tma run ended after {:.2} s ({})",
        held_after.as_secs_f64(),
        named.as_secs_f64(),
        r["error"]
    );
    assert!(
        held_after < Duration::from_millis(1600),
        "held after {held_after:?}"
    );
}
