//! The check against a standing arm, against dense sampling and the general
//! pair check; the point bounds against finite differences.

use super::super::bounds::point_bounds;
use super::*;
use crate::cell::tests::cell;
use crate::scenario::{Scenario, DEFAULT_PIECES};
use crate::simple_round::Round;
use crate::trajectory::JointTrajectory;

/// Rounds of the left arm (first piece) and the right arm (last piece) of
/// the first `n` seeded scenarios where both can do theirs.
fn rounds(n: usize) -> Vec<(Round, Round)> {
    let c = cell();
    (0..200)
        .filter_map(|seed| {
            let s = Scenario::random(c, DEFAULT_PIECES, seed).ok()?;
            let (f, l) = (s.pieces.first()?, s.pieces.last()?);
            let rl = c.simple_round(&c.arms[0], &f.pick, &f.place).ok()?;
            let rr = c.simple_round(&c.arms[1], &l.pick, &l.place).ok()?;
            Some((rl, rr))
        })
        .take(n)
        .collect()
}

fn held(r: &Round, t: f64) -> Option<CarriedPiece> {
    (r.carrying.0..=r.carrying.1)
        .contains(&t)
        .then_some(cell().carried_piece())
}

#[test]
fn point_bounds_cover_finite_difference_speeds_and_accelerations() {
    let c = cell();
    let arm = &c.arms[0];
    let piece = c.carried_piece();
    let radii = arm
        .model
        .motion_radii(piece.local_capsule().1.norm() + piece.local_capsule().2);
    let (rl, _) = &rounds(1)[0];
    let traj = &rl.trajectory;
    let tcp = |t: f64| {
        arm.fk_tcp(&traj.position(t))
            .point(&piece.local_capsule().1)
    };
    let h = 1e-3;
    let mut t = 0.0;
    while t < traj.end_time() {
        let b = point_bounds(traj, &radii, t, t + 0.5);
        for k in 1..50 {
            let x = t + 0.01 * k as f64;
            let v = (tcp(x + h) - tcp(x - h)).norm() / (2.0 * h);
            let a = (tcp(x + h) - 2.0 * tcp(x) + tcp(x - h)).norm() / (h * h);
            assert!(v <= b.speed + 1e-6, "speed {v} > {} at {x}", b.speed);
            assert!(
                a <= b.acceleration + 1e-3,
                "acc {a} > {} at {x}",
                b.acceleration
            );
        }
        t += 0.5;
    }
}

#[test]
fn agrees_with_dense_sampling_and_the_pair_check() {
    let c = cell();
    let (l, r) = (&c.arms[0], &c.arms[1]);
    let opts = c.pair_check_options();
    let (mut hits, mut clear) = (0, 0);
    // States evaluated on clear windows: (this check, the general one).
    let mut steps = (0, 0);
    for (rl, rr) in rounds(6) {
        let carrying = [rl.carrying];
        let mover = ArmMotion {
            arm: l,
            trajectory: &rl.trajectory,
            carrying: &carrying,
            piece: c.carried_piece(),
        };
        let end = rl.trajectory.end_time();
        for k in 0..8 {
            let ts = rr.trajectory.end_time() * k as f64 / 8.0;
            let (qs, ps) = (rr.trajectory.position(ts), held(&rr, ts));
            let still = StillArm::new(r, &qs, ps.as_ref());
            let from = end * (k % 3) as f64 / 6.0;
            let rep = c.check_against_still(&mover, (from, end), &still, &opts);
            // Dense sampling of the same window.
            let mut dense = (f64::INFINITY, f64::NAN);
            for i in 0..=20000 {
                let t = from + (end - from) * i as f64 / 20000.0;
                let d = c
                    .arm_arm_distance(
                        l,
                        &rl.trajectory.position(t),
                        held(&rl, t).as_ref(),
                        r,
                        &qs,
                        ps.as_ref(),
                    )
                    .distance;
                if d < dense.0 {
                    dense = (d, t);
                }
            }
            // The general check on the same motion (a suffix against a hold).
            let rest = suffix(&rl.trajectory, from);
            let rest_carry = [(rl.carrying.0 - from, rl.carrying.1 - from)];
            let hold = JointTrajectory::hold(qs, 0.0);
            let hold_carry: &[(f64, f64)] = if ps.is_some() {
                &[(0.0, f64::INFINITY)]
            } else {
                &[]
            };
            let general = c.check_trajectory_pair(
                &ArmMotion {
                    trajectory: &rest,
                    carrying: &rest_carry,
                    ..mover
                },
                &ArmMotion {
                    arm: r,
                    trajectory: &hold,
                    carrying: hold_carry,
                    piece: c.carried_piece(),
                },
                &opts,
            );
            match &rep.collision {
                Some(hit) => {
                    hits += 1;
                    assert!(
                        hit.distance <= opts.margin && (from..=end).contains(&hit.time),
                        "{hit:?}"
                    );
                    assert!(
                        dense.0 <= opts.margin + 1e-4,
                        "dense {dense:?}, hit {hit:?}"
                    );
                }
                None => {
                    clear += 1;
                    assert!(
                        dense.0 >= rep.guarantee - 1e-12,
                        "dense {dense:?} < {}",
                        rep.guarantee
                    );
                    steps = (steps.0 + rep.steps, steps.1 + general.steps);
                }
            }
            if (dense.0 - opts.margin).abs() > 1e-3 {
                assert_eq!(
                    rep.is_clear(),
                    general.is_clear(),
                    "dense {dense:?}: {rep:?} vs {general:?}"
                );
            }
        }
    }
    assert!(
        hits > 0 && clear > 0,
        "both outcomes covered: {hits} hits, {clear} clear"
    );
    assert!(
        steps.0 < steps.1,
        "fewer states than the general check on clear windows: {steps:?}"
    );
}

/// The trajectory on `[s, end]` from 0 (as the hybrid strategy cuts it).
fn suffix(t: &JointTrajectory, s: f64) -> JointTrajectory {
    let (q, qd) = t.sample(s);
    let mut out = vec![crate::trajectory::TrajectorySample { t: 0.0, q, qd }];
    out.extend(
        t.samples()
            .iter()
            .filter(|x| x.t > s + 1e-9)
            .map(|x| crate::trajectory::TrajectorySample { t: x.t - s, ..*x }),
    );
    JointTrajectory::new(out).unwrap_or_else(|_| JointTrajectory::hold(q, 0.0))
}

#[test]
fn capsule_end_velocities_are_the_finite_differences() {
    let c = cell();
    let arm = &c.arms[1];
    let (_, rr) = &rounds(1)[0];
    let piece = c.carried_piece();
    let h = 1e-6;
    for k in 1..20 {
        let t = rr.trajectory.end_time() * k as f64 / 20.0;
        let (q, qd) = rr.trajectory.sample(t);
        let m = MoverState::new(arm, &arm.fk(&q), &qd, Some(&piece));
        let at = |x: f64| arm.shapes(&rr.trajectory.position(x), Some(&piece));
        let (before, after) = (at(t - h), at(t + h));
        for i in 0..m.shapes.len {
            let fd = [
                (after.capsules[i].a - before.capsules[i].a) / (2.0 * h),
                (after.capsules[i].b - before.capsules[i].b) / (2.0 * h),
            ];
            for (e, (fd, exact)) in fd.iter().zip(&m.ends[i]).enumerate() {
                assert!(
                    (fd - exact).norm() < 1e-6,
                    "capsule {i} end {e} at {t}: {fd:?} vs {exact:?}"
                );
            }
        }
    }
}
