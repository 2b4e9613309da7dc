//! The hardware bridge's holds over the bus, against the emulated
//! drake-iiwa-driver on a controller clock far from the host's and two
//! emulated Robotiq grippers (`tma_integration_tests::hw::emulated_cell`):
//! * the GMP killed by SIGKILL mid-execution: both arms stand still within
//!   1.5 s of the kill, holding with the lost heartbeat named, and nothing
//!   but the hold is commanded after;
//! * `TMA_ESTOP`: braking starts on the next driver cycle and the commanded
//!   joints are at rest within v / a_max + one cycle; trajectories are
//!   refused while it is engaged; released, the arm takes a new one.
//!
//! Real-time tests: the driver emulator runs at the wall clock.

use std::time::{Duration, Instant};
use tma_integration_tests::cell_tasks::{planners, send_task};
use tma_integration_tests::hw::{emulated_cell, segment};
use tma_integration_tests::realtime::one_at_a_time;
use tma_integration_tests::{unique_url, Processes, Recorder};
use tma_lcmtypes::{channels, tma, Message};

const SEED: u64 = 3;
const ARMS: [&str; 2] = ["left", "right"];

/// `ARM_STATUS_<ARM>` messages of `arm` received in `[from, to)`, in order.
fn statuses(bus: &Recorder, arm: &str, from: Instant, to: Instant) -> Vec<tma::ArmStatus> {
    let ch = channels::arm_status(arm);
    bus.all()
        .into_iter()
        .filter(|r| r.channel == ch && r.at >= from && r.at < to)
        .filter_map(|r| tma::ArmStatus::decode(&r.data).ok())
        .filter(|s| s.num_joints == 7)
        .collect()
}

fn max_diff(a: &[f64], b: &[f64]) -> f64 {
    a.iter()
        .zip(b)
        .map(|(x, y)| (x - y).abs())
        .fold(0.0, f64::max)
}

#[test]
fn the_arms_stand_still_within_1_5_s_of_the_gmp_being_killed() {
    let _rt = one_at_a_time();
    let url = unique_url();
    let mut procs = Processes::new("hw_gmp_killed", &url);
    let bus = Recorder::start(&url);
    emulated_cell(&mut procs, &bus, &[]);
    planners(&mut procs, &bus, &[]);
    let id = 71;
    send_task(&bus, id, SEED);
    bus.wait_for::<tma::TaskStatus>(channels::TASK_STATUS, Duration::from_secs(60), |s| {
        s.request_id == id && s.state == tma::TaskStatus::STATE_EXECUTING && s.executed_s > 1.0
    })
    .unwrap_or_else(|| panic!("not executing: {}", procs.stderr_of("gmp")));
    // Kill while an arm moves (not in a dwell), so standing still means something.
    bus.clear();
    bus.wait_for::<tma::ArmStatus>(
        &channels::arm_status("left"),
        Duration::from_secs(30),
        |s| s.velocity.iter().any(|v| v.abs() > 0.05),
    )
    .expect("the left arm moves");
    let moving_since = Instant::now();
    std::thread::sleep(Duration::from_millis(200));
    procs.signal("gmp", libc::SIGKILL);
    let killed = Instant::now();
    std::thread::sleep(Duration::from_millis(2500));
    let moved: f64 = {
        let before = statuses(&bus, "left", moving_since, killed);
        max_diff(&before[0].position, &before[before.len() - 1].position)
    };
    assert!(
        moved > 1e-3,
        "the left arm moved {moved} rad before the kill"
    );
    let still_from = killed + Duration::from_millis(1500);
    for arm in ARMS {
        let after = statuses(&bus, arm, still_from, Instant::now());
        assert!(after.len() > 100, "{arm}: {} statuses", after.len());
        let first = &after[0];
        for s in &after {
            assert!(
                max_diff(&s.position, &first.position) < 1e-6,
                "{arm} still moving 1.5 s after the kill: {:?} vs {:?}",
                s.position,
                first.position
            );
            assert!(max_diff(&s.commanded, &first.commanded) == 0.0);
        }
        let last = &after[after.len() - 1];
        assert_eq!(last.state, tma::ArmStatus::STATE_HOLDING, "{arm}");
        assert!(
            last.message
                .contains("lost heartbeat of tma-global-motion-planner"),
            "{arm}: {:?}",
            last.message
        );
    }
    // When did both arms come to rest? Report it (the bound is asserted above).
    let rest = ARMS
        .iter()
        .map(|arm| {
            let all = statuses(&bus, arm, killed, Instant::now());
            let end = &all[all.len() - 1].position;
            let last_moving = all.iter().rposition(|s| max_diff(&s.position, end) > 1e-6);
            last_moving.map_or(0.0, |k| all[k].bridge_time_s - all[0].bridge_time_s)
        })
        .fold(0.0, f64::max);
    eprintln!("both arms at rest {rest:.3} s (bridge clock) after the kill");
    assert!(procs.is_running("driver"), "{}", procs.stderr_of("driver"));
}

#[test]
fn estop_brakes_from_the_next_cycle_and_rests_within_v_over_a() {
    let _rt = one_at_a_time();
    let url = unique_url();
    let mut procs = Processes::new("hw_estop", &url);
    let bus = Recorder::start(&url);
    emulated_cell(&mut procs, &bus, &[]);
    let ch = channels::arm_status("left");
    let start = bus
        .wait_for::<tma::ArmStatus>(&ch, Duration::from_secs(10), |s| s.num_joints == 7)
        .expect("status");
    let mut to = start.commanded.clone();
    to[0] += 0.6;
    to[3] -= 0.6;
    // Peak speed 1.5 × 0.6 / 2 = 0.45 rad/s on joints 0 and 3.
    bus.publish(
        &channels::arm_trajectory("left"),
        &segment(1, "left", &start.commanded, &to, 2.0, 0),
    );
    bus.wait_for::<tma::ArmStatus>(&ch, Duration::from_secs(10), |s| {
        s.trajectory_id == 1 && s.progress >= 0.45
    })
    .expect("executing");
    let sent = Instant::now();
    bus.publish(
        channels::ESTOP,
        &tma::Estop {
            utime: 0,
            engaged: true,
            source: "hw_safety".into(),
            reason: "test".into(),
            ..Default::default()
        },
    );
    bus.wait_for::<tma::ArmStatus>(&ch, Duration::from_secs(5), |s| {
        s.state == tma::ArmStatus::STATE_HOLDING && s.message.contains("e-stop")
    })
    .expect("holding on the e-stop");
    std::thread::sleep(Duration::from_millis(400));
    let before = statuses(&bus, "left", sent - Duration::from_millis(100), sent);
    let after = statuses(&bus, "left", sent, Instant::now());
    let speed = |a: &tma::ArmStatus, b: &tma::ArmStatus, j: usize| {
        (b.commanded[j] - a.commanded[j]) / (b.bridge_time_s - a.bridge_time_s)
    };
    let n = before.len();
    let v0: Vec<f64> = (0..7)
        .map(|j| speed(&before[n - 2], &before[n - 1], j))
        .collect();
    assert!(v0[0].abs() > 0.3, "joint 0 moving at {} rad/s", v0[0]);
    // Statuses after the e-stop that advanced the driver clock.
    let cycles: Vec<&tma::ArmStatus> = after
        .iter()
        .filter(|s| s.bridge_time_s > before[n - 1].bridge_time_s + 1e-6)
        .collect();
    // The status of a cycle the bridge ran before the e-stop reached it can
    // arrive after `sent` (a loaded machine delays either message by a few
    // ms), so braking shows in the first or, at the latest, the second cycle.
    let a = tma_wire::Admission::iiwa14().limits().acceleration;
    let first = speed(&before[n - 1], cycles[0], 0);
    let second = speed(cycles[0], cycles[1], 0);
    assert!(
        first.abs().min(second.abs()) < v0[0].abs() - 0.5 * a[0] * 0.005,
        "braking starts on the next cycle: {first} then {second} rad/s after {} rad/s",
        v0[0]
    );
    let rest_at = cycles
        .windows(2)
        .find(|w| max_diff(&w[0].commanded, &w[1].commanded) == 0.0)
        .map(|w| w[0].bridge_time_s)
        .expect("at rest");
    let bound = (0..7).map(|j| v0[j].abs() / a[j]).fold(0.0, f64::max) + 0.005;
    let took = rest_at - before[n - 1].bridge_time_s;
    eprintln!("e-stop: commanded at rest {took:.4} s after, bound v/a + one cycle = {bound:.4} s");
    // One more status period of slack: the e-stop lands anywhere inside a cycle.
    assert!(
        took <= bound + 0.005,
        "at rest after {took} s, bound {bound} s"
    );
    let last = &after[after.len() - 1];
    assert!(
        max_diff(&last.position, &last.commanded) < 1e-4,
        "the measured joints settle on the commanded ones"
    );
    // Refused while engaged.
    let here = last.commanded.clone();
    let mut away = here.clone();
    away[0] -= 0.1;
    bus.publish(
        &channels::arm_trajectory("left"),
        &segment(2, "left", &here, &away, 1.0, 0),
    );
    let refused = bus
        .wait_for::<tma::ArmStatus>(&ch, Duration::from_secs(5), |s| s.trajectory_id == 2)
        .expect("answered");
    assert_eq!(refused.state, tma::ArmStatus::STATE_REFUSED);
    assert!(refused.message.contains("e-stop"), "{}", refused.message);
    // Released: a new trajectory runs.
    bus.publish(
        channels::ESTOP,
        &tma::Estop {
            utime: 0,
            engaged: false,
            source: "hw_safety".into(),
            reason: "done".into(),
            ..Default::default()
        },
    );
    bus.wait_for::<tma::ArmStatus>(&ch, Duration::from_secs(5), |s| {
        s.state == tma::ArmStatus::STATE_IDLE && s.message.contains("released")
    })
    .expect("released");
    bus.publish(
        &channels::arm_trajectory("left"),
        &segment(3, "left", &here, &away, 1.0, 0),
    );
    bus.wait_for::<tma::ArmStatus>(&ch, Duration::from_secs(5), |s| {
        s.trajectory_id == 3 && s.state == tma::ArmStatus::STATE_EXECUTING
    })
    .unwrap_or_else(|| panic!("not accepted: {}", procs.stderr_of("bridge")));
}
