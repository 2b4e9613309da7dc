use super::*;
use tma_lcmtypes::tma::JointTrajectory;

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

fn check(m: &JointTrajectory) -> Result<Trajectory, tma_wire::Refusal> {
    let measured = m.position[0].clone();
    tma_wire::Admission::iiwa14()
        .admit(m, "left", &measured, 0)
        .map(Trajectory::from)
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
