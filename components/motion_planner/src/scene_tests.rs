//! Motions among pieces lying on the table: planned around them, checked
//! with the carried piece, and what the same motion would hit without them.

use crate::clearance::{Checker, Scene};
use crate::planner::{Motion, MotionPlanner};
use crate::test_cell::cell;
use crate::PlannerConfig;
use std::sync::Arc;
use tma_cell::trajectory::JointTrajectory;
use tma_cell::{Arm, Cell, TablePiece};

fn planner(c: &Cell, arm: &str) -> MotionPlanner {
    match MotionPlanner::new(Arc::new(c.clone()), arm, PlannerConfig::from_cell(c)) {
        Ok(p) => p,
        Err(e) => panic!("{e}"),
    }
}

/// The first contact of `t` with `scene`, sampled every 5 ms (the planner's
/// own check is exact; this one only needs to find what it names).
fn first_contact(c: &Cell, arm: &Arm, t: &JointTrajectory, scene: &Scene) -> Option<String> {
    let k = Checker::with_scene(c, arm, scene);
    let n = (t.duration() / 0.005).ceil() as usize;
    (0..=n).find_map(|i| {
        let q = t.position(t.duration() * i as f64 / n.max(1) as f64);
        k.clearance(&q).err().map(|e| e.to_string())
    })
}

/// A piece placed where the carried piece passes lowest mid-transfer of the
/// direct motion: the planner goes around it, and the direct motion hits it.
/// In the committed cell transfers run at the approach height (the carried
/// box 4 cm above the pieces' tops, and the deepest dip found is 1.5 cm), so
/// the cell here approaches from 7 cm above the grasp.
#[test]
fn a_transfer_through_a_placed_piece_is_planned_around_it() {
    let mut low = cell().clone();
    low.config.approach_height = 0.07;
    let c = &low;
    let arm = &c.arms[0];
    let mut best: Option<(f64, TablePiece, tma_cell::Frame, tma_cell::Frame)> = None;
    let mut p = planner(c, "left");
    for (px, py) in [
        (-0.3, -0.2),
        (-0.3, 0.2),
        (-0.1, 0.0),
        (0.1, -0.2),
        (0.1, 0.2),
    ] {
        for yaw in [0.0, 1.2, 2.4] {
            for (lx, ly, lyaw) in [
                (-0.35, 0.4, 0.0),
                (0.0, 0.3, 0.0),
                (0.0, -0.3, 0.0),
                (-0.3, -0.45, 1.5),
                (0.3, 0.45, -1.5),
                (-0.45, 0.0, 0.7),
            ] {
                let pick = c.grasp_pose(px, py, yaw);
                let place = c.grasp_pose(lx, ly, lyaw);
                let Ok(to_pick) = p.plan_one(&arm.home, &Motion::ToPick(pick)) else {
                    continue;
                };
                let Ok(to_place) = p.plan_one(&to_pick.end(), &Motion::ToPlace(place)) else {
                    continue;
                };
                let n = 400;
                for i in 0..=n {
                    let time = to_place.duration() * i as f64 / n as f64;
                    let tcp = arm.fk_tcp(&to_place.position(time));
                    let far = |f: &tma_cell::Frame| (tcp.p.xy() - f.p.xy()).norm() > 0.1;
                    if far(&pick) && far(&place) && best.as_ref().is_none_or(|b| tcp.p.z < b.0) {
                        let piece = TablePiece {
                            id: 9,
                            frame: c.piece_frame(tcp.p.x, tcp.p.y, 0.0),
                        };
                        best = Some((tcp.p.z, piece, pick, place));
                    }
                }
            }
        }
    }
    let Some((z, piece, pick, place)) = best else {
        panic!("no direct transfer found")
    };
    eprintln!("lowest mid-transfer TCP z {z:.3} m at {:?}", piece.frame.p);
    let scene = Scene {
        pieces: vec![piece],
        carrying: true,
    };
    let mut p = planner(c, "left");
    let at_pick = p
        .plan_one(&arm.home, &Motion::ToPick(pick))
        .map(|t| t.end());
    let Ok(at_pick) = at_pick else {
        panic!("{at_pick:?}")
    };
    let direct = p.plan_one(&at_pick, &Motion::ToPlace(place));
    let Ok(direct) = direct else {
        panic!("{direct:?}")
    };
    let hit = first_contact(c, arm, &direct, &scene);
    assert!(
        hit.as_deref().is_some_and(|h| h.contains("piece 9")),
        "the direct motion passes the piece: {hit:?}"
    );
    let around = p.plan_one_in(&at_pick, &Motion::ToPlace(place), &scene);
    let Ok(around) = around else {
        panic!("{around:?}")
    };
    assert_eq!(first_contact(c, arm, &around, &scene), None);
    assert!(around.duration() > direct.duration());
    assert_eq!(around.start(), direct.start());
    assert_eq!(around.end(), direct.end());
}
