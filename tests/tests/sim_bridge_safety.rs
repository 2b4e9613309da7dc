//! REAL-TIME TESTS: `tma-sim-bridge --speed 1.0` on a udpm URL of its own per
//! test, judged by wall-clock silences (3–5 s each, under 20 s on a loaded
//! machine). The sim bridge
//! rehearses the real cell's safety, as `tma-hw-bridge` does it:
//! * the global motion planner (the real `tma-global-motion-planner`
//!   process) is SIGKILLed while both arms move: the bridge notices the
//!   silence of its heartbeat after 1 s of wall time, brakes both arms at the
//!   URDF's acceleration limits and holds, `HOLDING` naming the lost heartbeat;
//! * `TMA_ESTOP` engaged while an arm cruises: braking from the next physics
//!   step, the setpoint at rest within v/a_max plus one status gap, the
//!   measured joints settled shortly after, trajectories refused; released:
//!   `IDLE`, and a new trajectory runs.

use std::time::{Duration, Instant};
use tma_integration_tests::cell_tasks::MODELS;
use tma_integration_tests::realtime::one_at_a_time;
use tma_integration_tests::sim::{first_status, TIMEOUT};
use tma_integration_tests::{unique_url, Processes, Recorder};
use tma_lcmtypes::tma::{ArmStatus, Estop, JointTrajectory};
use tma_lcmtypes::{channels, Message};

const ARMS: [&str; 2] = ["left", "right"];
/// Cruise speeds, rad/s, of joints 0 and 6 (acceleration limits 8 and 20 rad/s²).
const CRUISE: [f64; 7] = [0.6, 0.0, 0.0, 0.0, 0.0, 0.0, 1.0];
/// From CRUISE to rest at the URDF's limits: max_j v_j / a_j, s.
const BRAKE_S: f64 = 0.075;
/// The longest gap between two `ARM_STATUS`, s: 5 ms at the cell's 5 ms
/// physics step; 6 ms with a 2 ms step (alternately 4 and 6 ms apart).
const STATUS_GAP_S: f64 = 0.006;
/// "Still": no joint faster than this between two statuses (measured
/// positions), rad/s. The servo holding a fixed setpoint settles
/// exponentially; this is 0.06°/s, far below any commanded motion.
const STILL_RAD_S: f64 = 1e-3;

/// From rest at `q0`: up to `v` in 0.25 s (well inside the acceleration
/// limits), `cruise_s` at `v`, down to rest in 0.25 s; starts on receipt.
fn cruise(id: i64, arm: &str, q0: &[f64], v: &[f64; 7], cruise_s: f64) -> JointTrajectory {
    let r = 0.25;
    let at = |d: f64| -> Vec<f64> { q0.iter().zip(v).map(|(q, v)| q + v * d).collect() };
    JointTrajectory {
        utime: tma_bus::runtime::now_utime(),
        trajectory_id: id,
        arm: arm.into(),
        start_utime: 0,
        num_points: 4,
        num_joints: 7,
        time_s: vec![0.0, r, r + cruise_s, 2.0 * r + cruise_s],
        position: vec![
            q0.to_vec(),
            at(0.5 * r),
            at(0.5 * r + cruise_s),
            at(r + cruise_s),
        ],
        velocity: vec![vec![0.0; 7], v.to_vec(), v.to_vec(), vec![0.0; 7]],
        ..Default::default()
    }
}

/// Largest joint speed between two statuses, from `field` (positions), rad/s.
fn speed(a: &ArmStatus, b: &ArmStatus, field: fn(&ArmStatus) -> &[f64]) -> f64 {
    let dt = b.bridge_time_s - a.bridge_time_s;
    field(a)
        .iter()
        .zip(field(b))
        .map(|(x, y)| (y - x).abs() / dt)
        .fold(0.0, f64::max)
}

fn measured(s: &ArmStatus) -> &[f64] {
    &s.position
}

fn commanded(s: &ArmStatus) -> &[f64] {
    &s.commanded
}

/// Every `ARM_STATUS_<arm>` so far with its arrival time.
fn statuses(bus: &Recorder, arm: &str) -> Vec<(Instant, ArmStatus)> {
    let ch = channels::arm_status(arm);
    bus.all()
        .into_iter()
        .filter(|r| r.channel == ch)
        .filter_map(|r| Some((r.at, ArmStatus::decode(&r.data).ok()?)))
        .collect()
}

/// The first status from which on every later one is still (measured), if any.
fn still_from(list: &[(Instant, ArmStatus)]) -> Option<usize> {
    let mut from = None;
    for i in 1..list.len() {
        if speed(&list[i - 1].1, &list[i].1, measured) < STILL_RAD_S {
            from.get_or_insert(i);
        } else {
            from = None;
        }
    }
    from
}

fn sim_bridge(procs: &mut Processes) {
    procs.spawn(
        "sim",
        "tma-sim-bridge",
        &["--models", MODELS, "--speed", "1.0"],
    );
}

/// Kill the GMP with SIGKILL while both arms move: within 1.5 s of the kill
/// both arms stand still (measured, < 1e-3 rad/s) and say HOLDING naming
/// the lost heartbeat. (1 s timeout, the last heartbeat up to 0.2 s before
/// the kill, 75 ms of braking, then the servo settling.)
#[test]
fn a_killed_global_motion_planner_stops_both_arms_within_1_5_s() {
    let _rt = one_at_a_time();
    let url = unique_url();
    let bus = Recorder::start(&url);
    let mut procs = Processes::new("sim_safety-gmp-killed", &url);
    sim_bridge(&mut procs);
    procs.spawn("gmp", "tma-global-motion-planner", &["--models", MODELS]);
    assert!(
        bus.wait_heartbeat("tma-global-motion-planner", None, Duration::from_secs(60)),
        "{}",
        procs.stderr_of("gmp")
    );
    assert!(
        bus.wait_heartbeat("tma-sim-bridge", Some("ready"), Duration::from_secs(60)),
        "{}",
        procs.stderr_of("sim")
    );
    let mut starts = Vec::new();
    for (i, arm) in ARMS.iter().enumerate() {
        let q0 = first_status(&procs, &bus, arm).position;
        let id = 1 + i as i64;
        bus.publish(
            &channels::arm_trajectory(arm),
            &cruise(id, arm, &q0, &CRUISE, 2.0),
        );
        starts.push(id);
    }
    for (arm, id) in ARMS.iter().zip(&starts) {
        let s = bus
            .wait_for::<ArmStatus>(&channels::arm_status(arm), TIMEOUT, |s| {
                s.trajectory_id == *id
                    && (s.state == ArmStatus::STATE_REFUSED
                        || (s.state == ArmStatus::STATE_EXECUTING && s.progress > 0.2))
            })
            .unwrap_or_else(|| panic!("{arm} does not cruise: {}", procs.stderr_of("sim")));
        assert_eq!(s.state, ArmStatus::STATE_EXECUTING, "{arm}: {}", s.message);
    }
    procs.signal("gmp", libc::SIGKILL);
    let killed = Instant::now();
    std::thread::sleep(Duration::from_millis(2000));
    assert!(procs.is_running("sim"), "{}", procs.stderr_of("sim"));
    for arm in ARMS {
        let list = statuses(&bus, arm);
        let at = |i: usize| list[i].0.saturating_duration_since(killed).as_secs_f64();
        let held = list
            .iter()
            .position(|(t, s)| *t > killed && s.state == ArmStatus::STATE_HOLDING)
            .unwrap_or_else(|| panic!("{arm} never held: {}", procs.stderr_of("sim")));
        let s = &list[held].1;
        assert!(
            s.message
                .starts_with("holding: lost heartbeat of tma-global-motion-planner: none for"),
            "{arm}: {}",
            s.message
        );
        let moving = speed(&list[held - 2].1, &list[held - 1].1, commanded);
        assert!(moving > 0.9, "{arm} was moving ({moving} rad/s) when held");
        let still = still_from(&list).unwrap_or_else(|| panic!("{arm} never still"));
        assert!(still > held, "{arm}: still only after the hold");
        let rest = list[held..]
            .windows(2)
            .position(|w| w[0].1.commanded == w[1].1.commanded)
            .map(|i| held + i)
            .expect("setpoint at rest");
        println!(
            "{arm}: HOLDING {:.3} s after the kill ({}), setpoint at rest {:.1} ms after the hold, \
             measured still (< {STILL_RAD_S} rad/s) {:.3} s after the kill",
            at(held),
            s.message,
            (list[rest].1.bridge_time_s - list[held].1.bridge_time_s) * 1e3,
            at(still)
        );
        assert!(
            at(still) < 1.5,
            "{arm} still only {:.3} s after the kill",
            at(still)
        );
        assert!(
            list[still..]
                .iter()
                .all(|(_, s)| s.state == ArmStatus::STATE_HOLDING),
            "{arm} held to the end"
        );
    }
}

/// E-stop while the left arm cruises at 0.6 rad/s (joint 0) and 1.0 rad/s
/// (joint 6): the first status of the hold already shows the commanded
/// speed lower; braking started at a physics step between the last
/// status before it and that one (found from the setpoint's shortfall
/// a·τ²/2 behind the cruise line); the setpoint at rest within v/a_max =
/// 75 ms + one status gap (6 ms) of that start; the measured joints still
/// within 0.6 s of it (the servo settling on the fixed setpoint, measured
/// 0.36 s; the physics runs on simulated time, so this does not vary with
/// the load, and 0.6 s leaves 1.6×). Trajectories are refused meanwhile;
/// release → IDLE, and a new trajectory runs.
#[test]
fn an_e_stop_brakes_at_the_acceleration_limits_refuses_and_releases() {
    let _rt = one_at_a_time();
    let url = unique_url();
    let bus = Recorder::start(&url);
    let mut procs = Processes::new("sim_safety-estop", &url);
    sim_bridge(&mut procs);
    let status = channels::arm_status("left");
    let q0 = first_status(&procs, &bus, "left").position;
    bus.publish(
        &channels::arm_trajectory("left"),
        &cruise(7, "left", &q0, &CRUISE, 2.0),
    );
    let s = bus
        .wait_for::<ArmStatus>(&status, TIMEOUT, |s| {
            s.trajectory_id == 7
                && (s.state == ArmStatus::STATE_REFUSED
                    || (s.state == ArmStatus::STATE_EXECUTING && s.progress > 0.3))
        })
        .unwrap_or_else(|| panic!("no cruise: {}", procs.stderr_of("sim")));
    assert_eq!(s.state, ArmStatus::STATE_EXECUTING, "{}", s.message);
    let estop = |engaged| Estop {
        utime: tma_bus::runtime::now_utime(),
        engaged,
        source: "sim_bridge_safety".into(),
        reason: "drill".into(),
        ..Default::default()
    };
    bus.publish(channels::ESTOP, &estop(true));
    let why = "e-stop engaged by \"sim_bridge_safety\": drill";
    let first = bus
        .wait_for::<ArmStatus>(&status, TIMEOUT, |s| s.state == ArmStatus::STATE_HOLDING)
        .unwrap_or_else(|| panic!("no hold: {}", procs.stderr_of("sim")));
    assert_eq!(first.message, why);
    std::thread::sleep(Duration::from_millis(1000));
    let list: Vec<ArmStatus> = statuses(&bus, "left").into_iter().map(|x| x.1).collect();
    let h = list
        .iter()
        .position(|s| s.state == ArmStatus::STATE_HOLDING)
        .expect("held");
    let (pp, p, s_h) = (&list[h - 2], &list[h - 1], &list[h]);
    let cruise_v = speed(pp, p, commanded);
    let first_v = speed(p, s_h, commanded);
    assert!(
        (cruise_v - 1.0).abs() < 1e-6,
        "cruising at {cruise_v} rad/s"
    );
    // Joint 0 (8 rad/s²): the shortfall behind the cruise line gives the start.
    let line = p.commanded[0] + CRUISE[0] * (s_h.bridge_time_s - p.bridge_time_s);
    let shortfall = line - s_h.commanded[0];
    let start = s_h.bridge_time_s - (2.0 * shortfall / 8.0).sqrt();
    println!(
        "e-stop: commanded speed {cruise_v:.4} → {first_v:.4} rad/s at the first held status; \
         braking from {:.1} ms after the last status before it (that gap {:.1} ms)",
        (start - p.bridge_time_s) * 1e3,
        (s_h.bridge_time_s - p.bridge_time_s) * 1e3
    );
    assert!(
        shortfall > 0.0 && first_v < cruise_v - 1e-3,
        "braking already"
    );
    assert!(
        start >= p.bridge_time_s - 1e-4 && start < s_h.bridge_time_s,
        "braking started between the two statuses: {start}"
    );
    let rest = (h..list.len() - 1)
        .find(|&i| list[i].commanded == list[i + 1].commanded)
        .expect("setpoint at rest");
    let rest_s = list[rest].bridge_time_s - start;
    let still = (h..list.len() - 1)
        .find(|&i| {
            list[i..]
                .windows(2)
                .all(|w| speed(&w[0], &w[1], measured) < STILL_RAD_S)
        })
        .expect("measured still");
    let still_s = list[still].bridge_time_s - start;
    println!(
        "e-stop: setpoint at rest {:.1} ms after braking began (bound {:.1} ms), \
         measured still (< {STILL_RAD_S} rad/s) after {:.3} s",
        rest_s * 1e3,
        (BRAKE_S + STATUS_GAP_S) * 1e3,
        still_s
    );
    assert!(rest_s <= BRAKE_S + STATUS_GAP_S + 1e-6, "{rest_s} s");
    assert!(
        rest_s >= BRAKE_S - 1e-6,
        "not faster than the limits: {rest_s} s"
    );
    assert!(still_s < 0.6, "measured still after {still_s} s");
    assert!(
        bus.wait_heartbeat(
            "tma-sim-bridge",
            Some(&format!("holding: {why}")),
            Duration::from_secs(5)
        ),
        "the heartbeat says why"
    );
    // Refused while engaged.
    let q1 = list.last().expect("statuses").position.clone();
    let back = tma_integration_tests::moves::cubic(8, "left", &q1, &q0, 3.0, 31, 0);
    bus.publish(&channels::arm_trajectory("left"), &back);
    let refused = bus
        .wait_for::<ArmStatus>(&status, TIMEOUT, |s| s.trajectory_id == 8)
        .expect("an answer");
    assert_eq!(refused.state, ArmStatus::STATE_REFUSED);
    assert_eq!(
        refused.message,
        format!("refused trajectory 8: refused while holding: {why}")
    );
    // From here on only what follows the release.
    bus.clear();
    bus.publish(channels::ESTOP, &estop(false));
    let idle = bus
        .wait_for::<ArmStatus>(&status, TIMEOUT, |s| s.state == ArmStatus::STATE_IDLE)
        .expect("released");
    assert_eq!(idle.message, "e-stop released; waiting for a trajectory");
    assert!(bus.wait_heartbeat("tma-sim-bridge", Some("ready"), Duration::from_secs(5)));
    let back = tma_integration_tests::moves::cubic(9, "left", &idle.position, &q0, 1.0, 11, 0);
    bus.publish(&channels::arm_trajectory("left"), &back);
    let done = bus
        .wait_for::<ArmStatus>(&status, TIMEOUT, |s| {
            s.trajectory_id == 9 && s.progress >= 1.0
        })
        .unwrap_or_else(|| panic!("the new trajectory runs: {}", procs.stderr_of("sim")));
    assert_eq!(done.state, ArmStatus::STATE_IDLE, "{}", done.message);
}
