//! The crate's benchmarks for `tma bench` (medians printed by the runner):
//! `fk`, `ik`, `arm_arm_distance`, `arm_arm_distance_shapes`, `trajectory_pair_check`.

use crate::cell::Cell;
use crate::scenario::{Scenario, DEFAULT_PIECES};
use crate::trajectory_pair::ArmMotion;
use std::hint::black_box;
use std::path::Path;
use tma_bench::Bench;

/// The benchmarks, on the committed cell (`models/` of the workspace). Empty
/// when the cell does not load (the runner then has nothing of ours to time).
pub fn benches() -> Vec<Bench> {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../models");
    let Ok(cell) = Cell::load(&dir) else {
        return Vec::new();
    };
    let mut out = Vec::new();

    let arm = cell.arms[0].clone();
    let qs = sample_configurations(&cell, 64);
    let mut i = 0;
    let a = arm.clone();
    let q1 = qs.clone();
    out.push(Bench::new(
        "fk",
        "forward kinematics of one arm: 8 link frames, palm and TCP",
        move || {
            i = (i + 1) % q1.len();
            black_box(a.fk(black_box(&q1[i])));
        },
    ));

    let poses: Vec<_> = qs
        .iter()
        .map(|q| arm.model.fk_tcp(&crate::frame::Frame::IDENTITY, q))
        .collect();
    let (a, seed) = (arm.clone(), arm.home);
    let mut i = 0;
    out.push(Bench::new(
        "ik",
        "analytic IK nearest a seed for one reachable TCP pose (all branches, arm-angle search)",
        move || {
            i = (i + 1) % poses.len();
            let _ = black_box(a.model.ik_nearest(black_box(&poses[i]), &seed));
        },
    ));

    let (l, r) = (cell.arms[0].clone(), cell.arms[1].clone());
    let pairs: Vec<_> = (0..qs.len())
        .map(|k| (qs[k], qs[(k * 7 + 3) % qs.len()]))
        .collect();
    let piece = cell.carried_piece();
    let mut i = 0;
    out.push(Bench::new(
        "arm_arm_distance",
        "minimum distance between the two arms at one pair of configurations (FK of both + capsules, left carrying a piece)",
        move || {
            i = (i + 1) % pairs.len();
            let (qa, qb) = &pairs[i];
            let sa = l.shapes(qa, Some(&piece));
            let sb = r.shapes(qb, None);
            black_box(crate::collision::arm_arm_distance(&sa, &sb));
        },
    ));

    let (l, r) = (cell.arms[0].clone(), cell.arms[1].clone());
    let shapes: Vec<_> = (0..qs.len())
        .map(|k| {
            (
                l.shapes(&qs[k], Some(&piece)),
                r.shapes(&qs[(k * 7 + 3) % qs.len()], None),
            )
        })
        .collect();
    let mut i = 0;
    out.push(Bench::new(
        "arm_arm_distance_shapes",
        "the distance query alone, on capsules already placed by FK (as in a trajectory check)",
        move || {
            i = (i + 1) % shapes.len();
            let (sa, sb) = &shapes[i];
            black_box(crate::collision::arm_arm_distance(
                black_box(sa),
                black_box(sb),
            ));
        },
    ));

    // A whole round of both arms (simple joint-interpolated rounds): the left
    // arm's of a random configuration's first piece, the right arm's of its
    // last, in the first seeded configuration where both arms can do theirs.
    let round = (0..50).find_map(|seed| {
        let s = Scenario::random(&cell, DEFAULT_PIECES, seed).ok()?;
        let (first, last) = (s.pieces.first()?, s.pieces.last()?);
        let rl = cell
            .simple_round(&cell.arms[0], &first.pick, &first.place)
            .ok()?;
        let rr = cell
            .simple_round(&cell.arms[1], &last.pick, &last.place)
            .ok()?;
        Some((rl, rr))
    });
    if let Some((rl, rr)) = round {
        let opts = crate::trajectory_pair::PairCheckOptions {
            stop_at_first: false,
            ..cell.pair_check_options()
        };
        let c = cell.clone();
        out.push(Bench::new(
            "trajectory_pair_check",
            "checks one pick-and-place round of both arms (≈25 s of motion) end to end",
            move || {
                let (cl, cr) = ([rl.carrying], [rr.carrying]);
                let ma = ArmMotion {
                    arm: &c.arms[0],
                    trajectory: &rl.trajectory,
                    carrying: &cl,
                    piece,
                };
                let mb = ArmMotion {
                    arm: &c.arms[1],
                    trajectory: &rr.trajectory,
                    carrying: &cr,
                    piece,
                };
                black_box(c.check_trajectory_pair(&ma, &mb, &opts));
            },
        ));
    }
    out
}

/// Configurations spread over the workspace: IK solutions of random grasp and
/// approach poses in and around the pick area (what planners query).
fn sample_configurations(cell: &Cell, n: usize) -> Vec<crate::arm_model::JointVector> {
    let arm = &cell.arms[0];
    let mut out = Vec::with_capacity(n);
    let mut seed = 0;
    while out.len() < n && seed < 10 * n as u64 {
        if let Ok(s) = Scenario::random(cell, 1, seed) {
            let p = &s.pieces[0].pick;
            if let Ok((sol, _)) = cell.reach_piece(arm, p, &arm.home) {
                out.push(sol.q);
            }
        }
        seed += 1;
    }
    if out.is_empty() {
        out.push(arm.home);
    }
    out
}

#[cfg(test)]
mod tests {
    #[test]
    fn all_four_benches_exist_and_run() {
        let mut b = super::benches();
        let names: Vec<_> = b.iter().map(|b| b.name).collect();
        assert_eq!(
            names,
            [
                "fk",
                "ik",
                "arm_arm_distance",
                "arm_arm_distance_shapes",
                "trajectory_pair_check"
            ]
        );
        for bench in &mut b {
            (bench.run)();
        }
    }
}
