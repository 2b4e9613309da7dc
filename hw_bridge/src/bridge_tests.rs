use super::*;
use tma_lcmtypes::drake::{LcmtIiwaCommand, LcmtIiwaStatus};

const WALL: i64 = 1_700_000_000_000_000;

fn measured() -> Vec<f64> {
    (0..14).map(|i| 0.1 + 0.05 * i as f64).collect()
}

fn status(utime: i64, q: &[f64]) -> Vec<u8> {
    let n = q.len();
    LcmtIiwaStatus {
        utime,
        num_joints: n as i32,
        joint_position_measured: q.to_vec(),
        joint_velocity_estimated: vec![0.0; n],
        joint_position_commanded: q.to_vec(),
        joint_position_ipo: vec![0.0; n],
        joint_torque_measured: vec![1.5; n],
        joint_torque_commanded: vec![0.0; n],
        joint_torque_external: vec![0.0; n],
    }
    .encode()
    .unwrap()
}

fn traj(id: i64, arm: &str, from: &[f64]) -> JointTrajectory {
    let mut to = from.to_vec();
    to[1] += 0.2;
    JointTrajectory {
        utime: 0,
        trajectory_id: id,
        arm: arm.into(),
        start_utime: 0,
        num_points: 2,
        num_joints: 7,
        time_s: vec![0.0, 1.0],
        position: vec![from.to_vec(), to],
        velocity: vec![vec![0.0; 7], vec![0.0; 7]],
        ..Default::default()
    }
}

/// A bridge past its start-up window: `cycles` statuses of 5 ms, returns (bridge, driver time, wall time).
fn started() -> (Bridge, i64, i64) {
    let mut b = Bridge::new(BridgeConfig::two_iiwa());
    let q = measured();
    let (mut u, mut w) = (5_000_000, WALL);
    for _ in 0..=60 {
        b.on_status(&status(u, &q), w).unwrap();
        u += 5000;
        w += 5000;
    }
    assert!(b.commanding());
    (b, u, w)
}

#[test]
fn nothing_is_commanded_in_the_start_up_window_then_the_measured_position() {
    let mut b = Bridge::new(BridgeConfig::two_iiwa());
    let q = measured();
    let mut u = 5_000_000;
    let mut first = None;
    for k in 0..100 {
        let out = b
            .on_status(&status(u, &q), WALL + k * 5000)
            .unwrap()
            .map(|c| c.to_vec());
        if let Some(c) = out {
            first.get_or_insert((u, c));
        }
        u += 5000;
    }
    let (at, bytes) = first.expect("commands after start-up");
    assert!(
        BridgeConfig::two_iiwa().startup_delay_s > START_COMMAND_GUARD_S,
        "the default start-up delay must outlast the driver's guard"
    );
    assert!(
        (at - 5_000_000) as f64 * 1e-6 >= START_COMMAND_GUARD_S,
        "first command {} µs after the first status",
        at - 5_000_000
    );
    let c = LcmtIiwaCommand::decode(&bytes).unwrap();
    assert_eq!(c.utime, at, "the command carries the status's driver time");
    assert_eq!(
        c.joint_position, q,
        "first command is the measured position"
    );
    assert!(c.joint_position.iter().all(|x| *x != 0.0));
}

#[test]
fn trajectories_are_refused_during_start_up_and_run_per_arm_after() {
    let mut b = Bridge::new(BridgeConfig::two_iiwa());
    let q = measured();
    b.on_status(&status(5_000_000, &q), WALL).unwrap();
    let e = b
        .on_trajectory(0, &traj(1, "left", &q[..7]), WALL)
        .unwrap_err();
    assert!(e.to_string().contains("start-up"), "{e}");
    let (mut b, mut u, w) = started();
    b.on_trajectory(1, &traj(2, "right", &q[7..]), w).unwrap();
    let mut last = None;
    for _ in 0..100 {
        last = b.on_status(&status(u, &q), w).unwrap().map(|c| c.to_vec());
        u += 5000;
    }
    let c = LcmtIiwaCommand::decode(&last.unwrap()).unwrap();
    assert_eq!(&c.joint_position[..7], &q[..7], "left did not move");
    assert!(c.joint_position[8] > q[8] + 0.05, "right joint 1 moved");
    assert_eq!(b.arm(1).state(), ArmStatus::STATE_EXECUTING);
    let s = ArmStatus::decode(b.arm_status(1, w).unwrap()).unwrap();
    assert_eq!(
        (s.arm.as_str(), s.trajectory_id, s.num_joints),
        ("right", 2, 7)
    );
    assert!(s.progress > 0.4 && s.progress < 0.6, "{}", s.progress);
    assert_eq!(s.position, q[7..]);
    assert_eq!(s.torque, vec![1.5; 7]);
}

#[test]
fn estop_holds_refuses_and_releases() {
    let (mut b, mut u, w) = started();
    let q = measured();
    b.on_trajectory(0, &traj(3, "left", &q[..7]), w).unwrap();
    b.on_status(&status(u, &q), w).unwrap();
    u += 5000;
    let stop = Estop {
        utime: 0,
        engaged: true,
        source: "test".into(),
        reason: "hand on the button".into(),
        ..Default::default()
    };
    b.on_estop(&stop, w);
    assert_eq!(b.hold_cause(), Some(HoldCause::Estop));
    assert_eq!(b.arm(0).state(), ArmStatus::STATE_HOLDING);
    let s = ArmStatus::decode(b.arm_status(0, w).unwrap()).unwrap();
    assert_eq!(s.state, ArmStatus::STATE_HOLDING);
    assert!(
        s.message.contains("e-stop engaged") && s.message.contains("hand on the button"),
        "{}",
        s.message
    );
    let e = b
        .on_trajectory(
            0,
            &traj(4, "left", b.arm(0).measured().to_vec().as_slice()),
            w,
        )
        .unwrap_err();
    assert!(e.to_string().contains("e-stop"), "{e}");
    b.on_status(&status(u, &q), w).unwrap();
    b.on_estop(
        &Estop {
            engaged: false,
            ..stop
        },
        w,
    );
    assert_eq!(b.hold_cause(), None);
    assert_eq!(b.arm(0).state(), ArmStatus::STATE_IDLE);
    assert!(b.arm(0).message().contains("released"));
}

#[test]
fn stale_status_freezes_and_resumes_idle() {
    let (mut b, u, w) = started();
    let q = measured();
    b.on_trajectory(0, &traj(5, "left", &q[..7]), w).unwrap();
    b.on_status(&status(u, &q), w).unwrap();
    assert!(!b.update_holds(w + 10_000));
    assert!(b.update_holds(w + 20_000));
    assert_eq!(b.arm(0).state(), ArmStatus::STATE_HOLDING);
    assert!(
        b.arm(0).message().contains("no IIWA_STATUS"),
        "{}",
        b.arm(0).message()
    );
    assert!(b
        .on_trajectory(0, &traj(6, "left", &q[..7]), w + 20_000)
        .is_err());
    b.on_status(&status(u + 25_000, &q), w + 25_000).unwrap();
    assert_eq!(b.arm(0).state(), ArmStatus::STATE_IDLE);
    assert!(b.arm(0).message().contains("resumed"));
    // Start-up again: it may be a restarted driver.
    assert!(!b.commanding());
    let mut moved = q.clone();
    moved[0] += 0.001;
    let (mut uu, mut ww) = (u + 25_000, w + 25_000);
    let mut first = None;
    while first.is_none() {
        uu += 5000;
        ww += 5000;
        first = b
            .on_status(&status(uu, &moved), ww)
            .unwrap()
            .map(|c| c.to_vec());
    }
    assert!(uu - (u + 25_000) >= 300_000);
    let c = tma_lcmtypes::drake::LcmtIiwaCommand::decode(&first.unwrap()).unwrap();
    assert_eq!(
        c.joint_position, moved,
        "first command after the gap is the measured position"
    );
    let (u, w) = (uu - 25_000, ww - 25_000);
    let q = moved;
    // A gap in the driver's own clock is caught even when the bridge was on time.
    b.on_trajectory(
        0,
        &traj(7, "left", b.arm(0).measured().to_vec().as_slice()),
        w + 25_000,
    )
    .unwrap();
    b.on_status(&status(u + 30_000, &q), w + 30_000).unwrap();
    b.on_status(&status(u + 80_000, &q), w + 35_000).unwrap();
    assert_eq!(b.arm(0).state(), ArmStatus::STATE_IDLE);
    assert!(b.arm(0).message().contains("resumed"));
}

#[test]
fn a_lost_planner_holds_only_after_it_was_seen() {
    let (mut b, u, w) = started();
    let q = measured();
    assert!(!b.update_holds(w + 1));
    let hb = Heartbeat {
        utime: 0,
        name: "tma-global-motion-planner".into(),
        state: "ready".into(),
        pid: 1,
        uptime_s: 1.0,
        ..Default::default()
    };
    b.on_heartbeat(&hb, w);
    b.on_trajectory(0, &traj(8, "left", &q[..7]), w).unwrap();
    b.on_status(&status(u, &q), w + 1_100_000).unwrap();
    assert_eq!(b.hold_cause(), Some(HoldCause::PlannerLost));
    assert!(
        b.arm(0)
            .message()
            .contains("lost heartbeat of tma-global-motion-planner"),
        "{}",
        b.arm(0).message()
    );
    b.on_status(&status(u + 5000, &q), w + 1_195_000).unwrap();
    b.on_heartbeat(&hb, w + 1_200_000);
    assert_eq!(b.hold_cause(), None);
    assert_eq!(b.arm(0).state(), ArmStatus::STATE_IDLE);
}

#[test]
fn unsynchronised_driver_time_is_never_answered() {
    let mut b = Bridge::new(BridgeConfig::two_iiwa());
    let q = measured();
    for k in 0..300 {
        assert!(b
            .on_status(&status(-1, &q), WALL + k * 5000)
            .unwrap()
            .is_none());
    }
    // The start-up window counts from the first synchronised status.
    for k in 0..50 {
        let u = 9_000_000 + k * 5000;
        assert!(
            b.on_status(&status(u, &q), WALL + (300 + k) * 5000)
                .unwrap()
                .is_none(),
            "{k}"
        );
    }
    assert!(
        b.arm(0).message().contains("measured"),
        "{}",
        b.arm(0).message()
    );
}

#[test]
fn undecodable_status_is_counted_and_changes_nothing() {
    let (mut b, u, w) = started();
    let before = *b.arm(0).setpoint();
    assert!(b.on_status(&[1, 2, 3], w).is_err());
    assert!(b.on_status(&status(u, &measured()[..7]), w).is_err());
    assert_eq!(b.bad_status(), 2);
    assert_eq!(*b.arm(0).setpoint(), before);
}

#[test]
fn start_times_are_read_on_the_controllers_clock_not_the_hosts() {
    // The driver's clock is the KUKA cabinet's: here 5 s since it booted,
    // while the host is at 2023's epoch time.
    let (mut b, u, w) = started();
    let s = ArmStatus::decode(b.arm_status(0, w + 2000).unwrap()).unwrap();
    let now_us = (s.bridge_time_s * 1e6).round() as i64;
    // The last status came at (u - 5 ms, w - 5 ms): 7 ms of host time since.
    assert_eq!(
        now_us,
        u + 2000,
        "driver time advanced by the host time since"
    );
    assert_eq!(b.bridge_now_us(w + 2000), Some(now_us));
    // What the GMP sends: bridge time + a 0.5 s lead.
    let q = measured();
    let mut t = traj(1, "left", &q[..7]);
    t.start_utime = now_us + 500_000;
    b.on_trajectory(0, &t, w + 2000).unwrap();
    // A host epoch time is not a time on this clock.
    let mut t = traj(2, "right", &q[7..]);
    t.start_utime = w + 500_000;
    let e = b.on_trajectory(1, &t, w + 2000).unwrap_err();
    assert!(e.to_string().contains("ahead of the bridge clock"), "{e}");
}

#[test]
fn readiness_says_why_until_the_start_up_window_is_over() {
    let mut b = Bridge::new(BridgeConfig::two_iiwa());
    assert_eq!(b.not_ready(), Some("no IIWA_STATUS yet"));
    let s = ArmStatus::decode(b.arm_status(0, WALL).unwrap()).unwrap();
    assert_eq!((s.num_joints, s.state), (0, ArmStatus::STATE_HOLDING));
    let q = measured();
    b.on_status(&status(5_000_000, &q), WALL).unwrap();
    assert!(b.not_ready().unwrap().contains("start-up"));
    let s = ArmStatus::decode(b.arm_status(0, WALL).unwrap()).unwrap();
    assert_eq!((s.num_joints, s.state), (7, ArmStatus::STATE_HOLDING));
    assert!(s.message.contains("start-up"), "{}", s.message);
    assert!(
        s.message
            .contains(&format!("first {START_COMMAND_GUARD_S} s")),
        "{}",
        s.message
    );
    let (mut b, _, w) = started();
    assert_eq!(b.not_ready(), None);
    let s = ArmStatus::decode(b.arm_status(0, w).unwrap()).unwrap();
    assert_eq!(s.state, ArmStatus::STATE_IDLE);
    b.on_estop(
        &Estop {
            utime: 0,
            engaged: true,
            source: "test".into(),
            reason: "r".into(),
            ..Default::default()
        },
        w,
    );
    assert!(b.not_ready().unwrap().contains("e-stop"));
}
