use super::*;
use tma_wire::Refusal;

const HOME: [f64; DOF] = [0.3, 0.5, -0.2, -1.2, 0.1, 0.8, 0.0];
const T0: i64 = 1_000_000_000;

fn traj(id: i64, from: [f64; DOF], d: f64, dur: f64, start_utime: i64) -> JointTrajectory {
    let mut to = from;
    to[0] += d;
    to[3] += d;
    JointTrajectory {
        utime: 0,
        trajectory_id: id,
        arm: "left".into(),
        start_utime,
        num_points: 2,
        num_joints: 7,
        time_s: vec![0.0, dur],
        position: vec![from.to_vec(), to.to_vec()],
        velocity: vec![vec![0.0; 7], vec![0.0; 7]],
        ..Default::default()
    }
}

fn arm() -> ArmController {
    let mut a = ArmController::new(ArmConfig::iiwa14("left"));
    a.init(&HOME, T0);
    a
}

#[test]
fn before_any_trajectory_it_holds_the_measured_position_not_zero() {
    let mut a = ArmController::new(ArmConfig::iiwa14("left"));
    assert!(matches!(
        a.accept(&traj(1, HOME, 0.1, 1.0, 0), T0, None),
        Err(Error::NoStatus)
    ));
    assert_eq!(*a.step(&HOME, T0), HOME);
    assert_eq!(*a.step(&HOME, T0 + 5000), HOME);
    assert_eq!(a.state(), ArmStatus::STATE_REFUSED);
}

#[test]
fn a_trajectory_is_followed_at_the_driver_clock_and_finishes() {
    let mut a = arm();
    a.accept(&traj(5, HOME, 0.4, 1.0, 0), 0, None).unwrap();
    assert_eq!(a.state(), ArmStatus::STATE_EXECUTING);
    let t = Trajectory::from(
        tma_wire::Admission::iiwa14()
            .admit(&traj(5, HOME, 0.4, 1.0, 0), "left", &HOME, 0)
            .unwrap(),
    );
    let (mut q, mut qd) = ([0.0; DOF], [0.0; DOF]);
    // The first cycle after acceptance is t = 0.
    for k in 1..=220 {
        let u = T0 + k * 5000;
        let sp = *a.step(&HOME, u);
        t.sample((k - 1) as f64 * 0.005, &mut q, &mut qd);
        for j in 0..DOF {
            assert!(
                (sp[j] - q[j]).abs() < 1e-9,
                "cycle {k} joint {j}: {} vs {}",
                sp[j],
                q[j]
            );
        }
    }
    assert_eq!(a.state(), ArmStatus::STATE_IDLE);
    assert_eq!(a.progress(), 1.0);
    assert_eq!(a.trajectory_id(), 5);
    assert!((a.setpoint()[0] - (HOME[0] + 0.4)).abs() < 1e-12);
}

#[test]
fn a_start_time_is_on_the_driver_clock() {
    let mut a = arm();
    // Starts 0.1 s from the driver's now: 20 cycles of holding the first point, then motion.
    a.accept(&traj(2, HOME, 0.2, 1.0, T0 + 100_000), T0, None)
        .unwrap();
    for k in 1..=20 {
        assert_eq!(*a.step(&HOME, T0 + k * 5000), HOME, "cycle {k}");
    }
    a.step(&HOME, T0 + 30 * 5000);
    assert!(a.setpoint()[0] > HOME[0]);
}

#[test]
fn a_start_time_just_past_starts_now_instead_of_mid_way() {
    let mut a = arm();
    a.accept(&traj(2, HOME, 0.2, 1.0, T0 - 300_000), T0, None)
        .unwrap();
    assert_eq!(*a.step(&HOME, T0 + 5000), HOME, "t = 0 on the first cycle");
    let second = a.step(&HOME, T0 + 10_000)[0] - HOME[0];
    assert!(second > 0.0 && second < 1e-4, "{second}");
}

#[test]
fn refusals_say_why() {
    let mut a = arm();
    let mut away = HOME;
    away[2] += 0.1;
    let e = a.accept(&traj(3, away, 0.1, 1.0, 0), 0, None).unwrap_err();
    assert!(
        matches!(e, Error::Refused(Refusal::StartsAway { joint: 2, .. })),
        "{e}"
    );
    assert_eq!(a.state(), ArmStatus::STATE_REFUSED);
    assert!(
        a.message().contains("refused trajectory 3") && a.message().contains("starts away"),
        "{}",
        a.message()
    );
    let now = T0;
    let e = a
        .accept(&traj(4, HOME, 0.1, 1.0, now - 2_000_000), now, None)
        .unwrap_err();
    assert!(matches!(e, Error::Refused(Refusal::Stale { .. })), "{e}");
    assert!(a.message().contains("stale"));
    let e = a
        .accept(&traj(6, HOME, 0.1, 1.0, now + 60_000_000), now, None)
        .unwrap_err();
    assert!(
        matches!(e, Error::Refused(Refusal::TooFarAhead { .. })),
        "{e}"
    );
    let e = a
        .accept(&traj(7, HOME, 0.1, 1.0, 0), now, Some("e-stop engaged"))
        .unwrap_err();
    assert!(matches!(e, Error::Holding { .. }));
    assert!(a.message().contains("e-stop engaged"));
    let e = a
        .accept(&traj(8, HOME, 1.0, 0.3, 0), now, None)
        .unwrap_err();
    assert!(
        matches!(
            e,
            Error::Refused(Refusal::VelocityLimit { .. } | Refusal::AccelerationLimit { .. })
        ),
        "{e}"
    );
    // Nothing moved.
    assert_eq!(*a.step(&HOME, T0 + 5000), HOME);
}

#[test]
fn a_hold_brakes_to_rest_within_the_limits() {
    let mut a = arm();
    a.accept(&traj(9, HOME, 0.8, 2.0, 0), 0, None).unwrap();
    let mut u = T0;
    for _ in 0..200 {
        u += 5000;
        a.step(&HOME, u);
    }
    a.hold("e-stop engaged by test: because");
    assert_eq!(a.state(), ArmStatus::STATE_HOLDING);
    assert!(a.braking());
    let lim = *tma_wire::Admission::iiwa14().limits();
    let mut last = *a.setpoint();
    let mut last_v = [0.0f64; DOF];
    let mut cycles = 0;
    while a.braking() && cycles < 1000 {
        u += 5000;
        let sp = *a.step(&HOME, u);
        for j in 0..DOF {
            let v = (sp[j] - last[j]) / 0.005;
            assert!(v.abs() <= lim.velocity[j] * 1.5 + 1e-9);
            if cycles > 0 {
                assert!(
                    v.abs() <= last_v[j].abs() + 1e-12,
                    "speeds up while braking"
                );
            }
            last_v[j] = v;
        }
        last = sp;
        cycles += 1;
    }
    assert!(!a.braking() && cycles > 3 && cycles < 1000, "{cycles}");
    for _ in 0..10 {
        u += 5000;
        assert_eq!(*a.step(&HOME, u), last);
    }
    a.release("e-stop released");
    assert_eq!(a.state(), ArmStatus::STATE_IDLE);
}

#[test]
fn freeze_keeps_the_setpoint() {
    let mut a = arm();
    a.accept(&traj(9, HOME, 0.8, 2.0, 0), 0, None).unwrap();
    let mut u = T0;
    for _ in 0..100 {
        u += 5000;
        a.step(&HOME, u);
    }
    let sp = *a.setpoint();
    a.freeze("no IIWA_STATUS for 40 ms");
    assert_eq!(*a.step(&HOME, u + 40_000), sp);
    assert_eq!(a.state(), ArmStatus::STATE_HOLDING);
}
