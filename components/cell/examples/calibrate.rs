//! Estimates how often the time-optimal sequence collides when both arms move
//! simultaneously, round by round — the calibration target of `models/cell.toml`
//! (the project aims at 30–60 %; the paper measured 46.6 %).
//!
//! Stand-in for the real pipeline: node-to-node costs are the durations of this
//! crate's rest-to-rest joint moves between IK solutions of the approach poses;
//! the best assignment and order (balance ≤ 2 per arm, reachability) is found by
//! enumeration (= R-BILP's optimum); round r moves each arm's r-th piece
//! (previous place or home → pick → place, → home after the last), checked with
//! [`tma_cell::Cell::check_trajectory_pair`].
//!
//! `cargo run --release -p tma-cell --example calibrate [configs] [models_dir]`

use tma_cell::scenario::{Scenario, DEFAULT_PIECES};
use tma_cell::trajectory::JointTrajectory;
use tma_cell::trajectory_pair::ArmMotion;
use tma_cell::{Arm, Cell, JointVector};

struct ArmNodes {
    pick_above: Vec<Option<JointVector>>,
    pick: Vec<Option<JointVector>>,
    place_above: Vec<Option<JointVector>>,
    place: Vec<Option<JointVector>>,
}

fn nodes(cell: &Cell, arm: &Arm, s: &Scenario) -> ArmNodes {
    let solve =
        |p: &tma_cell::simple_round::PlanarPose| -> (Option<JointVector>, Option<JointVector>) {
            let above = cell
                .reach(arm, &cell.approach_pose(p.x, p.y, p.yaw), &arm.home)
                .ok();
            let at = above.and_then(|a| {
                cell.reach(arm, &cell.grasp_pose(p.x, p.y, p.yaw), &a.q)
                    .ok()
            });
            (above.map(|a| a.q), at.map(|a| a.q))
        };
    let (mut n1, mut n2, mut n3, mut n4) = (vec![], vec![], vec![], vec![]);
    for p in &s.pieces {
        let (a, b) = solve(&p.pick);
        let (c, d) = solve(&p.place);
        let ok = a.is_some() && b.is_some() && c.is_some() && d.is_some();
        n1.push(a.filter(|_| ok));
        n2.push(b.filter(|_| ok));
        n3.push(c.filter(|_| ok));
        n4.push(d.filter(|_| ok));
    }
    ArmNodes {
        pick_above: n1,
        pick: n2,
        place_above: n3,
        place: n4,
    }
}

fn permutations(items: &[usize]) -> Vec<Vec<usize>> {
    if items.len() <= 1 {
        return vec![items.to_vec()];
    }
    let mut out = vec![];
    for i in 0..items.len() {
        let mut rest = items.to_vec();
        let x = rest.remove(i);
        for mut p in permutations(&rest) {
            p.insert(0, x);
            out.push(p);
        }
    }
    out
}

fn main() {
    let n: usize = std::env::args()
        .nth(1)
        .and_then(|a| a.parse().ok())
        .unwrap_or(200);
    let dir = std::env::args().nth(2).unwrap_or_else(|| "models".into());
    let cell = match Cell::load(&dir) {
        Ok(c) => c,
        Err(e) => {
            eprintln!("{e}");
            std::process::exit(1);
        }
    };
    let (vs, acc) = (
        cell.config.velocity_scaling,
        cell.config.acceleration_scaling,
    );
    let (l, r) = (&cell.arms[0], &cell.arms[1]);
    let opts = cell.pair_check_options();
    let (mut colliding, mut used, mut three_rounds) = (0, 0, 0);
    let mut check_us = Vec::new();
    for seed in 0..n as u64 {
        let Ok(s) = Scenario::random(&cell, DEFAULT_PIECES, seed) else {
            continue;
        };
        let arms = [nodes(&cell, l, &s), nodes(&cell, r, &s)];
        let dur = |k: usize, a: &JointVector, b: &JointVector| {
            cell.arms[k].point_to_point(a, b, vs, acc).duration()
        };
        let route_cost = |k: usize, order: &[usize]| -> f64 {
            let nd = &arms[k];
            let mut at = cell.arms[k].home;
            let mut t = 0.0;
            for &i in order {
                let (Some(pa), Some(pp), Some(da), Some(dp)) =
                    (nd.pick_above[i], nd.pick[i], nd.place_above[i], nd.place[i])
                else {
                    return f64::INFINITY;
                };
                t += dur(k, &at, &pa)
                    + 2.0 * dur(k, &pa, &pp)
                    + dur(k, &pa, &da)
                    + 2.0 * dur(k, &da, &dp);
                at = da;
            }
            t + dur(k, &at, &cell.arms[k].home)
        };
        let p = s.pieces.len();
        let mut best: Option<(f64, Vec<usize>, Vec<usize>)> = None;
        for balanced in [true, false] {
            for mask in 0..(1u32 << p) {
                let left: Vec<usize> = (0..p).filter(|i| mask & (1 << i) != 0).collect();
                let right: Vec<usize> = (0..p).filter(|i| mask & (1 << i) == 0).collect();
                if balanced && (left.len() > p.div_ceil(2) || right.len() > p.div_ceil(2)) {
                    continue;
                }
                let bl = permutations(&left)
                    .into_iter()
                    .map(|o| (route_cost(0, &o), o))
                    .min_by(|a, b| a.0.total_cmp(&b.0));
                let br = permutations(&right)
                    .into_iter()
                    .map(|o| (route_cost(1, &o), o))
                    .min_by(|a, b| a.0.total_cmp(&b.0));
                if let (Some((cl, ol)), Some((cr, or))) = (bl, br) {
                    let c = cl + cr;
                    if c.is_finite() && best.as_ref().is_none_or(|b| c < b.0) {
                        best = Some((c, ol, or));
                    }
                }
            }
            if best.is_some() {
                break;
            }
        }
        let Some((_, mut ol, mut or)) = best else {
            continue;
        };
        if std::env::var_os("CALIBRATE_NATURAL").is_some() {
            let mut idx: Vec<usize> = (0..p).collect();
            idx.sort_by(|a, b| s.pieces[*a].pick.x.total_cmp(&s.pieces[*b].pick.x));
            ol = idx[..p / 2].to_vec();
            or = idx[p / 2..].to_vec();
        }
        used += 1;
        if std::env::var_os("CALIBRATE_VERBOSE").is_some() {
            let xy = |o: &[usize]| {
                o.iter()
                    .map(|&i| format!("({:.2},{:.2})", s.pieces[i].pick.x, s.pieces[i].pick.y))
                    .collect::<Vec<_>>()
                    .join(" ")
            };
            eprintln!(
                "seed {seed}: left {} [{:.1} s] | right {} [{:.1} s]",
                xy(&ol),
                route_cost(0, &ol),
                xy(&or),
                route_cost(1, &or)
            );
        }
        let rounds = ol.len().max(or.len());
        three_rounds += usize::from(rounds > 2);
        let round_traj = |k: usize, order: &[usize], r: usize| -> JointTrajectory {
            let arm = &cell.arms[k];
            let nd = &arms[k];
            let from = if r == 0 {
                arm.home
            } else {
                order
                    .get(r - 1)
                    .and_then(|&i| nd.place_above[i])
                    .unwrap_or(arm.home)
            };
            let Some(&i) = order.get(r) else {
                return JointTrajectory::hold(from, 0.0);
            };
            let (Some(pa), Some(pp), Some(da), Some(dp)) =
                (nd.pick_above[i], nd.pick[i], nd.place_above[i], nd.place[i])
            else {
                return JointTrajectory::hold(from, 0.0);
            };
            let mut way = vec![from, pa, pp, pa, da, dp, da];
            if r + 1 == order.len() {
                way.push(arm.home);
            }
            let mut t = JointTrajectory::hold(from, 0.0);
            for w in way.windows(2) {
                t = t.then(&arm.point_to_point(&w[0], &w[1], vs, acc));
            }
            t
        };
        let mut hit = false;
        let piece = cell.carried_piece();
        for round in 0..rounds {
            let (ta, tb) = (round_traj(0, &ol, round), round_traj(1, &or, round));
            let (ma, mb) = (
                ArmMotion {
                    arm: l,
                    trajectory: &ta,
                    carrying: &[],
                    piece,
                },
                ArmMotion {
                    arm: r,
                    trajectory: &tb,
                    carrying: &[],
                    piece,
                },
            );
            let t0 = std::time::Instant::now();
            let rep = cell.check_trajectory_pair(&ma, &mb, &opts);
            check_us.push(t0.elapsed().as_secs_f64() * 1e6);
            if !rep.is_clear() {
                if std::env::var_os("CALIBRATE_VERBOSE").is_some() {
                    eprintln!(
                        "seed {seed} round {round}: {:?} (durations {:.1} s / {:.1} s)",
                        rep.collision,
                        ta.duration(),
                        tb.duration()
                    );
                }
                hit = true;
                break;
            }
        }
        colliding += usize::from(hit);
    }
    check_us.sort_by(f64::total_cmp);
    let median = check_us.get(check_us.len() / 2).copied().unwrap_or(0.0);
    println!(
        "{used} configurations: {colliding} collide ({:.1} %), {three_rounds} need three rounds ({:.1} %); median round-pair check {median:.0} µs",
        100.0 * colliding as f64 / used.max(1) as f64,
        100.0 * three_rounds as f64 / used.max(1) as f64
    );
}
