use super::{execute, ExperimentOptions};
use crate::experiment::configuration::{csv_rows, execution, ConfigResult, VariantRun, CSV_HEADER};
use crate::experiment::mujoco::{Physics, MARGIN_S};
use crate::pipeline::{strategy_options, Task};
use std::collections::HashMap;
use std::path::PathBuf;
use std::sync::Arc;
use tma_cell::scenario::Scenario;
use tma_cell::trajectory::JointTrajectory;
use tma_cell::Cell;
use tma_global_motion_planner::{Planned, SafePointSearch, Strategy};
use tma_sim_bridge::bridge::PhysicsOptions;
use tma_task_planner::{Algorithm, Objective};

/// The seed of the tests' configuration.
const SEED: u64 = 3;

fn models() -> PathBuf {
    PathBuf::from(concat!(env!("CARGO_MANIFEST_DIR"), "/../../models"))
}

/// One CSV line split into fields (quoted fields may hold commas and `""`).
fn fields(line: &str) -> Vec<String> {
    let (mut out, mut cur, mut quoted) = (Vec::new(), String::new(), false);
    let mut chars = line.chars().peekable();
    while let Some(c) = chars.next() {
        match (c, quoted) {
            ('"', true) if chars.peek() == Some(&'"') => {
                chars.next();
                cur.push('"');
            }
            ('"', _) => quoted = !quoted,
            (',', false) => out.push(std::mem::take(&mut cur)),
            (c, _) => cur.push(c),
        }
    }
    out.push(cur);
    out
}

/// The CSV as maps from column name to value.
fn table(csv: &str) -> Vec<HashMap<String, String>> {
    let mut lines = csv.lines();
    let header = fields(lines.next().unwrap_or_default());
    lines
        .map(|l| header.iter().cloned().zip(fields(l)).collect())
        .collect()
}

#[test]
fn a_collision_avoiding_plan_runs_in_mujoco_with_every_piece_placed() {
    let out = std::env::temp_dir().join(format!("tma-experiment-mujoco-{}", std::process::id()));
    let summary = execute(&ExperimentOptions {
        models: models(),
        configs: 1,
        seed: SEED,
        pieces: tma_cell::scenario::DEFAULT_PIECES,
        safe_point: SafePointSearch::Binary,
        balance: tma_task_planner::BalanceRule::Auto,
        strategies: vec![Strategy::Hybrid],
        out: out.clone(),
        progress: false,
        mujoco: true,
    });
    let summary = summary.unwrap_or_else(|e| panic!("experiment: {e:#}"));
    assert!(!summary.mujoco_wall_s.is_empty(), "no plan was simulated");
    let csv = std::fs::read_to_string(out.join("results.csv")).unwrap_or_default();
    let rows = table(&csv);
    let of = |r: &HashMap<String, String>, k: &str| r.get(k).cloned().unwrap_or_default();
    let mut checked = 0;
    for r in rows
        .iter()
        .filter(|r| of(r, "strategy") == "hybrid" && of(r, "error").is_empty())
    {
        let what = format!("{} + hybrid, seed {SEED}: {r:?}", of(r, "algorithm"));
        assert_eq!(of(r, "execution_error"), "", "{what}");
        assert_eq!(of(r, "arm_arm_contacts"), "0", "{what}");
        assert_eq!(of(r, "unplanned_piece_contacts"), "0", "{what}");
        assert_eq!(of(r, "pieces_total"), "4", "{what}");
        assert_eq!(of(r, "pieces_placed"), "4", "{what}");
        let executed: f64 = of(r, "executed_s").parse().unwrap_or(f64::NAN);
        let planned: f64 = of(r, "executed_makespan_s").parse().unwrap_or(f64::NAN);
        assert!(planned > 10.0, "{what}");
        // The arms follow the plan on the bridge clock: done within a few status periods.
        assert!(
            (executed - planned).abs() < 0.02 * planned,
            "executed {executed} s, planned {planned} s: {what}"
        );
        checked += 1;
    }
    assert!(checked >= 6, "{checked} hybrid rows checked\n{csv}");
    let tables = std::fs::read_to_string(out.join("tables.md")).unwrap_or_default();
    let section = tables
        .split("## Executed in MuJoCo")
        .nth(1)
        .unwrap_or_default();
    assert!(
        section.contains("| r-bilp | hybrid | 1 | 1 |")
            && section.contains("0 (0.0 %) | 1 (100.0 %) | 0 |"),
        "{tables}"
    );
    let _ = std::fs::remove_dir_all(&out);
}

/// R-BILP's sequential plan of the test configuration, and its scenario.
fn sequential_plan() -> (Planned, tma_cell::scenario::Scenario) {
    let cell = Arc::new(Cell::load(models()).unwrap_or_else(|e| panic!("cell: {e}")));
    let scenario = Scenario::random(&cell, tma_cell::scenario::DEFAULT_PIECES, SEED)
        .unwrap_or_else(|e| panic!("scenario: {e}"));
    let task = Task::new(cell, &scenario).unwrap_or_else(|e| panic!("task: {e:#}"));
    let session = task.session();
    let plan = session
        .plan(Algorithm::RBilp, Objective::Total, SEED, false)
        .unwrap_or_else(|e| panic!("plan: {e:#}"));
    let planned = session
        .execute(
            &plan,
            Strategy::Sequential,
            &strategy_options(SafePointSearch::Binary),
        )
        .unwrap_or_else(|e| panic!("sequential: {e:#}"));
    (planned, scenario)
}

#[test]
fn a_plan_the_bridge_refuses_is_a_row_naming_the_refusal() {
    let (mut planned, scenario) = sequential_plan();
    // The first arm's fastest motion sped up until its peak joint speed is
    // 5 rad/s, twice the fastest limit of the iiwa 14 (2.36 rad/s).
    let arm = planned.plan.arms[0].arm.clone();
    let peak = |s: &tma_global_motion_planner::PlanSegment| {
        s.trajectory
            .samples()
            .iter()
            .flat_map(|p| p.qd)
            .fold(0.0, |m: f64, v| m.max(v.abs()))
    };
    let seg = planned.plan.arms[0]
        .segments
        .iter_mut()
        .max_by(|a, b| peak(a).total_cmp(&peak(b)))
        .unwrap_or_else(|| panic!("the {arm} arm has no segment"));
    let k = 5.0 / peak(seg);
    assert!(k.is_finite() && k > 1.0, "peak {} rad/s", peak(seg));
    let s = seg.trajectory.samples();
    let times: Vec<f64> = s.iter().map(|s| s.t / k).collect();
    let q: Vec<_> = s.iter().map(|s| s.q).collect();
    let qd: Vec<_> = s.iter().map(|s| s.qd.map(|v| k * v)).collect();
    seg.trajectory =
        JointTrajectory::from_arrays(&times, &q, &qd).unwrap_or_else(|e| panic!("trajectory: {e}"));
    let physics = Physics {
        models: &models(),
        scenario: &scenario,
    };
    let e = execution(Strategy::Sequential, Ok(planned), Some(physics));
    let m = e
        .mujoco
        .clone()
        .unwrap_or_else(|| panic!("not simulated: {e:?}"));
    let why = m.error.clone().unwrap_or_default();
    assert!(
        why.contains(&format!("refused the trajectory of arm {arm}"))
            && why.contains("breaks the velocity limit"),
        "{why}"
    );
    assert!(m.executed_s.is_nan() && m.pieces_placed == 0, "{m:?}");
    let result = ConfigResult {
        config: 0,
        seed: SEED,
        estimate_ms: 1.0,
        feasible: 24.0,
        feasible_by_definition: Vec::new(),
        random_mean_s: 1.0,
        async_bound_s: f64::NAN,
        runs: vec![VariantRun {
            variant: 1,
            valid: true,
            estimated_total_s: 1.0,
            makespan_s: 1.0,
            rounds: 2,
            iterations: 1,
            collision_free: Some(false),
            conflict_cuts: 0,
            exhausted: false,
            sequence_ms: 1.0,
            collision_check_ms: 1.0,
            executions: vec![e],
            error: None,
        }],
        mujoco_wall_s: vec![m.wall_s],
        safe_points: Vec::new(),
        error: None,
    };
    let csv = format!(
        "{CSV_HEADER}\n{}",
        csv_rows(&result, tma_task_planner::BalanceRule::Off).join("\n")
    );
    let rows = table(&csv);
    assert_eq!(rows.len(), 1, "{csv}");
    assert_eq!(rows[0].get("execution_error"), Some(&why), "{csv}");
    assert_eq!(
        rows[0].get("executed_s").map(String::as_str),
        Some(""),
        "{csv}"
    );
    assert_eq!(
        rows[0].get("pieces_total").map(String::as_str),
        Some("4"),
        "{csv}"
    );
}

#[test]
fn a_plan_that_outlasts_its_makespan_is_stopped_at_the_cap() {
    let (mut planned, scenario) = sequential_plan();
    // The last segments claim to start 2 × MARGIN_S earlier than they do: the
    // trajectories run their real length, the cap follows the claimed makespan.
    for arm in &mut planned.plan.arms {
        if let Some(last) = arm.segments.last_mut() {
            last.start_s -= 2.0 * MARGIN_S;
        }
    }
    let claimed = planned.plan.makespan_s();
    let m = Physics {
        models: &models(),
        scenario: &scenario,
    }
    .execute(&planned.plan);
    let why = m.error.clone().unwrap_or_default();
    assert!(
        why.starts_with("not finished after") && why.contains(&format!("{claimed:.1} s")),
        "{why}"
    );
    assert!(m.executed_s.is_nan(), "{m:?}");
}

/// The sequential plan of the test configuration in MuJoCo: every piece
/// placed, no arm–arm and no unplanned piece contact (the grasps' gripper
/// contacts are planned). A piece moved into an arm's path would count.
#[test]
fn a_sequential_plan_has_no_unplanned_contact_with_a_piece() {
    let (planned, scenario) = sequential_plan();
    let m = Physics {
        models: &models(),
        scenario: &scenario,
    }
    .execute(&planned.plan);
    assert_eq!(m.error, None, "{m:?}");
    assert_eq!(m.pieces_placed, m.pieces_total, "{m:?}");
    assert_eq!(m.arm_arm_contacts, 0, "{m:?}");
    assert_eq!(m.unplanned_piece_contacts, 0, "{m:?}");
}

/// Issue #15's faster physics (5 ms steps with the servo damping implicit,
/// collision culling) judges a plan as the physics of before did
/// ([`PhysicsOptions::reference`]: 2 ms, explicit damping, MuJoCo's full
/// collision pass): the same contacts and placements, the arms done within
/// two status periods of each other (the wall times are printed).
#[test]
fn the_fast_physics_judges_a_plan_as_the_physics_of_before() {
    let (planned, scenario) = sequential_plan();
    let physics = Physics {
        models: &models(),
        scenario: &scenario,
    };
    let before = physics.execute_with(&planned.plan, &PhysicsOptions::reference());
    let now = physics.execute(&planned.plan);
    println!(
        "before: {:.3} s executed, {:.1}× real time; now: {:.3} s, {:.1}× real time",
        before.executed_s,
        before.simulated_s / before.wall_s,
        now.executed_s,
        now.simulated_s / now.wall_s
    );
    assert_eq!(before.error, None, "{before:?}");
    assert_eq!(now.error, None, "{now:?}");
    assert_eq!(now.arm_arm_contacts, before.arm_arm_contacts);
    assert_eq!(
        now.unplanned_piece_contacts,
        before.unplanned_piece_contacts
    );
    assert_eq!(now.pieces_placed, before.pieces_placed);
    assert_eq!(now.pieces_placed, now.pieces_total);
    assert!(
        (now.executed_s - before.executed_s).abs() <= 0.01,
        "executed {} s, before {} s",
        now.executed_s,
        before.executed_s
    );
}
