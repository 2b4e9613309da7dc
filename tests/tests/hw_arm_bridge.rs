//! The hardware bridge against the emulated drake-iiwa-driver, as separate
//! processes on a udpm URL of their own per test: execution, start-up rules,
//! and every hold and refusal reported with its reason on ARM_STATUS_LEFT.

use std::time::{Duration, Instant};
use tma_hw_bridge::trajectory::Trajectory;
use tma_integration_tests::{hw, unique_url, Processes, Recorder};
use tma_lcmtypes::drake::{LcmtIiwaCommand, LcmtIiwaStatus};
use tma_lcmtypes::tma::{ArmStatus, Estop, Heartbeat, JointTrajectory};

const BRIDGE: &str = "tma-hw-bridge";
const DRIVER: &str = "tma-iiwa-driver-emu";
const LONG: Duration = Duration::from_secs(30);

/// Driver emulator and bridge on a URL of their own; the bridge's stale
/// limit is generous unless a test is about it (the machine may be loaded).
fn cell(test: &str, bridge_args: &[&str]) -> (Processes, Recorder, Vec<f64>) {
    let url = unique_url();
    let mut p = Processes::new(test, &url);
    let rec = Recorder::start(&url);
    p.spawn("driver", DRIVER, &[]);
    let mut args = vec!["--stale-after-s", "0.5"];
    args.extend_from_slice(bridge_args);
    p.spawn("bridge", BRIDGE, &args);
    // Commanding has begun once a command came back and the status says IDLE.
    let s = rec
        .wait_for::<ArmStatus>("ARM_STATUS_LEFT", LONG, |s| {
            s.num_joints == 7 && rec.count("IIWA_COMMAND") > 0
        })
        .unwrap_or_else(|| {
            panic!(
                "bridge never reported the left arm: {}",
                p.stderr_of("bridge")
            )
        });
    (p, rec, s.position)
}

/// A move of the left arm from `from` by `moves` (joint, offset) in `dur` s.
fn traj(
    id: i64,
    from: &[f64],
    moves: &[(usize, f64)],
    dur: f64,
    start_utime: i64,
) -> JointTrajectory {
    let mut to = from.to_vec();
    for (j, d) in moves {
        to[*j] += d;
    }
    hw::segment(id, "left", from, &to, dur, start_utime)
}

/// Publishes `msg` (again each second: it is refused while a hold or the
/// start-up window lasts) until a status for it satisfies `pred`.
fn send_until(rec: &Recorder, msg: &JointTrajectory, pred: impl Fn(&ArmStatus) -> bool) -> bool {
    rec.publish_until(
        "ARM_TRAJECTORY_LEFT",
        msg,
        Duration::from_secs(1),
        "ARM_STATUS_LEFT",
        LONG,
        |s: &ArmStatus| s.trajectory_id == msg.trajectory_id && pred(s),
    )
    .is_some()
}

/// Sends trajectory `id`, a 6 s move of joint 0 from `start`, and waits
/// until the bridge executes it.
fn start_slow_move(rec: &Recorder, id: i64, start: &[f64]) {
    rec.publish("ARM_TRAJECTORY_LEFT", &traj(id, start, &[(0, 0.4)], 6.0, 0));
    status_where(rec, |s| {
        s.trajectory_id == id && s.state == ArmStatus::STATE_EXECUTING
    })
    .expect("accepted");
}

/// Sends trajectory `id`, a small move from `from`, and asserts that the
/// bridge refuses it saying `why`.
fn assert_refused(rec: &Recorder, id: i64, from: &[f64], why: &str) {
    rec.publish("ARM_TRAJECTORY_LEFT", &traj(id, from, &[(0, 0.05)], 1.0, 0));
    let s = status_where(rec, |s| s.trajectory_id == id).expect("answered");
    assert_eq!(s.state, ArmStatus::STATE_REFUSED);
    assert!(s.message.contains(why), "{}", s.message);
}

fn status_where(rec: &Recorder, pred: impl Fn(&ArmStatus) -> bool) -> Option<ArmStatus> {
    rec.wait_for::<ArmStatus>("ARM_STATUS_LEFT", LONG, pred)
}

#[test]
fn a_trajectory_executes_through_the_bridge_and_setpoints_never_jump() {
    let (mut p, rec, start) = cell("execute", &[]);
    let statuses = rec.decoded::<LcmtIiwaStatus>("IIWA_STATUS");
    assert_eq!(
        statuses[0].utime, -1,
        "the emulator starts unsynchronised, as the driver does"
    );
    let first_status = statuses
        .iter()
        .find(|s| s.utime > 0)
        .cloned()
        .expect("synchronised");
    let first_cmd = rec.decoded::<LcmtIiwaCommand>("IIWA_COMMAND")[0].clone();
    assert!(
        first_cmd.utime - first_status.utime
            >= (tma_wire::drake_driver::START_COMMAND_GUARD_S * 1e6) as i64,
        "first command {} µs after the first status",
        first_cmd.utime - first_status.utime
    );
    assert_eq!(first_cmd.joint_position.len(), 14);
    assert!(
        first_cmd.joint_position.iter().all(|q| *q != 0.0),
        "never commands zero"
    );
    let right0 = first_cmd.joint_position[7..].to_vec();

    let msg = traj(11, &start, &[(0, 0.3), (3, -0.2)], 1.5, 0);
    let expected = Trajectory::from(
        tma_wire::Admission::iiwa14()
            .admit(&msg, "left", &start, 0)
            .unwrap(),
    );
    rec.publish("ARM_TRAJECTORY_LEFT", &msg);
    status_where(&rec, |s| {
        s.trajectory_id == 11 && s.state == ArmStatus::STATE_EXECUTING
    })
    .expect("trajectory accepted");
    let done = status_where(&rec, |s| {
        s.trajectory_id == 11 && s.state == ArmStatus::STATE_IDLE
    })
    .expect("trajectory finished");
    assert_eq!(done.progress, 1.0);
    assert!((done.commanded[0] - (start[0] + 0.3)).abs() < 1e-9);
    // The emulator tracks directly: the arm is where it was sent.
    let at_rest = status_where(&rec, |s| (s.position[3] - (start[3] - 0.2)).abs() < 1e-6);
    assert!(at_rest.is_some(), "the arm got there");

    let cmds = rec.decoded::<LcmtIiwaCommand>("IIWA_COMMAND");
    hw::assert_no_jumps(&cmds);
    // t = 0 is the last command still at the start; later ones follow the curve.
    let moving = cmds
        .iter()
        .position(|c| c.joint_position[0] != start[0])
        .expect("moved");
    let u0 = cmds[moving - 1].utime;
    let (mut q, mut qd) = ([0.0; 7], [0.0; 7]);
    let mut worst = 0.0f64;
    for c in &cmds[moving..] {
        expected.sample((c.utime - u0) as f64 * 1e-6, &mut q, &mut qd);
        for (a, b) in c.joint_position.iter().zip(&q) {
            worst = worst.max((a - b).abs());
        }
        assert_eq!(c.joint_position[7..], right0[..], "the right arm holds");
    }
    assert!(worst < 0.02, "setpoints left the trajectory by {worst} rad");
    assert!(
        p.is_running("driver"),
        "driver emulator aborted: {}",
        p.stderr_of("driver")
    );
    assert!(
        p.is_running("bridge"),
        "bridge died: {}",
        p.stderr_of("bridge")
    );
}

#[test]
fn bad_trajectories_are_refused_with_the_reason_and_nothing_moves() {
    let (mut p, rec, start) = cell("refuse", &[]);
    let mut away = start.clone();
    away[1] += 0.2;
    // The bridge clock is the emulated controller's, not the host's.
    let last = rec
        .decoded::<ArmStatus>("ARM_STATUS_LEFT")
        .pop()
        .expect("status");
    let now = (last.bridge_time_s * 1e6).round() as i64;
    assert!(
        (now - tma_bus::runtime::now_utime()).abs() > 1_000_000_000_000,
        "the emulated controller's clock is far from the host's"
    );
    let mut six = traj(24, &start, &[(0, 0.1)], 1.0, 0);
    six.num_joints = 6;
    for row in six.position.iter_mut().chain(six.velocity.iter_mut()) {
        row.pop();
    }
    let cases = [
        (traj(21, &away, &[(0, 0.1)], 1.0, 0), "starts away"),
        (traj(22, &start, &[(0, 1.0)], 0.5, 0), "limit of joint 0"),
        (traj(23, &start, &[(0, 0.1)], 1.0, now - 5_000_000), "stale"),
        (six, "num_joints 6"),
        (
            traj(25, &start, &[(1, 3.0)], 20.0, 0),
            "position limit of joint 1",
        ),
    ];
    for (msg, why) in cases {
        let id = msg.trajectory_id;
        rec.publish("ARM_TRAJECTORY_LEFT", &msg);
        let s = status_where(&rec, |s| {
            s.trajectory_id == id && s.state == ArmStatus::STATE_REFUSED
        })
        .unwrap_or_else(|| panic!("trajectory {id} not refused"));
        assert!(
            s.message.contains(why),
            "trajectory {id}: {:?} does not say {why:?}",
            s.message
        );
        assert_eq!(s.commanded, start, "nothing moved");
    }
    // Bytes that are no message on the bridge's inputs are dropped, not fatal.
    for ch in [
        "IIWA_STATUS",
        "ARM_TRAJECTORY_LEFT",
        "TMA_ESTOP",
        "TMA_HEARTBEAT",
    ] {
        rec.publish_raw(ch, &[0xde, 0xad, 0xbe, 0xef]);
    }
    rec.clear();
    let s = status_where(&rec, |s| s.num_joints == 7).expect("still reporting");
    assert_eq!(s.commanded, start);
    assert!(p.is_running("bridge"), "{}", p.stderr_of("bridge"));
    let end = Instant::now() + LONG;
    while !p.stderr_of("bridge").contains("IIWA_STATUS dropped") && Instant::now() < end {
        std::thread::sleep(Duration::from_millis(20));
    }
    assert!(
        p.stderr_of("bridge").contains("IIWA_STATUS dropped"),
        "garbage status logged"
    );
    assert!(p.is_running("driver"), "{}", p.stderr_of("driver"));
}

#[test]
fn an_estop_holds_refuses_and_releases() {
    let (mut p, rec, start) = cell("estop", &[]);
    rec.publish(
        "ARM_TRAJECTORY_LEFT",
        &traj(31, &start, &[(0, 0.5)], 4.0, 0),
    );
    status_where(&rec, |s| s.trajectory_id == 31 && s.progress > 0.2).expect("moving");
    let stop = Estop {
        utime: 0,
        engaged: true,
        source: "test".into(),
        reason: "operator pressed it".into(),
        ..Default::default()
    };
    rec.publish("TMA_ESTOP", &stop);
    let held = status_where(&rec, |s| {
        s.state == ArmStatus::STATE_HOLDING && s.message.contains("e-stop")
    })
    .expect("holds and says why");
    assert!(
        held.message.contains("e-stop engaged") && held.message.contains("operator pressed it"),
        "{}",
        held.message
    );
    // Braked to rest short of the goal.
    std::thread::sleep(Duration::from_millis(500));
    let rest = rec
        .decoded::<ArmStatus>("ARM_STATUS_LEFT")
        .last()
        .cloned()
        .unwrap();
    assert!(
        rest.commanded[0] < start[0] + 0.45,
        "stopped before the end"
    );
    assert_refused(&rec, 32, &rest.position, "e-stop");
    rec.publish(
        "TMA_ESTOP",
        &Estop {
            engaged: false,
            ..stop
        },
    );
    let s = status_where(&rec, |s| {
        s.state == ArmStatus::STATE_IDLE && s.message.contains("released")
    })
    .expect("released");
    rec.publish(
        "ARM_TRAJECTORY_LEFT",
        &traj(33, &s.position, &[(0, 0.05)], 0.5, 0),
    );
    status_where(&rec, |s| {
        s.trajectory_id == 33 && s.state == ArmStatus::STATE_IDLE && s.progress == 1.0
    })
    .expect("runs again after release");
    assert!(p.is_running("driver"), "{}", p.stderr_of("driver"));
}

#[test]
fn a_silent_driver_makes_the_bridge_hold_and_say_so() {
    let (mut p, rec, start) = cell("stale", &["--stale-after-s", "0.1"]);
    start_slow_move(&rec, 41, &start);
    std::thread::sleep(Duration::from_millis(300));
    p.signal("driver", libc::SIGSTOP);
    let held = status_where(&rec, |s| {
        s.state == ArmStatus::STATE_HOLDING && s.message.contains("no IIWA_STATUS")
    });
    std::thread::sleep(Duration::from_millis(300));
    p.signal("driver", libc::SIGCONT);
    let held = held.expect("holds while the driver is silent");
    assert!(held.message.contains("limit 100 ms"), "{}", held.message);
    let back = status_where(&rec, |s| {
        s.state == ArmStatus::STATE_IDLE && s.message.contains("resumed")
    })
    .expect("back to idle when the driver speaks again");
    assert!(
        back.progress < 1.0,
        "the trajectory was stopped, not finished"
    );
    // Commands after the gap continue from the held setpoint: no jump.
    hw::assert_no_jumps(&rec.decoded::<LcmtIiwaCommand>("IIWA_COMMAND"));
    std::thread::sleep(Duration::from_millis(200));
    assert!(p.is_running("driver"), "{}", p.stderr_of("driver"));
}

#[test]
fn a_lost_planner_heartbeat_holds_only_after_it_was_seen() {
    let (mut p, rec, start) = cell(
        "heartbeat",
        &["--gmp-name", "test-gmp", "--gmp-timeout-s", "0.6"],
    );
    let url = rec.url().to_string();
    let beat = std::sync::Arc::new(std::sync::atomic::AtomicBool::new(true));
    let done = std::sync::Arc::new(std::sync::atomic::AtomicBool::new(false));
    let (b, d) = (beat.clone(), done.clone());
    let beater = std::thread::spawn(move || {
        let lcm = tma_bus::Lcm::new(&url).expect("open LCM");
        while !d.load(std::sync::atomic::Ordering::Relaxed) {
            if b.load(std::sync::atomic::Ordering::Relaxed) {
                let hb = Heartbeat {
                    utime: tma_bus::runtime::now_utime(),
                    name: "test-gmp".into(),
                    state: "running".into(),
                    pid: 1,
                    uptime_s: 0.0,
                    ..Default::default()
                };
                let _ = lcm.publish("TMA_HEARTBEAT", &hb);
            }
            std::thread::sleep(Duration::from_millis(100));
        }
    });
    start_slow_move(&rec, 51, &start);
    beat.store(false, std::sync::atomic::Ordering::Relaxed);
    // Not the start-up hold (also HOLDING): the one for the lost heartbeat.
    let held = status_where(&rec, |s| {
        s.state == ArmStatus::STATE_HOLDING && s.num_joints == 7 && s.message.contains("lost")
    })
    .expect("holds");
    assert!(
        held.message.contains("lost heartbeat of test-gmp"),
        "{}",
        held.message
    );
    assert_refused(&rec, 52, &held.position, "refused while holding");
    beat.store(true, std::sync::atomic::Ordering::Relaxed);
    let s = status_where(&rec, |s| {
        s.state == ArmStatus::STATE_IDLE && s.message.contains("back")
    })
    .expect("resumes");
    // The status may lag the hold being lifted by a cycle or two.
    let ok = send_until(&rec, &traj(53, &s.position, &[(0, 0.05)], 0.5, 0), |s| {
        s.state == ArmStatus::STATE_EXECUTING
    });
    assert!(ok, "accepted again");
    done.store(true, std::sync::atomic::Ordering::Relaxed);
    let _ = beater.join();
    assert!(p.is_running("driver"), "{}", p.stderr_of("driver"));
}

#[test]
fn a_restarted_driver_is_not_commanded_inside_its_start_up_guard() {
    let (mut p, rec, start) = cell("restart", &["--stale-after-s", "0.1"]);
    p.signal("driver", libc::SIGKILL);
    status_where(&rec, |s| {
        s.state == ArmStatus::STATE_HOLDING && s.message.contains("no IIWA_STATUS")
    })
    .expect("holds while no driver runs");
    // The new driver aborts on a command within 0.25 s of its first status.
    p.spawn("driver2", DRIVER, &[]);
    let back = status_where(&rec, |s| {
        s.state == ArmStatus::STATE_IDLE && s.message.contains("resumed")
    })
    .expect("resumes");
    // Until the start-up window has passed the trajectory is refused; retry.
    let ok = send_until(&rec, &traj(61, &back.position, &[(0, 0.1)], 0.5, 0), |s| {
        s.state == ArmStatus::STATE_IDLE && s.progress == 1.0
    });
    assert!(ok, "runs on the new driver");
    assert_eq!(
        back.position, start,
        "the new driver starts where the arm is"
    );
    assert!(
        p.is_running("driver2"),
        "the restarted driver aborted: {}",
        p.stderr_of("driver2")
    );
}
