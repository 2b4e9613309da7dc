//! The dispatch schedule against a bridge clock. (The real motion planners'
//! plans as messages — sizes, gripper commands inside the dwells — are
//! tested where those planners run in process: `tma-cli`'s pipeline.)

use super::*;
use crate::planner::simple::SimplePlanner;
use crate::scenario::random_sequence;
use crate::strategy::plan_sequence::{plan_sequence, StrategyOptions};
use crate::strategy::Strategy;

fn cell() -> Cell {
    Cell::load(concat!(env!("CARGO_MANIFEST_DIR"), "/../../models")).expect("the committed cell")
}

#[test]
fn gripper_commands_come_due_once_in_order_on_the_bridge_clock() {
    let c = cell();
    let task = random_sequence(&c, 4, 7).expect("a random task");
    let plan = plan_sequence(
        &c,
        &SimplePlanner::new(&c),
        &task,
        Strategy::Hybrid,
        &StrategyOptions::default(),
    )
    .unwrap()
    .plan;
    let dwells = Dwells {
        grasp_s: 0.5,
        release_s: 0.3,
    };
    let mut d = Dispatch::new(&plan, 100.0, dwells, 1000);
    let traj = d.trajectories();
    assert_eq!(traj.len(), 2);
    for (ch, m) in &traj {
        assert_eq!(ch, &format!("ARM_TRAJECTORY_{}", m.arm.to_uppercase()));
        assert_eq!(m.start_utime, 100_000_000);
        let arm = plan
            .arms
            .iter()
            .find(|a| a.arm == m.arm)
            .expect("a plan arm");
        assert!((m.time_s[m.time_s.len() - 1] - arm.end_s()).abs() < 1e-6);
    }
    assert_eq!(d.gripper.len(), 2 * task.pieces());
    for a in &plan.arms {
        for e in &a.gripper {
            let lead = if e.action == GripperAction::Close {
                0.25
            } else {
                0.15
            };
            assert!(d.gripper.iter().any(|g| g.arm == a.arm
                && g.piece == e.piece
                && g.action == e.action
                && (g.at_s - (e.time_s - lead)).abs() < 1e-12));
        }
    }
    // A 5 ms status clock from before the start to past the end.
    let mut seen = Vec::new();
    let mut t = 99.0;
    while t < 101.0 + plan.makespan_s() {
        for (ch, cmd) in d.due(t) {
            let g = d
                .gripper
                .iter()
                .find(|g| g.command_id == cmd.command_id)
                .expect("a planned command");
            assert!(
                100.0 + g.at_s <= t && t < 100.0 + g.at_s + 0.005 + 1e-9,
                "{} sent at {t}",
                g.at_s
            );
            assert_eq!(ch, format!("GRIPPER_COMMAND_{}", g.arm.to_uppercase()));
            let close = cmd.action == tma::GripperCommand::ACTION_CLOSE;
            assert_eq!(close, g.action == GripperAction::Close);
            seen.push(cmd.command_id);
        }
        t += 0.005;
    }
    assert!(d.all_sent());
    let ids: Vec<i64> = d.gripper.iter().map(|g| g.command_id).collect();
    assert_eq!(seen, ids, "each once, in time order");
    assert!(ids
        .iter()
        .all(|i| traj.iter().all(|(_, m)| m.trajectory_id != *i)));
}
