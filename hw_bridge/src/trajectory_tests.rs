use super::*;

fn msg(times: &[f64], pos: &[[f64; DOF]], vel: &[[f64; DOF]]) -> JointTrajectory {
    JointTrajectory {
        utime: 1,
        trajectory_id: 7,
        arm: "left".into(),
        start_utime: 0,
        num_points: times.len() as i32,
        num_joints: DOF as i32,
        time_s: times.to_vec(),
        position: pos.iter().map(|p| p.to_vec()).collect(),
        velocity: vel.iter().map(|v| v.to_vec()).collect(),
    }
}

/// A rest-to-rest move of joint 0 by `d` rad in `t` s (cubic, peak speed 1.5 d/t).
fn move0(d: f64, t: f64) -> JointTrajectory {
    let mut b = [0.1; DOF];
    b[0] += d;
    msg(&[0.0, t], &[[0.1; DOF], b], &[[0.0; DOF], [0.0; DOF]])
}

fn check(m: &JointTrajectory) -> Result<Trajectory> {
    Trajectory::from_msg(m, "left", &JointLimits::iiwa14(), 600.0)
}

#[test]
fn samples_are_reproduced_and_ends_are_held() {
    let m = msg(
        &[0.0, 1.0, 2.0],
        &[[0.0; DOF], [0.5; DOF], [0.2; DOF]],
        &[[0.0; DOF], [0.1; DOF], [0.0; DOF]],
    );
    let t = check(&m).unwrap();
    let (mut q, mut qd) = ([9.0; DOF], [9.0; DOF]);
    t.sample(1.0, &mut q, &mut qd);
    assert!(q.iter().all(|x| (x - 0.5).abs() < 1e-12), "{q:?}");
    assert!(qd.iter().all(|x| (x - 0.1).abs() < 1e-12), "{qd:?}");
    t.sample(-1.0, &mut q, &mut qd);
    assert_eq!((q, qd), ([0.0; DOF], [0.0; DOF]));
    t.sample(5.0, &mut q, &mut qd);
    assert_eq!((q, qd), ([0.2; DOF], [0.0; DOF]));
    t.sample(0.5, &mut q, &mut qd);
    assert!(q[0] > 0.0 && q[0] < 0.5);
}

#[test]
fn velocity_is_the_derivative_of_position() {
    let t = check(&move0(0.5, 1.0)).unwrap();
    let (mut a, mut b, mut qd) = ([0.0; DOF], [0.0; DOF], [0.0; DOF]);
    let h = 1e-6;
    t.sample(0.3 - h, &mut a, &mut qd);
    t.sample(0.3 + h, &mut b, &mut qd);
    t.sample(0.3, &mut [0.0; DOF], &mut qd);
    assert!(((b[0] - a[0]) / (2.0 * h) - qd[0]).abs() < 1e-6);
}

#[test]
fn malformed_messages_are_refused_with_the_reason() {
    let mut m = move0(0.1, 1.0);
    m.arm = "right".into();
    assert!(matches!(check(&m), Err(Error::WrongArm { .. })));
    let mut m = move0(0.1, 1.0);
    m.num_joints = 6;
    assert!(matches!(
        check(&m),
        Err(Error::WrongJointCount { found: 6, .. })
    ));
    let m = msg(&[], &[], &[]);
    assert!(matches!(check(&m), Err(Error::NoPoints)));
    let mut m = move0(0.1, 1.0);
    m.velocity[1].pop();
    assert!(matches!(
        check(&m),
        Err(Error::Shape {
            field: "velocity",
            point: 1,
            len: 6
        })
    ));
    let mut m = move0(0.1, 1.0);
    m.position[1][3] = f64::NAN;
    assert!(matches!(check(&m), Err(Error::NotFinite { point: 1 })));
    let mut m = move0(0.1, 1.0);
    m.time_s[1] = 0.0;
    assert!(matches!(
        check(&m),
        Err(Error::TimesNotIncreasing { point: 1, .. })
    ));
    let m = move0(0.1, 1000.0);
    assert!(matches!(check(&m), Err(Error::TooLong { .. })));
}

#[test]
fn limits_are_checked_between_the_samples() {
    // Joint 0 at 85°/s max: 0.5 rad in 1 s peaks at 0.75 rad/s (fine), in 0.4 s at 1.875 (too fast).
    assert!(check(&move0(0.5, 1.0)).is_ok());
    let e = check(&move0(0.5, 0.4)).unwrap_err();
    // Acceleration is 6 d / t² = 18.75 at the ends, also over: whichever comes first names it.
    assert!(
        matches!(
            e,
            Error::VelocityLimit { joint: 0, .. } | Error::AccelerationLimit { joint: 0, .. }
        ),
        "{e}"
    );
    // Slow enough in speed (0.3 rad in 0.45 s: 1.0 rad/s) but 8.9 rad/s² > 8.
    let e = check(&move0(0.3, 0.45)).unwrap_err();
    assert!(
        matches!(e, Error::AccelerationLimit { joint: 0, .. }),
        "{e}"
    );
    // The samples are inside the range but the curve overshoots it: a big
    // velocity at the end sample of a short segment.
    let upper = JointLimits::iiwa14().upper[1];
    let mut a = [0.0; DOF];
    a[1] = upper - 0.01;
    let mut b = a;
    b[1] = upper - 0.005;
    let mut va = [0.0; DOF];
    va[1] = 1.2;
    let m = msg(&[0.0, 0.2], &[a, b], &[va, [0.0; DOF]]);
    let e = check(&m).unwrap_err();
    assert!(
        matches!(
            e,
            Error::PositionLimit { joint: 1, .. } | Error::AccelerationLimit { .. }
        ),
        "{e}"
    );
    let mut m = move0(0.1, 1.0);
    m.position[1][2] = 3.2;
    assert!(matches!(
        check(&m),
        Err(Error::PositionLimit { joint: 2, .. })
    ));
}

#[test]
fn position_overshoot_between_samples_is_found() {
    // Start at rest near the upper limit, end at the same place, with a
    // positive start velocity small enough for speed and acceleration: the
    // curve goes above both samples.
    let upper = JointLimits::iiwa14().upper[0];
    let mut a = [0.0; DOF];
    a[0] = upper - 0.001;
    let mut v = [0.0; DOF];
    v[0] = 0.3;
    let m = msg(&[0.0, 1.0], &[a, a], &[v, [0.0; DOF]]);
    let e = check(&m).unwrap_err();
    assert!(matches!(e, Error::PositionLimit { joint: 0, .. }), "{e}");
}

mod props {
    use super::*;
    use proptest::prelude::*;
    use proptest::test_runner::{Config, TestRunner};

    /// Smooth-ish random trajectories: a base pose, small steps, small
    /// velocities, so that a good share passes and the share that fails
    /// does so by a little.
    fn trajectory() -> impl Strategy<Value = JointTrajectory> {
        (
            proptest::array::uniform7(-1.8..1.8f64),
            proptest::collection::vec(
                (
                    proptest::array::uniform7(-0.4..0.4f64),
                    proptest::array::uniform7(-0.5..0.5f64),
                    0.4..2.0f64,
                ),
                1..4,
            ),
        )
            .prop_map(|(base, steps)| {
                let (mut times, mut pos, mut vel) = (vec![0.0], vec![base], vec![[0.0; DOF]]);
                for (d, v, g) in steps {
                    let last = *pos.last().unwrap();
                    pos.push(std::array::from_fn(|j| last[j] + d[j]));
                    vel.push(v);
                    times.push(times.last().unwrap() + g);
                }
                msg(&times, &pos, &vel)
            })
    }

    /// Whatever passes the checks stays inside the limits everywhere between
    /// the samples (dense sampling, finite differences for acceleration).
    #[test]
    fn accepted_trajectories_keep_the_limits_between_samples() {
        let lim = JointLimits::iiwa14();
        let mut runner = TestRunner::new(Config {
            cases: 300,
            ..Config::default()
        });
        let accepted = std::cell::Cell::new(0usize);
        let refused = std::cell::Cell::new(0usize);
        runner
            .run(&trajectory(), |m| {
                let Ok(t) = check(&m) else {
                    refused.set(refused.get() + 1);
                    return Ok(());
                };
                accepted.set(accepted.get() + 1);
                let (mut q, mut qd, mut prev_v) = ([0.0; DOF], [0.0; DOF], [0.0; DOF]);
                let h = 1e-3;
                for k in 0..=(t.duration_s() / h) as usize {
                    t.sample(k as f64 * h, &mut q, &mut qd);
                    for j in 0..DOF {
                        prop_assert!(q[j] >= lim.lower[j] - 1e-6 && q[j] <= lim.upper[j] + 1e-6);
                        prop_assert!(
                            qd[j].abs() <= lim.velocity[j] * (1.0 + LIMIT_TOLERANCE) + 1e-6
                        );
                        if k > 0 {
                            let a = (qd[j] - prev_v[j]) / h;
                            prop_assert!(
                                a.abs() <= lim.acceleration[j] * (1.0 + LIMIT_TOLERANCE) + 1e-3,
                                "joint {} accel {} at {}",
                                j,
                                a,
                                k as f64 * h
                            );
                        }
                    }
                    prev_v = qd;
                }
                Ok(())
            })
            .unwrap();
        // The property says something only if both outcomes happen often.
        assert!(
            accepted.get() >= 30 && refused.get() >= 30,
            "{} accepted, {} refused",
            accepted.get(),
            refused.get()
        );
    }
}
