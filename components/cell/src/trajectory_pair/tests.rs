//! Trajectory-pair checks against dense sampling.

use super::*;
use crate::cell::tests::cell;
use crate::simple_round::PlanarPose;

fn motion<'a>(
    arm: &'a Arm,
    traj: &'a JointTrajectory,
    carrying: &'a [(f64, f64)],
    cell: &Cell,
) -> ArmMotion<'a> {
    ArmMotion {
        arm,
        trajectory: traj,
        carrying,
        piece: cell.carried_piece(),
    }
}

#[test]
fn both_arms_picking_at_the_centre_collide_and_are_named() {
    let c = cell();
    let (l, r) = (&c.arms[0], &c.arms[1]);
    let p = PlanarPose {
        x: 0.0,
        y: 0.0,
        yaw: 0.0,
    };
    let place_l = PlanarPose {
        x: -0.1,
        y: 0.4,
        yaw: 0.0,
    };
    let place_r = PlanarPose {
        x: 0.1,
        y: -0.4,
        yaw: 0.0,
    };
    let (Ok(rl), Ok(rr)) = (
        c.simple_round(l, &p, &place_l),
        c.simple_round(r, &p, &place_r),
    ) else {
        panic!()
    };
    let cl = [rl.carrying];
    let cr = [rr.carrying];
    let rep = c.check_trajectory_pair(
        &motion(l, &rl.trajectory, &cl, c),
        &motion(r, &rr.trajectory, &cr, c),
        &c.pair_check_options(),
    );
    let Some(hit) = &rep.collision else {
        panic!("no collision: {rep:?}")
    };
    assert!(
        hit.distance <= c.margin() && hit.time > 0.0 && !hit.link_a.is_empty(),
        "{hit:?}"
    );
}

#[test]
fn separate_corners_are_clear_and_no_dense_sample_is_closer_than_the_guarantee() {
    let c = cell();
    let (l, r) = (&c.arms[0], &c.arms[1]);
    let pl = PlanarPose {
        x: -0.05,
        y: 0.18,
        yaw: 0.4,
    };
    let pr = PlanarPose {
        x: 0.05,
        y: -0.18,
        yaw: -0.3,
    };
    let (Ok(rl), Ok(rr)) = (
        c.simple_round(
            l,
            &pl,
            &PlanarPose {
                x: -0.1,
                y: 0.4,
                yaw: 0.0,
            },
        ),
        c.simple_round(
            r,
            &pr,
            &PlanarPose {
                x: 0.1,
                y: -0.4,
                yaw: 0.0,
            },
        ),
    ) else {
        panic!()
    };
    let (cl, cr) = ([rl.carrying], [rr.carrying]);
    let (ml, mr) = (
        motion(l, &rl.trajectory, &cl, c),
        motion(r, &rr.trajectory, &cr, c),
    );
    let opts = PairCheckOptions {
        stop_at_first: false,
        ..c.pair_check_options()
    };
    let rep = c.check_trajectory_pair(&ml, &mr, &opts);
    assert!(rep.is_clear(), "{rep:?}");
    let end = rl.trajectory.end_time().max(rr.trajectory.end_time());
    let piece = c.carried_piece();
    let mut dense_min = f64::INFINITY;
    for i in 0..=20000 {
        let t = end * i as f64 / 20000.0;
        let ca = (rl.carrying.0..=rl.carrying.1)
            .contains(&t)
            .then_some(&piece);
        let cb = (rr.carrying.0..=rr.carrying.1)
            .contains(&t)
            .then_some(&piece);
        let d = c.arm_arm_distance(
            l,
            &rl.trajectory.position(t),
            ca,
            r,
            &rr.trajectory.position(t),
            cb,
        );
        dense_min = dense_min.min(d.distance);
    }
    assert!(
        dense_min >= rep.guarantee - 1e-12,
        "dense {dense_min} < guarantee {}",
        rep.guarantee
    );
    assert!(rep.closest.distance >= dense_min - 1e-12);
    assert!(
        rep.steps < 20000,
        "advancement should need far fewer states: {}",
        rep.steps
    );
}
