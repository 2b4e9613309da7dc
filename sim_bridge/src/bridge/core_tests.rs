//! Unit tests of the bridge core on the real cell, in process (no bus):
//! admission refusals come from `tma_wire`, a refusal brakes within the
//! acceleration limits, a lost planner heartbeat (wall time) and the e-stop
//! hold, refuse and release; nothing is held without heartbeats.

use std::path::Path;

use tma_lcmtypes::tma::{ArmStatus, Estop, Heartbeat, JointTrajectory};
use tma_lcmtypes::{channels, Message};
use tma_wire::{Admission, AdmissionConfig, JointLimits};

use super::next_due;
use super::{BridgeOptions, SimBridge};
use crate::bridge::safety::HoldCause;
use crate::bridge::setup::{self, admission, build, PieceSource};

/// Wall clock of the tests, µs (any value far from 0 would do).
const T0: i64 = 1_700_000_000_000_000;
/// Left arm cruise speeds, rad/s: joints 0 and 6 (limits 8 and 20 rad/s²).
const CRUISE: [f64; 7] = [0.6, 0.0, 0.0, 0.0, 0.0, 0.0, 1.0];
/// Time to rest from CRUISE at the URDF's acceleration limits: max v/a, s.
const BRAKE_S: f64 = 0.075;

fn bridge_with(options: impl FnOnce(&tma_cell::Cell) -> BridgeOptions) -> SimBridge {
    let models = Path::new(env!("CARGO_MANIFEST_DIR")).join("../models");
    let cell = tma_cell::Cell::load(&models).expect("the committed cell loads");
    let scenario =
        setup::scenario(&cell, &PieceSource::Seed { seed: 0, pieces: 4 }).expect("seeded scenario");
    let (cell, sim, pieces) = build(&models, &scenario).expect("the cell builds");
    SimBridge::new(sim, pieces, options(&cell))
}

fn bridge() -> SimBridge {
    bridge_with(|cell| BridgeOptions {
        admission: admission(cell, AdmissionConfig::default()).expect("default admission"),
        ..BridgeOptions::default()
    })
}

fn measured(b: &SimBridge) -> Vec<f64> {
    b.sim().arm_status(0).expect("left").q
}

/// From rest at `q0`: up to `v` in 0.25 s, `cruise_s` at `v`, down to rest in 0.25 s.
fn ramp(id: i64, q0: &[f64], v: &[f64; 7], cruise_s: f64) -> JointTrajectory {
    let r = 0.25;
    let at = |d: f64| -> Vec<f64> { q0.iter().zip(v).map(|(q, v)| q + v * d).collect() };
    let times = vec![0.0, r, r + cruise_s, 2.0 * r + cruise_s];
    let position = vec![
        q0.to_vec(),
        at(0.5 * r),
        at(0.5 * r + cruise_s),
        at(r + cruise_s),
    ];
    let velocity = vec![vec![0.0; 7], v.to_vec(), v.to_vec(), vec![0.0; 7]];
    JointTrajectory {
        utime: T0,
        trajectory_id: id,
        arm: "left".into(),
        start_utime: 0,
        num_points: 4,
        num_joints: 7,
        time_s: times,
        position,
        velocity,
        ..Default::default()
    }
}

/// One step at wall time `utime`; the `ARM_STATUS_LEFT` it published, if any.
fn step(b: &mut SimBridge, utime: i64) -> Option<ArmStatus> {
    let mut out = None;
    b.step(utime, &mut |ch, bytes| {
        if ch == channels::arm_status("left") {
            out = ArmStatus::decode(bytes).ok();
        }
    })
    .expect("step");
    out
}

/// Steps until the next `ARM_STATUS_LEFT` (at most 3 steps, one of 5 ms).
fn status(b: &mut SimBridge, utime: i64) -> ArmStatus {
    (0..4)
        .find_map(|_| step(b, utime))
        .expect("a status every 5 ms")
}

/// Steps at wall time `utime` until simulated time `t`.
fn run_until(b: &mut SimBridge, t: f64, utime: i64) {
    while b.time() < t - 1e-9 {
        step(b, utime);
    }
}

fn send<M: Message>(b: &mut SimBridge, channel: &str, m: &M, utime: i64) {
    b.on_message_at(channel, &m.encode().expect("encodes"), utime);
}

fn heartbeat(name: &str) -> Heartbeat {
    Heartbeat {
        utime: 0,
        name: name.into(),
        state: "ready".into(),
        pid: 1,
        uptime_s: 1.0,
        ..Default::default()
    }
}

fn estop(engaged: bool) -> Estop {
    Estop {
        utime: 0,
        engaged,
        source: "test".into(),
        reason: "drill".into(),
        ..Default::default()
    }
}

/// Setpoints of the left arm (q, as the next step uses them) per step from
/// now until `steps` steps later; (time, setpoint).
fn setpoints(b: &mut SimBridge, steps: usize, utime: i64) -> Vec<(f64, Vec<f64>)> {
    let mut v = Vec::with_capacity(steps + 1);
    for i in 0..=steps {
        if i > 0 {
            step(b, utime);
        }
        let s = b.sim().arm_status(0).expect("left");
        v.push((s.time, s.q_setpoint));
    }
    v
}

#[test]
fn due_times_step_by_the_period_and_skip_ahead_after_a_gap() {
    assert!((next_due(0.0, 0.002, 0.005) - 0.005).abs() < 1e-12);
    assert!((next_due(0.005, 0.006, 0.005) - 0.010).abs() < 1e-12);
    assert!((next_due(0.005, 0.0231, 0.005) - 0.025).abs() < 1e-12);
}

#[test]
fn the_admission_is_built_once_from_the_raw_urdf_limits() {
    let models = Path::new(env!("CARGO_MANIFEST_DIR")).join("../models");
    let cell = tma_cell::Cell::load(&models).expect("cell");
    let a = admission(&cell, AdmissionConfig::default()).expect("defaults");
    assert_eq!(a.limits(), Admission::iiwa14().limits());
    let raw = JointLimits::load(&cell.config.urdf).expect("URDF");
    let margin = 1f64.to_radians();
    assert!((a.limits().upper[0] - (raw.upper[0] - margin)).abs() < 1e-12);
    assert_eq!(a.limits().acceleration, raw.acceleration);
    let bad = AdmissionConfig {
        velocity_scale: 1.5,
        ..AdmissionConfig::default()
    };
    assert!(admission(&cell, bad).is_err());
    // The MJCF's ranges are the cell's (1° inside the URDF): a bridge margin
    // below that would admit what the model's joints cannot reach.
    let b = bridge();
    setup::check_admission(b.sim(), &a).expect("the defaults fit the model");
    let loose = AdmissionConfig {
        position_margin_rad: 0.5f64.to_radians(),
        ..AdmissionConfig::default()
    };
    let loose = admission(&cell, loose).expect("valid");
    let e = setup::check_admission(b.sim(), &loose).expect_err("beyond the model");
    assert!(e.to_string().contains("beyond the model's range"), "{e}");
}

#[test]
fn admission_refusals_are_tma_wires_and_leave_the_arm_where_it_is() {
    let mut b = bridge();
    run_until(&mut b, 0.1, T0);
    let q0 = measured(&b);
    let wire = Admission::iiwa14();
    let now_us = (b.time() * 1e6).round() as i64;
    let mut ahead = ramp(21, &q0, &CRUISE, 0.5);
    ahead.start_utime = now_us + 11_000_000;
    let mut nameless = ramp(22, &q0, &CRUISE, 0.5);
    nameless.arm.clear();
    // Joint 6 to 0.5° inside its URDF limit: inside the 1° margin.
    let mut to = q0.clone();
    to[6] = JointLimits::iiwa14().upper[6] - 0.5f64.to_radians();
    let mut margin = ramp(23, &q0, &[0.0; 7], 10.0);
    margin.position[3] = to.clone();
    margin.position[2] = to;
    margin.position[1] = q0.clone();
    let cases = [
        (ahead, "ahead of the bridge clock"),
        (nameless, "on the channel of arm \"left\""),
        (margin, "breaks the position limit of joint 6"),
    ];
    for (msg, words) in &cases {
        let expected = wire
            .admit(msg, "left", &q0, (b.time() * 1e6).round() as i64)
            .expect_err("refused by tma_wire");
        b.on_trajectory(0, msg);
        let s = status(&mut b, T0);
        assert_eq!(s.state, ArmStatus::STATE_REFUSED);
        assert_eq!(
            s.message,
            format!("refused trajectory {}: {expected}", msg.trajectory_id)
        );
        assert!(s.message.contains(words), "{}", s.message);
    }
    let mut fine = ramp(24, &q0, &CRUISE, 0.5);
    fine.start_utime = (b.time() * 1e6).round() as i64 + 9_000_000;
    b.on_trajectory(0, &fine);
    assert_eq!(status(&mut b, T0).state, ArmStatus::STATE_EXECUTING);
    let moved = measured(&b)
        .iter()
        .zip(&q0)
        .map(|(a, b)| (a - b).abs())
        .fold(0.0, f64::max);
    assert!(moved < 1e-3, "the arm moved {moved} rad while refusing");
}

/// A refusal mid-motion brakes: setpoint steps never exceed the speed before
/// (no jump), every joint is at rest within max v/a + one step.
#[test]
fn a_refusal_while_moving_brakes_to_rest_within_the_acceleration_limits() {
    let mut b = bridge();
    let dt = b.sim().timestep();
    let q0 = measured(&b);
    b.on_trajectory(0, &ramp(1, &q0, &CRUISE, 1.0));
    run_until(&mut b, 0.6, T0);
    let before = setpoints(&mut b, 1, T0);
    let t_brake = b.time();
    let mut nameless = ramp(2, &q0, &CRUISE, 1.0);
    nameless.arm.clear();
    b.on_trajectory(0, &nameless);
    let until = b.sim().braking_until(0).expect("braking");
    assert!(
        (until - t_brake - BRAKE_S).abs() < 1e-9,
        "rest at +{}",
        until - t_brake
    );
    let after = setpoints(&mut b, 100, T0);
    let all: Vec<&(f64, Vec<f64>)> = before.iter().chain(&after[1..]).collect();
    let mut rest_at = None;
    for w in all.windows(2) {
        let (t0, a) = (w[0].0, &w[0].1);
        let (t1, c) = (w[1].0, &w[1].1);
        for j in 0..7 {
            let v = (c[j] - a[j]) / (t1 - t0);
            assert!(
                v.abs() <= CRUISE[j] * (1.0 + 1e-9) + 1e-12,
                "joint {j} at {t1}: {v} rad/s"
            );
        }
        if rest_at.is_none() && t0 >= t_brake && a == c {
            rest_at = Some(t0);
        }
    }
    let rest = rest_at.expect("at rest") - t_brake;
    println!(
        "braking on a refusal: setpoint at rest {:.1} ms after it (bound {:.1} ms)",
        rest * 1e3,
        (BRAKE_S + dt) * 1e3
    );
    assert!(rest <= BRAKE_S + dt + 1e-9, "{rest} s");
    assert!(b.sim().braking_until(0).is_none(), "the stop ended");
    // Stopping distance v²/2a from the setpoint of the refusal.
    let d0 = after.last().expect("steps").1[0] - after[0].1[0];
    assert!((d0 - 0.6 * 0.6 / 16.0).abs() < 1e-9, "{d0}");
    let s = status(&mut b, T0);
    assert_eq!(s.state, ArmStatus::STATE_REFUSED);
}

#[test]
fn a_lost_planner_heartbeat_holds_and_refuses_and_its_return_releases() {
    let mut b = bridge();
    let q0 = measured(&b);
    send(
        &mut b,
        channels::HEARTBEAT,
        &heartbeat("tma-task-planner"),
        T0,
    );
    send(
        &mut b,
        channels::HEARTBEAT,
        &heartbeat("tma-global-motion-planner"),
        T0,
    );
    b.on_trajectory(0, &ramp(1, &q0, &CRUISE, 1.5));
    run_until(&mut b, 0.5, T0 + 900_000);
    assert_eq!(b.heartbeat_state(), "ready");
    let s = status(&mut b, T0 + 900_000);
    assert_eq!(s.state, ArmStatus::STATE_EXECUTING, "{}", s.message);
    let t_lost = b.time();
    let s = status(&mut b, T0 + 1_100_000);
    assert_eq!(s.state, ArmStatus::STATE_HOLDING);
    assert_eq!(
        s.message,
        "holding: lost heartbeat of tma-global-motion-planner: none for 1.10 s (timeout 1.00 s)"
    );
    assert_eq!(b.hold_cause(), Some(HoldCause::PlannerLost));
    assert_eq!(
        b.heartbeat_state(),
        "holding: lost heartbeat of tma-global-motion-planner: none for 1.10 s (timeout 1.00 s)"
    );
    assert!(b
        .readiness()
        .is_some_and(|r| r.starts_with("lost heartbeat")));
    // Braking began on the step of the check and ends within v/a.
    let until = b.sim().braking_until(0).expect("braking");
    assert!(until <= t_lost + BRAKE_S + 1e-9, "{}", until - t_lost);
    run_until(&mut b, until + 0.3, T0 + 1_200_000);
    let q1 = measured(&b);
    b.on_trajectory(0, &ramp(2, &q1, &CRUISE, 0.5));
    let s = status(&mut b, T0 + 1_200_000);
    assert_eq!(s.state, ArmStatus::STATE_REFUSED);
    assert!(
        s.message.starts_with(
            "refused trajectory 2: refused while holding: lost heartbeat of tma-global-motion-planner"
        ),
        "{}",
        s.message
    );
    send(
        &mut b,
        channels::HEARTBEAT,
        &heartbeat("tma-global-motion-planner"),
        T0 + 1_300_000,
    );
    let s = status(&mut b, T0 + 1_300_000);
    assert_eq!(s.state, ArmStatus::STATE_IDLE);
    assert_eq!(
        s.message,
        "global motion planner back; waiting for a trajectory"
    );
    assert_eq!((b.readiness(), b.heartbeat_state()), (None, "ready"));
    b.on_trajectory(0, &ramp(3, &measured(&b), &CRUISE, 0.5));
    assert_eq!(
        status(&mut b, T0 + 1_300_000).state,
        ArmStatus::STATE_EXECUTING
    );
}

#[test]
fn without_heartbeats_nothing_is_held_whatever_the_wall_clock() {
    let mut b = bridge();
    let q0 = measured(&b);
    b.on_trajectory(0, &ramp(1, &q0, &CRUISE, 0.5));
    step(&mut b, 0);
    let s = status(&mut b, T0 + 3_600_000_000);
    assert_eq!(s.state, ArmStatus::STATE_EXECUTING, "{}", s.message);
    assert_eq!(b.hold_cause(), None);
    assert_eq!(b.heartbeat_state(), "ready");
}

#[test]
fn the_e_stop_brakes_from_the_next_step_refuses_outranks_the_planner_and_releases() {
    let mut b = bridge();
    let q0 = measured(&b);
    send(
        &mut b,
        channels::HEARTBEAT,
        &heartbeat("tma-global-motion-planner"),
        T0,
    );
    b.on_trajectory(0, &ramp(1, &q0, &CRUISE, 1.5));
    run_until(&mut b, 0.6, T0);
    let before = setpoints(&mut b, 1, T0);
    send(&mut b, channels::ESTOP, &estop(true), T0);
    let after = setpoints(&mut b, 1, T0);
    let speed = |a: &(f64, Vec<f64>), c: &(f64, Vec<f64>)| (c.1[0] - a.1[0]) / (c.0 - a.0);
    let (v0, v1) = (speed(&before[0], &before[1]), speed(&after[0], &after[1]));
    assert!((v0 - 0.6).abs() < 1e-9, "cruising at {v0}");
    // Over the first step at 8 rad/s²: v0 − a·dt/2 on average.
    let dt = b.sim().timestep();
    assert!(
        (v1 - (v0 - 0.5 * 8.0 * dt)).abs() < 1e-9,
        "braking from the next step: {v0} → {v1}"
    );
    let s = status(&mut b, T0);
    assert_eq!(s.state, ArmStatus::STATE_HOLDING);
    assert_eq!(s.message, "e-stop engaged by \"test\": drill");
    assert_eq!(
        b.heartbeat_state(),
        "holding: e-stop engaged by \"test\": drill"
    );
    b.on_trajectory(0, &ramp(2, &measured(&b), &CRUISE, 0.5));
    let s = status(&mut b, T0);
    assert_eq!(
        s.message,
        "refused trajectory 2: refused while holding: e-stop engaged by \"test\": drill"
    );
    // The planner goes silent meanwhile: the e-stop still says why.
    run_until(&mut b, 1.0, T0 + 1_500_000);
    assert_eq!(b.hold_cause(), Some(HoldCause::Estop));
    send(&mut b, channels::ESTOP, &estop(false), T0 + 1_500_000);
    assert_eq!(b.hold_cause(), Some(HoldCause::PlannerLost));
    send(
        &mut b,
        channels::HEARTBEAT,
        &heartbeat("tma-global-motion-planner"),
        T0 + 1_600_000,
    );
    assert_eq!(b.hold_cause(), None);
    send(&mut b, channels::ESTOP, &estop(true), T0 + 1_600_000);
    send(&mut b, channels::ESTOP, &estop(false), T0 + 1_600_000);
    let s = status(&mut b, T0 + 1_600_000);
    assert_eq!(s.state, ArmStatus::STATE_IDLE);
    assert_eq!(s.message, "e-stop released; waiting for a trajectory");
    b.on_trajectory(0, &ramp(3, &measured(&b), &CRUISE, 0.5));
    assert_eq!(
        status(&mut b, T0 + 1_600_000).state,
        ArmStatus::STATE_EXECUTING
    );
}

#[test]
fn readiness_says_why_not_without_bridge_channels_or_while_following_iiwa_command() {
    let b = bridge_with(|_| BridgeOptions {
        bridge_channels: false,
        iiwa_driver: true,
        ..BridgeOptions::default()
    });
    assert!(b
        .heartbeat_state()
        .starts_with("waiting: no bridge channels"));
    let mut b = bridge_with(|_| BridgeOptions {
        iiwa_driver: true,
        ..BridgeOptions::default()
    });
    assert_eq!(b.heartbeat_state(), "ready");
    run_until(&mut b, 0.3, T0);
    let mut q = measured(&b);
    let mut right = b.sim().arm_status(1).expect("right").q;
    q.append(&mut right);
    let cmd = tma_lcmtypes::drake::LcmtIiwaCommand {
        utime: 300_000,
        num_joints: 14,
        joint_position: q,
        num_torques: 0,
        joint_torque: vec![],
    };
    send(&mut b, channels::IIWA_COMMAND, &cmd, T0);
    assert_eq!(
        b.heartbeat_state(),
        "holding: the arms follow IIWA_COMMAND (--iiwa-driver)"
    );
    run_until(&mut b, 1.5, T0);
    assert_eq!(b.heartbeat_state(), "ready", "IIWA_COMMAND silent for 1 s");
}

#[test]
fn the_bridge_is_not_busy_while_a_gripper_command_of_the_executed_plan_is_due() {
    use tma_lcmtypes::tma::{ExecutionPlan, ExecutionStep, GripperCommand};
    let mut b = bridge();
    run_until(&mut b, 0.1, T0);
    let q0 = measured(&b);
    b.on_trajectory(0, &ramp(1, &q0, &CRUISE, 2.0));
    run_until(&mut b, 0.3, T0);
    assert!(b.busy(), "moving along a trajectory, nothing awaited");
    // The plan (published before the dispatch) announces a close at 1.5 s
    // of bridge time (1.0 s after its start at 0.5 s).
    let close = ExecutionStep {
        arm: "left".into(),
        kind: ExecutionStep::KIND_GRIPPER_CLOSE,
        start_s: 1.0,
        piece_id: 1,
        ..Default::default()
    };
    let plan = ExecutionPlan {
        start_utime: 500_000,
        num_steps: 1,
        steps: vec![close],
        ..Default::default()
    };
    send(&mut b, channels::EXECUTION_PLAN, &plan, T0);
    let lead = BridgeOptions::default().command_lead_s;
    run_until(&mut b, 1.5 - lead - 0.02, T0);
    assert!(b.busy(), "{:.3} s: before the command is due", b.time());
    run_until(&mut b, 1.5 - lead + 0.01, T0);
    assert!(!b.busy(), "{:.3} s: the close is due", b.time());
    let cmd = GripperCommand {
        command_id: 7,
        arm: "left".into(),
        action: GripperCommand::ACTION_CLOSE,
        ..Default::default()
    };
    send(&mut b, &channels::gripper_command("left"), &cmd, T0);
    assert!(b.busy(), "the close came: racing again");
}
