//! IK round trips on random configurations.

use super::*;
use crate::cell::tests::cell;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

fn random_q(m: &ArmModel, rng: &mut ChaCha8Rng) -> JointVector {
    std::array::from_fn(|k| rng.gen_range(m.joints[k].lower..m.joints[k].upper))
}

#[test]
fn ik_at_the_arm_angle_recovers_the_configuration() {
    let m = cell().model();
    let mut rng = ChaCha8Rng::seed_from_u64(1);
    let mut checked = 0;
    for _ in 0..2000 {
        let q = random_q(m, &mut rng);
        if q[1].abs() < 1e-3 || q[3].abs() < 1e-3 || q[5].abs() < 1e-3 {
            continue;
        }
        let tcp = m.fk_tcp(&Frame::IDENTITY, &q);
        let Some(psi) = m.arm_angle(&q) else { continue };
        let sols = m.ik_at(&tcp, psi, &q).unwrap_or_default();
        let best = sols
            .iter()
            .map(|s| joint_distance(&s.q, &q))
            .fold(f64::INFINITY, f64::min);
        assert!(
            best < 1e-7,
            "q {q:?}: nearest of {} solutions is {best}",
            sols.len()
        );
        checked += 1;
    }
    assert!(checked > 1900);
}

#[test]
fn fk_of_ik_nearest_matches_the_pose_on_thousands_of_poses() {
    let m = cell().model();
    let mut rng = ChaCha8Rng::seed_from_u64(2);
    for _ in 0..3000 {
        let q = random_q(m, &mut rng);
        let tcp = m.fk_tcp(&Frame::IDENTITY, &q);
        let seed = random_q(m, &mut rng);
        let sol = m.ik_nearest(&tcp, &seed);
        let Ok(sol) = sol else {
            panic!("reachable pose from {q:?} not solved: {sol:?}")
        };
        assert!(m.within_limits(&sol.q));
        let (dp, da) = m.fk_tcp(&Frame::IDENTITY, &sol.q).error_to(&tcp);
        assert!(dp < 1e-6 && da < 1e-6, "{dp} {da}");
    }
}

#[test]
fn nearest_to_the_generating_configuration_is_that_configuration() {
    let m = cell().model();
    let mut rng = ChaCha8Rng::seed_from_u64(3);
    for _ in 0..300 {
        let q = random_q(m, &mut rng);
        let tcp = m.fk_tcp(&Frame::IDENTITY, &q);
        let Ok(sol) = m.ik_nearest(&tcp, &q) else {
            panic!("no solution for {q:?}")
        };
        assert!(joint_distance(&sol.q, &q) < 1e-4, "{:?} vs {q:?}", sol.q);
    }
}

#[test]
fn unreachable_poses_say_why() {
    let m = cell().model();
    let far = crate::cell::top_down(1.5, 0.0, 0.2, 0.0);
    assert!(matches!(
        m.ik_nearest(&far, &[0.0; DOF]),
        Err(IkFailure::OutOfReach { .. })
    ));
    // Wrist at the shoulder: too close.
    let near = crate::cell::top_down(0.0, 0.0, 0.36 - 0.126 - 0.19, 0.0);
    let e = m.ik_nearest(&near, &[0.0; DOF]);
    assert!(matches!(e, Err(IkFailure::OutOfReach { .. })), "{e:?}");
    let text = e.err().map(|e| e.to_string()).unwrap_or_default();
    assert!(text.contains("out of reach"), "{text}");
}

#[test]
fn joint_limits_are_reported_when_geometry_allows_the_pose() {
    let m = cell().model();
    // Straight below the base: the wrist is 0.54 m from the shoulder (within
    // reach) but the upper arm would have to tilt 133° from vertical (limit 120°).
    let behind = crate::cell::top_down(0.0, 0.0, -0.5, 0.0);
    let r = m.ik_nearest(&behind, &[0.0; DOF]);
    assert!(matches!(r, Err(IkFailure::JointLimits)), "{r:?}");
}
