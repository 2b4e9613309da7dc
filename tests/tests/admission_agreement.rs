//! Both bridges judge a trajectory alike: with their default flags, the same
//! measured position and the same bridge clock, the hardware bridge's
//! `ArmController::accept` and the sim bridge's `SimBridge::on_trajectory`
//! (MuJoCo, in process) admit or refuse the same random and planned
//! trajectories, for the same reason. Both call `tma_wire::Admission`; this
//! holds their wrappers (arm name, measured joints, clock, holds) to it.

use proptest::prelude::*;
use proptest::test_runner::{Config, TestRunner};
use std::path::Path;
use std::sync::Arc;
use tma_cell::scenario::Scenario;
use tma_cell::Cell;
use tma_cli::pipeline::{strategy_options, Task};
use tma_global_motion_planner::execution::dispatch::{Dispatch, Dwells};
use tma_global_motion_planner::{SafePointSearch, Strategy as GmpStrategy};
use tma_hw_bridge::arm::{ArmConfig, ArmController};
use tma_integration_tests::cell_tasks::MODELS;
use tma_lcmtypes::tma::{ArmStatus, JointTrajectory};
use tma_lcmtypes::{channels, Message};
use tma_sim_bridge::bridge::{self, BridgeOptions, SimBridge};
use tma_task_planner::{Algorithm, Objective};

/// The bridge clock when the trajectory arrives, s (stepped to, whatever
/// the model's physics step).
const ARRIVAL_S: f64 = 0.5;

/// The sim bridge's verdict: `Ok` or the refusal text of its `ARM_STATUS`.
fn sim_verdict(msg: &JointTrajectory) -> (Result<(), String>, Vec<f64>, i64) {
    let sc = Scenario::random(&Cell::load(MODELS).unwrap(), 4, 0).unwrap();
    let (cell, sim, pieces) = bridge::build(Path::new(MODELS), &sc).unwrap();
    let admission = bridge::setup::admission(&cell, tma_wire::AdmissionConfig::default()).unwrap();
    let mut b = SimBridge::new(
        sim,
        pieces,
        BridgeOptions {
            admission,
            ..BridgeOptions::default()
        },
    );
    while b.time() < ARRIVAL_S - 1e-9 {
        b.step(0, &mut |_, _| {}).unwrap();
    }
    let mut measured = vec![0.0; 7];
    b.sim().arm_joints_into(0, &mut measured).unwrap();
    let now_us = (b.time() * 1e6).round() as i64;
    b.on_trajectory(0, msg);
    let ch = channels::arm_status("left");
    let mut status = None;
    while status.is_none() {
        b.step(0, &mut |c, bytes| {
            if c == ch {
                status = ArmStatus::decode(bytes).ok();
            }
        })
        .unwrap();
    }
    let s = status.unwrap();
    let verdict = if s.state == ArmStatus::STATE_REFUSED {
        Err(s.message)
    } else {
        Ok(())
    };
    (verdict, measured, now_us)
}

/// The hardware bridge's verdict for the same arm, measured position and clock.
fn hw_verdict(msg: &JointTrajectory, measured: &[f64], now_us: i64) -> Result<(), String> {
    let mut a = ArmController::new(ArmConfig::iiwa14("left"));
    a.init(measured, now_us);
    a.accept(msg, now_us, None)
        .map_err(|_| a.message().to_string())
}

fn agree(msg: &JointTrajectory) -> Result<bool, TestCaseError> {
    let (sim, measured, now_us) = sim_verdict(msg);
    let hw = hw_verdict(msg, &measured, now_us);
    prop_assert_eq!(&sim, &hw, "trajectory {:?}", msg);
    Ok(sim.is_ok())
}

fn home() -> [f64; 7] {
    Cell::load(MODELS).unwrap().arms[0].home
}

/// Random trajectories around the left arm's home: a start near it or up to
/// 0.03 rad away (the tolerance is 0.02), steps, speeds, accelerations and
/// start times that pass or fail by a little, now and then a wrong arm or a NaN.
fn trajectory() -> impl Strategy<Value = JointTrajectory> {
    (
        prop_oneof![
            3 => proptest::array::uniform7(-0.012..0.012f64),
            1 => proptest::array::uniform7(-0.03..0.03f64),
        ],
        proptest::collection::vec(
            (
                proptest::array::uniform7(-0.2..0.2f64),
                proptest::array::uniform7(-0.25..0.25f64),
                0.5..2.5f64,
            ),
            1..4,
        ),
        prop_oneof![Just(0i64), -700_000..11_000_000i64],
        0..20u8,
    )
        .prop_map(|(off, steps, start, flaw)| {
            let h = home();
            let mut time_s = vec![0.0];
            let mut position = vec![(0..7).map(|j| h[j] + off[j]).collect::<Vec<_>>()];
            let mut velocity = vec![vec![0.0; 7]];
            for (d, v, g) in steps {
                let last = position.last().unwrap().clone();
                position.push((0..7).map(|j| last[j] + d[j]).collect());
                velocity.push(v.to_vec());
                time_s.push(time_s.last().unwrap() + g);
            }
            let n = time_s.len();
            let mut m = JointTrajectory {
                utime: 0,
                trajectory_id: 5,
                arm: "left".into(),
                start_utime: if start == 0 { 0 } else { 500_000 + start },
                num_points: n as i32,
                num_joints: 7,
                time_s,
                position,
                velocity,
                ..Default::default()
            };
            match flaw {
                0 => m.arm = String::new(),
                1 => m.arm = "right".into(),
                2 => m.position[n - 1][3] = f64::NAN,
                _ => {}
            }
            m
        })
}

#[test]
fn both_bridges_give_random_trajectories_the_same_verdict() {
    let mut runner = TestRunner::new(Config {
        cases: 64,
        ..Config::default()
    });
    let (ok, refused) = (std::cell::Cell::new(0), std::cell::Cell::new(0));
    runner
        .run(&trajectory(), |m| {
            if agree(&m)? {
                ok.set(ok.get() + 1);
            } else {
                refused.set(refused.get() + 1);
            }
            Ok(())
        })
        .unwrap();
    eprintln!(
        "{} admitted, {} refused, the same by both bridges",
        ok.get(),
        refused.get()
    );
    // The property says something only if both verdicts happen.
    assert!(
        ok.get() >= 5 && refused.get() >= 10,
        "{} admitted, {} refused",
        ok.get(),
        refused.get()
    );
}

#[test]
fn both_bridges_admit_the_gmps_planned_trajectories() {
    let cell = Arc::new(Cell::load(MODELS).unwrap());
    let sc = Scenario::random(&cell, 4, 0).unwrap();
    let task = Task::new(cell.clone(), &sc).unwrap();
    let session = task.session();
    let plan = session
        .plan(Algorithm::CrBilp, Objective::Total, 0, true)
        .unwrap();
    for strategy in [GmpStrategy::Hybrid, GmpStrategy::Coordinated] {
        let planned = session
            .execute(&plan, strategy, &strategy_options(SafePointSearch::Binary))
            .unwrap();
        // The trajectory arrives at ARRIVAL_S: start 0.5 s later.
        let d = Dispatch::new(&planned.plan, ARRIVAL_S + 0.5, Dwells::from_cell(&cell), 1);
        let (_, msg) = d
            .trajectories()
            .into_iter()
            .find(|(_, m)| m.arm == "left")
            .expect("the left arm's trajectory");
        assert!(agree(&msg).unwrap(), "{strategy:?}: refused");
    }
}
