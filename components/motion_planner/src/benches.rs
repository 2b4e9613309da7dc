//! Benchmarks of the motion planner, run by `tma bench`.
//!
//! * `estimates_4_pieces`: a full estimate request of one arm — home, four
//!   picks spread over the pick area and the four place slots (9 nodes, all
//!   81 arcs) — from an empty cache, as when a new task arrives.
//! * `pick_place_plan`: the plan of one pick and place (home → pick → place →
//!   home, three segments), from an empty cache.

use crate::config::PlannerConfig;
use crate::planner::{Motion, MotionPlanner, NodeKind, NodeSpec};
use std::path::Path;
use std::sync::Arc;
use tma_bench::Bench;
use tma_cell::Cell;

/// The nodes of a typical 4-piece task for the left arm's benchmark.
pub fn four_piece_nodes(cell: &Cell) -> Vec<NodeSpec> {
    let mut nodes = vec![NodeSpec {
        kind: NodeKind::Home,
        pose: tma_cell::Frame::IDENTITY,
    }];
    for (x, y, yaw) in [
        (-0.1, 0.1, 0.3),
        (0.0, -0.05, -0.8),
        (0.1, 0.15, 1.2),
        (0.05, -0.15, 2.0),
    ] {
        nodes.push(NodeSpec {
            kind: NodeKind::Pick,
            pose: cell.grasp_pose(x, y, yaw),
        });
    }
    for s in &cell.config.slots {
        nodes.push(NodeSpec {
            kind: NodeKind::Place,
            pose: cell.grasp_pose(s.x, s.y, s.yaw),
        });
    }
    nodes
}

/// The planner's benchmarks (empty when the committed cell does not load).
pub fn benches() -> Vec<Bench> {
    let models = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../models");
    let Ok(cell) = Cell::load(&models) else {
        return Vec::new();
    };
    let cell = Arc::new(cell);
    let Ok(planner) = MotionPlanner::new(cell.clone(), "left", PlannerConfig::from_cell(&cell))
    else {
        return Vec::new();
    };
    let nodes = four_piece_nodes(&cell);
    let mut p1 = planner.clone();
    let estimates = Bench::new(
        "estimates_4_pieces",
        "one arm's 9×9 estimate (home, 4 picks, 4 places), cold cache",
        move || {
            p1.clear_cache();
            std::hint::black_box(p1.estimate(&nodes));
        },
    );
    let mut p2 = planner;
    let home = p2.arm().home;
    let Some(slot) = cell.config.slots.first() else {
        return vec![estimates];
    };
    let motions = [
        Motion::ToPick(cell.grasp_pose(0.0, -0.05, -0.8)),
        Motion::ToPlace(cell.grasp_pose(slot.x, slot.y, slot.yaw)),
        Motion::ToHome,
    ];
    let plan = Bench::new(
        "pick_place_plan",
        "home → pick → place → home for one arm, cold cache",
        move || {
            p2.clear_cache();
            let _ = std::hint::black_box(p2.plan(&home, &motions));
        },
    );
    vec![estimates, plan]
}
