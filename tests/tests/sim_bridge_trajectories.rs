//! `tma-sim-bridge` as a process on a udpm URL of its own per test:
//! trajectories over `ARM_TRAJECTORY_LEFT`, executed on the bridge clock
//! (progress 0 → 1, the arm at the target) or refused with a reason while the
//! arm holds; undecodable bytes are dropped and the bridge goes on.

use std::time::Instant;
use tma_integration_tests::moves::{cubic, max_abs_diff};
use tma_integration_tests::sim::{bridge, first_status, TIMEOUT};
use tma_lcmtypes::channels;
use tma_lcmtypes::tma::{ArmStatus, JointTrajectory};

/// Tolerances: progress reported by every status lies on one line of slope
/// 1/duration in bridge time (1 ms); progress 1 within 10 ms of the planned end;
/// measured joints within 2 mrad of the target 0.5 s after the end.
#[test]
fn a_trajectory_executes_with_progress_from_0_to_1_on_the_bridge_clock() {
    let (procs, bus) = bridge("sim_executes", &["--speed", "max"]);
    let status = channels::arm_status("left");
    let s0 = first_status(&procs, &bus, "left");
    assert_eq!(s0.state, ArmStatus::STATE_IDLE, "{}", s0.message);
    let q0 = s0.position.clone();
    let delta = [0.3, -0.2, 0.2, 0.3, -0.3, -0.2, 0.4];
    let q1: Vec<f64> = q0.iter().zip(delta).map(|(a, d)| a + d).collect();
    let duration = 3.0;
    let msg = cubic(11, "left", &q0, &q1, duration, 31, 0);
    bus.publish(&channels::arm_trajectory("left"), &msg);
    let done = bus
        .wait_for::<ArmStatus>(&status, TIMEOUT, |s| {
            s.trajectory_id == 11 && s.progress >= 1.0
        })
        .unwrap_or_else(|| panic!("the trajectory finishes: {}", procs.stderr_of("sim")));
    // Idle at --speed max: the clock runs in real time, not as fast as it can.
    let idle_from = Instant::now();
    let line: Vec<(f64, f64)> = bus
        .decoded::<ArmStatus>(&status)
        .iter()
        .take_while(|s| s.bridge_time_s < done.bridge_time_s)
        .filter(|s| {
            s.trajectory_id == 11
                && s.state == ArmStatus::STATE_EXECUTING
                && s.progress > 0.0
                && s.progress < 1.0
        })
        .map(|s| (s.bridge_time_s, s.progress))
        .collect();
    assert!(line.len() > 100, "only {} executing statuses", line.len());
    let start = line[0].0 - line[0].1 * duration;
    for &(t, p) in &line {
        assert!(
            (t - p * duration - start).abs() < 1e-3,
            "progress {p} at {t}, start {start}"
        );
    }
    let planned_end = start + duration;
    println!(
        "bus tracking: finished at {:.4} s, planned {planned_end:.4} s",
        done.bridge_time_s
    );
    assert!(done.bridge_time_s >= planned_end - 1e-3 && done.bridge_time_s <= planned_end + 0.01);
    let settled = bus
        .wait_for::<ArmStatus>(&status, TIMEOUT, |s| {
            s.bridge_time_s > done.bridge_time_s + 0.5
        })
        .expect("status after the end");
    let wall = idle_from.elapsed().as_secs_f64();
    assert!(
        wall > 0.35,
        "0.5 s of idle bridge time in {wall} s of wall time"
    );
    let err = max_abs_diff(&settled.position, &q1);
    println!("bus tracking: final joint error {err:.2e} rad");
    assert!(err < 2e-3, "{err} rad from the target");
    assert_eq!(settled.state, ArmStatus::STATE_IDLE);
    assert_eq!(settled.progress, 1.0);
}

/// Every kind of bad input is refused with a reason, and the arm holds still
/// (within 1 mrad) meanwhile; undecodable bytes are dropped with a warning
/// naming the channel, and the bridge goes on.
#[test]
fn bad_trajectories_are_refused_with_a_reason_and_the_arm_holds() {
    let (mut procs, bus) = bridge("sim_refuses", &["--speed", "max"]);
    let status = channels::arm_status("left");
    let q0 = first_status(&procs, &bus, "left").position;
    let ch = channels::arm_trajectory("left");
    let good = |id| {
        let to: Vec<f64> = q0.iter().map(|q| q + 0.05).collect();
        cubic(id, "left", &q0, &to, 1.0, 11, 0)
    };
    let mut cases: Vec<(&str, JointTrajectory)> = Vec::new();
    let mut m = good(101);
    m.num_joints = 6;
    for r in m.position.iter_mut().chain(m.velocity.iter_mut()) {
        r.truncate(6);
    }
    cases.push(("num_joints 6", m));
    let mut m = good(102);
    m.position[4][2] = f64::NAN;
    cases.push(("not finite", m));
    let far: Vec<f64> = q0
        .iter()
        .enumerate()
        .map(|(j, &q)| if j == 0 { 3.1 } else { q })
        .collect();
    cases.push((
        "breaks the position limit",
        cubic(103, "left", &q0, &far, 30.0, 31, 0),
    ));
    let away: Vec<f64> = q0.iter().map(|q| q - 0.3).collect();
    cases.push(("starts away", cubic(104, "left", &away, &q0, 2.0, 11, 0)));
    let mut m = good(105);
    m.num_points = 0;
    m.time_s.clear();
    m.position.clear();
    m.velocity.clear();
    cases.push(("num_points 0", m));
    let mut m = good(106);
    m.time_s[3] = m.time_s[2];
    cases.push(("does not come after", m));
    let mut m = good(107);
    m.arm = "right".into();
    cases.push(("on the channel of", m));
    let fast: Vec<f64> = q0.iter().map(|q| q - 0.5).collect();
    cases.push((
        "breaks the velocity limit",
        cubic(108, "left", &q0, &fast, 0.2, 11, 0),
    ));
    let mut m = good(109);
    m.start_utime = tma_bus::runtime::now_utime();
    cases.push(("start_utime is on the bridge clock", m));
    for (reason, msg) in &cases {
        bus.publish(&ch, msg);
        let id = msg.trajectory_id;
        let s = bus
            .wait_for::<ArmStatus>(&status, TIMEOUT, |s| s.trajectory_id == id)
            .unwrap_or_else(|| panic!("no status for {reason}: {}", procs.stderr_of("sim")));
        println!("{reason}: {}", s.message);
        assert_eq!(s.state, ArmStatus::STATE_REFUSED, "{reason}: {}", s.message);
        assert!(s.message.contains(reason), "{reason}: {}", s.message);
        assert_eq!(s.progress, 0.0);
        let moved = max_abs_diff(&s.position, &q0);
        assert!(moved < 1e-3, "{reason}: the arm moved {moved} rad");
    }
    let before = bus
        .decoded::<ArmStatus>(&status)
        .last()
        .expect("statuses so far")
        .bridge_time_s;
    bus.publish_raw(&ch, b"not a trajectory");
    let later = bus
        .wait_for::<ArmStatus>(&status, TIMEOUT, |s| s.bridge_time_s > before + 0.1)
        .expect("still publishing after the garbage");
    assert!(max_abs_diff(&later.position, &q0) < 1e-3);
    assert!(procs.is_running("sim"), "{}", procs.stderr_of("sim"));
    let log = procs.stderr_of("sim");
    assert!(
        log.lines()
            .any(|l| l.contains("undecodable") && l.contains(ch.as_str())),
        "no warning naming {ch}: {log}"
    );
    bus.publish(&ch, &good(110));
    let ok = bus
        .wait_for::<ArmStatus>(&status, TIMEOUT, |s| s.trajectory_id == 110)
        .expect("status");
    assert_eq!(ok.state, ArmStatus::STATE_EXECUTING, "{}", ok.message);
}
