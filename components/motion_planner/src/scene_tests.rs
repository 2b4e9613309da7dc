//! Motions among pieces lying on the table: planned around them, checked
//! with the carried piece, and what the same motion would hit without them.

use crate::clearance::{Checker, Scene};
use crate::planner::{Motion, MotionPlanner};
use crate::test_cell::cell;
use crate::PlannerConfig;
use std::sync::Arc;
use tma_cell::trajectory::JointTrajectory;
use tma_cell::{Arm, Cell, Frame, TablePiece};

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

/// The scene contract: pieces the motion planned without pieces clears
/// leave it exactly as it is (whatever the caches hold), and a piece in its
/// way makes the planner go around it. Around the post the transfer is an
/// RRT path, which a search among these pieces changes (the planner did so
/// before it tried the path without them first).
#[test]
fn pieces_out_of_the_way_change_nothing_and_one_in_the_way_makes_a_detour() {
    let c = crate::test_cell::cell_with_post();
    let arm = &c.arms[0];
    let (a, b) = crate::test_cell::SWEEP;
    let to_b = Motion::ToJoints(b);
    let bare = Scene::default();
    let free = planner(c, "left").plan_one_in(&a, &to_b, &bare);
    let Ok(free) = free else { panic!("{free:?}") };
    // Pieces all around the arm (floating: a piece is any box), those the
    // path clears.
    let base = arm.base.p;
    let near: Vec<TablePiece> = (0..400)
        .map(|i| {
            let f = |k: u32| ((i * 7919 + k * 104_729) % 1000) as f64 / 1000.0;
            TablePiece {
                id: i as i32,
                frame: Frame::from_xyz_rpy(
                    [
                        base.x + 1.6 * f(1) - 0.8,
                        base.y + 1.6 * f(2) - 0.8,
                        base.z + 1.2 * f(3),
                    ],
                    [0.0, 0.0, 3.0 * f(4)],
                ),
            }
        })
        .filter(|p| {
            let one = Scene {
                pieces: vec![*p],
                carrying: false,
            };
            first_contact(c, arm, &free, &one).is_none()
        })
        .take(40)
        .collect();
    assert_eq!(near.len(), 40);
    let clear = Scene {
        pieces: near,
        carrying: false,
    };
    assert_eq!(first_contact(c, arm, &free, &clear), None);
    // One planner sees the pieces first, the other has planned without them.
    let mut fresh = planner(c, "left");
    let mut warm = planner(c, "left");
    assert_eq!(warm.plan_one_in(&a, &to_b, &bare).ok(), Some(free.clone()));
    for p in [&mut fresh, &mut warm] {
        let among = p.plan_one_in(&a, &to_b, &clear);
        assert!(
            among.as_ref().ok() == Some(&free),
            "clear pieces changed the motion: {:?}",
            among.map(|t| t.duration())
        );
    }
    // A piece where the path's TCP is halfway.
    let mid = arm.fk_tcp(&free.position(0.5 * free.duration()));
    let blocking = Scene {
        pieces: vec![TablePiece { id: 99, frame: mid }],
        carrying: false,
    };
    assert!(first_contact(c, arm, &free, &blocking).is_some_and(|h| h.contains("piece 99")));
    let around = planner(c, "left").plan_one_in(&a, &to_b, &blocking);
    let Ok(around) = around else {
        panic!("{around:?}")
    };
    assert_ne!(around, free);
    assert_eq!(first_contact(c, arm, &around, &blocking), None);
    assert_eq!((around.start(), around.end()), (a, b));
}
