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
        ..Default::default()
    }
}

/// A rest-to-rest move of joint 0 by `d` rad in `t` s (cubic, peak speed 1.5 d/t).
fn move0(d: f64, t: f64) -> JointTrajectory {
    let mut b = [0.1; DOF];
    b[0] += d;
    msg(&[0.0, t], &[[0.1; DOF], b], &[[0.0; DOF], [0.0; DOF]])
}

/// Admitted with the defaults, the arm measured at the first point, bridge clock 0.
fn check(m: &JointTrajectory) -> Result<Admitted, Refusal> {
    let measured: Vec<f64> = m.position.first().cloned().unwrap_or_default();
    Admission::iiwa14().admit(m, "left", &measured, 0)
}

fn limits() -> JointLimits {
    *Admission::iiwa14().limits()
}

#[test]
fn malformed_messages_are_refused_with_the_reason() {
    let mut m = move0(0.1, 1.0);
    m.arm = "right".into();
    assert!(matches!(check(&m), Err(Refusal::WrongArm { .. })));
    let mut m = move0(0.1, 1.0);
    m.num_joints = 6;
    assert!(matches!(
        check(&m),
        Err(Refusal::WrongJointCount { found: 6, .. })
    ));
    let m = msg(&[], &[], &[]);
    assert!(matches!(check(&m), Err(Refusal::NoPoints { found: 0 })));
    let mut m = move0(0.1, 1.0);
    m.arm = String::new();
    assert!(matches!(check(&m), Err(Refusal::WrongArm { .. })));
    let mut m = move0(0.1, 1.0);
    m.velocity[1].pop();
    assert!(matches!(
        check(&m),
        Err(Refusal::Shape { ref field, len: 6, expected: 7 }) if field == "velocity[1]"
    ));
    let mut m = move0(0.1, 1.0);
    m.position[1][3] = f64::NAN;
    assert!(matches!(check(&m), Err(Refusal::NotFinite { point: 1 })));
    let mut m = move0(0.1, 1.0);
    m.time_s[1] = 0.0;
    assert!(matches!(
        check(&m),
        Err(Refusal::TimesNotIncreasing { point: 1, .. })
    ));
    let m = move0(0.1, 1000.0);
    assert!(matches!(check(&m), Err(Refusal::TooLong { .. })));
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
            Refusal::VelocityLimit { joint: 0, .. } | Refusal::AccelerationLimit { joint: 0, .. }
        ),
        "{e}"
    );
    // Slow enough in speed (0.3 rad in 0.45 s: 1.0 rad/s) but 8.9 rad/s² > 8.
    let e = check(&move0(0.3, 0.45)).unwrap_err();
    assert!(
        matches!(e, Refusal::AccelerationLimit { joint: 0, .. }),
        "{e}"
    );
    // The samples are inside the range but the curve overshoots it: a big
    // velocity at the end sample of a short segment.
    let upper = limits().upper[1];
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
            Refusal::PositionLimit { joint: 1, .. } | Refusal::AccelerationLimit { .. }
        ),
        "{e}"
    );
    let mut m = move0(0.1, 1.0);
    m.position[1][2] = 3.2;
    assert!(matches!(
        check(&m),
        Err(Refusal::PositionLimit { joint: 2, .. })
    ));
}

#[test]
fn position_overshoot_between_samples_is_found() {
    // Start at rest near the upper limit, end at the same place, with a
    // positive start velocity small enough for speed and acceleration: the
    // curve goes above both samples.
    let upper = limits().upper[0];
    let mut a = [0.0; DOF];
    a[0] = upper - 0.001;
    let mut v = [0.0; DOF];
    v[0] = 0.3;
    let m = msg(&[0.0, 1.0], &[a, a], &[v, [0.0; DOF]]);
    let e = check(&m).unwrap_err();
    assert!(matches!(e, Refusal::PositionLimit { joint: 0, .. }), "{e}");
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
        let lim = limits();
        let mut runner = TestRunner::new(Config {
            cases: 300,
            ..Config::default()
        });
        let accepted = std::cell::Cell::new(0usize);
        let refused = std::cell::Cell::new(0usize);
        runner
            .run(&trajectory(), |m| {
                let Ok(a) = check(&m) else {
                    refused.set(refused.get() + 1);
                    return Ok(());
                };
                accepted.set(accepted.get() + 1);
                let mut prev_v = [0.0; DOF];
                let h = 1e-3;
                for k in 0..=(a.curve.end_time() / h) as usize {
                    let (q, qd) = a.curve.sample(k as f64 * h);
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

#[test]
fn the_start_is_judged_on_the_bridge_clock() {
    let a = Admission::iiwa14();
    let measured = vec![0.1; DOF];
    // A controller clock near 0 (drake-iiwa-driver's is the cabinet's, not the host's).
    let now = 3_000_000;
    let mut m = move0(0.1, 1.0);
    m.start_utime = now + 500_000;
    let ok = a.admit(&m, "left", &measured, now).unwrap();
    assert_eq!((ok.start_us, ok.late_s), (Some(now + 500_000), 0.0));
    m.start_utime = now - 200_000;
    let late = a.admit(&m, "left", &measured, now).unwrap();
    assert_eq!(late.start_us, None);
    assert!((late.late_s - 0.2).abs() < 1e-12);
    m.start_utime = now - 600_000;
    let e = a.admit(&m, "left", &measured, now).unwrap_err();
    assert!(matches!(e, Refusal::Stale { .. }), "{e}");
    assert!(e.to_string().contains("bridge clock"), "{e}");
    m.start_utime = now + 11_000_000;
    let e = a.admit(&m, "left", &measured, now).unwrap_err();
    assert!(matches!(e, Refusal::TooFarAhead { .. }), "{e}");
    // A host epoch time against a controller clock is refused, not waited for.
    m.start_utime = 1_797_428_942_830_000;
    assert!(matches!(
        a.admit(&m, "left", &measured, now),
        Err(Refusal::TooFarAhead { .. })
    ));
    m.start_utime = 0;
    assert_eq!(a.admit(&m, "left", &measured, now).unwrap().start_us, None);
}

#[test]
fn the_first_point_must_be_where_the_arm_is() {
    let a = Admission::iiwa14();
    let m = move0(0.1, 1.0);
    let mut measured = vec![0.1; DOF];
    measured[4] += 0.019;
    assert!(a.admit(&m, "left", &measured, 0).is_ok());
    measured[4] += 0.002;
    let e = a.admit(&m, "left", &measured, 0).unwrap_err();
    assert!(matches!(e, Refusal::StartsAway { joint: 4, .. }), "{e}");
    measured[4] = f64::NAN;
    assert!(a.admit(&m, "left", &measured, 0).is_err());
}

#[test]
fn the_margin_and_the_bridges_velocity_scale_narrow_the_urdf() {
    let urdf = JointLimits::iiwa14();
    let a = Admission::iiwa14();
    let margin = DEFAULT_POSITION_MARGIN_DEG.to_radians();
    assert!((a.limits().upper[0] - (urdf.upper[0] - margin)).abs() < 1e-12);
    assert_eq!(a.limits().velocity, urdf.velocity);
    // 0.5 rad in 1 s peaks at 0.75 rad/s: fine at full speed, not at a quarter.
    assert!(check(&move0(0.5, 1.0)).is_ok());
    let slow = Admission::new(
        urdf,
        AdmissionConfig {
            velocity_scale: 0.25,
            ..AdmissionConfig::default()
        },
    )
    .unwrap();
    let m = move0(0.5, 1.0);
    assert!(matches!(
        slow.admit(&m, "left", &m.position[0], 0),
        Err(Refusal::VelocityLimit { joint: 0, .. })
    ));
    for bad in [0.0, 1.5, f64::NAN] {
        let c = AdmissionConfig {
            velocity_scale: bad,
            ..AdmissionConfig::default()
        };
        let e = Admission::new(urdf, c).unwrap_err();
        assert_eq!(e.field, "velocity_scale");
    }
    // Within the margin of the URDF range: refused although the URDF allows it.
    let mut m = move0(0.0, 1.0);
    for row in &mut m.position {
        row[2] = urdf.upper[2] - 0.5 * margin;
    }
    let e = a.admit(&m, "left", &m.position[0], 0).unwrap_err();
    assert!(matches!(e, Refusal::PositionLimit { joint: 2, .. }), "{e}");
}

#[test]
fn the_planners_model_stays_inside_what_the_bridges_admit() {
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../models");
    let cell = tma_cell::Cell::load(&dir).unwrap();
    let admitted = limits();
    for (j, joint) in cell.model().joints.iter().enumerate() {
        assert!(
            joint.lower >= admitted.lower[j] - POSITION_TOLERANCE
                && joint.upper <= admitted.upper[j] + POSITION_TOLERANCE,
            "joint {j}: the cell plans in [{}, {}], the bridges admit [{}, {}]: \
             models/cell.toml's joint_limit_margin_deg is below DEFAULT_POSITION_MARGIN_DEG",
            joint.lower,
            joint.upper,
            admitted.lower[j],
            admitted.upper[j]
        );
    }
}
