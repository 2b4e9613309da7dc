//! Arm–arm, self and environment queries against brute force and known poses.

use super::*;
use crate::cell::tests::cell;
use crate::ik::joint_distance;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

fn random_q(arm: &Arm, rng: &mut ChaCha8Rng) -> JointVector {
    std::array::from_fn(|k| rng.gen_range(arm.model.joints[k].lower..arm.model.joints[k].upper))
}

fn brute(a: &ArmShapes, b: &ArmShapes) -> f64 {
    let mut best = f64::INFINITY;
    for ca in a.capsules() {
        for cb in b.capsules() {
            best = best.min(capsule_capsule_distance(ca, cb));
        }
    }
    best
}

#[test]
fn branch_and_bound_equals_brute_force() {
    let c = cell();
    let (l, r) = (&c.arms[0], &c.arms[1]);
    let mut rng = ChaCha8Rng::seed_from_u64(7);
    let piece = c.carried_piece();
    let mut colliding = 0;
    for i in 0..3000 {
        let (qa, qb) = (random_q(l, &mut rng), random_q(r, &mut rng));
        let carry = (i % 3 == 0).then_some(&piece);
        let (sa, sb) = (l.shapes(&qa, carry), r.shapes(&qb, None));
        let d = arm_arm_distance(&sa, &sb);
        let want = brute(&sa, &sb);
        assert!(
            (d.distance - want).abs() < 1e-12,
            "{} vs {want}",
            d.distance
        );
        let pair = capsule_capsule_distance(&sa.capsules[d.capsule_a], &sb.capsules[d.capsule_b]);
        assert!(
            (pair - d.distance).abs() < 1e-12,
            "reported pair realises the distance"
        );
        for margin in [0.0, 0.02, 0.1] {
            assert_eq!(arm_arm_clear(&sa, &sb, margin), want > margin);
        }
        colliding += usize::from(want <= 0.0);
    }
    assert!(
        colliding > 5,
        "random states should sometimes collide: {colliding}"
    );
}

#[test]
fn both_tcps_at_one_point_collide_at_the_grippers() {
    let c = cell();
    let (l, r) = (&c.arms[0], &c.arms[1]);
    let pose = c.grasp_pose(0.0, 0.0, 0.0);
    let solve = |arm: &Arm| {
        arm.model
            .ik_nearest(&arm.base.inverse().compose(&pose), &arm.home)
            .map(|s| s.q)
    };
    let (Ok(qa), Ok(qb)) = (solve(l), solve(r)) else {
        panic!("centre of the table unreachable")
    };
    let contact = c.arm_arm_distance(l, &qa, None, r, &qb, None);
    assert!(contact.distance < 0.0, "{contact:?}");
    let gripper = [
        "palm", "finger_a", "finger_b", "finger_c", "link7", "link6", "link5",
    ];
    assert!(gripper.contains(&contact.link_a.as_str()), "{contact:?}");
}

#[test]
fn homes_are_clear_of_everything() {
    let c = cell();
    let (l, r) = (&c.arms[0], &c.arms[1]);
    let d = c.arm_arm_distance(l, &l.home, None, r, &r.home, None);
    assert!(d.distance > 0.2, "homes {d:?}");
    for arm in &c.arms {
        assert_eq!(c.check_static(arm, &arm.home, None), Ok(()));
    }
}

#[test]
fn arm_folded_into_the_table_is_reported() {
    let c = cell();
    let arm = &c.arms[0];
    // Joint 2 at +115°, straight arm: the upper arm lies nearly flat and the
    // forearm and gripper go through the table top.
    let q = [0.0, 115f64.to_radians(), 0.0, 0.0, 0.0, 0.0, 0.0];
    let e = c.check_static(arm, &q, None);
    assert!(
        matches!(&e, Err(contact) if contact.link_b == "table"),
        "{e:?}"
    );
}

#[test]
fn folding_the_gripper_onto_the_upper_arm_is_a_self_collision() {
    let c = cell();
    let arm = &c.arms[0];
    let q = [
        0.0,
        0.0,
        0.0,
        -120f64.to_radians(),
        0.0,
        -120f64.to_radians(),
        0.0,
    ];
    let s = c.self_distance(arm, &q, None);
    assert!(s.as_ref().is_some_and(|s| s.distance < 0.0), "{s:?}");
    let home = c.self_distance(arm, &arm.home, Some(&c.carried_piece()));
    assert!(home.as_ref().is_some_and(|s| s.distance > 0.0), "{home:?}");
    assert!(joint_distance(&arm.home, &q) > 0.1);
}
