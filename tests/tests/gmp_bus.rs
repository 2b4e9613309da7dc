//! The global motion planner as a process, each test on its own udpm URL:
//! * TP + GMP + both MPs: CR-BILP iterates over `TMA_SEQUENCE` /
//!   `TMA_SEQUENCE_FEEDBACK` from the colliding R-BILP sequence to a
//!   collision-free one; a task whose every balanced sequence collides ends
//!   on the fallback, which the hybrid strategy plans collision-free (plan
//!   only); then, with no bridge running, an executed task fails naming the
//!   silent `ARM_STATUS` channel.
//! * TP + GMP + both MPs, CR-BILP with the async objective for the async
//!   strategy (plan only): the GMP reports colliding candidates with their
//!   delayed makespan, and the answer — the shortest of those — has the
//!   makespan CR-BILP finds in process with the same planners.
//! * The whole chain with the MuJoCo sim bridge: R-BILP + hybrid executed,
//!   every piece placed, no arm–arm contact in `CELL_STATE`.

use std::time::{Duration, Instant};
use tma_integration_tests::cell_tasks::{outcome, planners, task, MODELS};
use tma_integration_tests::{unique_url, Processes, Recorder};
use tma_lcmtypes::{channels, tma, Message};

/// A seed whose R-BILP sequence collides under simultaneous execution and
/// whose third candidate is collision-free (found in process with the GMP's
/// oracle on the committed cell).
const SEED: u64 = 3;
/// A seed whose every balanced sequence collides (four feasible; CR-BILP
/// tries them all and falls back to the first).
const ALL_COLLIDE_SEED: u64 = 5;

/// The task planner's final (non-candidate) sequence of task `id`.
fn final_sequence(bus: &Recorder, id: i64) -> tma::Sequence {
    bus.decoded::<tma::Sequence>(channels::SEQUENCE)
        .into_iter()
        .find(|s| s.request_id == id && s.kind != tma::Sequence::KIND_CANDIDATE)
        .expect("the final sequence")
}

/// The GMP's verdicts on task `id`'s candidates, in order.
fn feedback_of(bus: &Recorder, id: i64) -> Vec<tma::SequenceFeedback> {
    bus.decoded::<tma::SequenceFeedback>(channels::SEQUENCE_FEEDBACK)
        .into_iter()
        .filter(|f| f.request_id == id)
        .collect()
}

#[test]
fn cr_bilp_iterates_with_the_gmp_to_a_collision_free_sequence() {
    let url = unique_url();
    let bus = Recorder::start(&url);
    let mut procs = Processes::new("gmp_cr_bilp", &url);
    planners(&mut procs, &bus, &[]);

    bus.publish(
        channels::TASK_REQUEST,
        &task(
            1,
            tma::TaskRequest::ALGORITHM_CR_BILP,
            true,
            SEED,
            tma::TaskRequest::BALANCE_AUTO,
        ),
    );
    let done = outcome(&bus, &procs, 1, Duration::from_secs(45));
    assert_eq!(done.state, tma::TaskStatus::STATE_DONE, "{}", done.error);
    let candidates: Vec<tma::Sequence> = bus
        .decoded::<tma::Sequence>(channels::SEQUENCE)
        .into_iter()
        .filter(|s| s.request_id == 1 && s.kind == tma::Sequence::KIND_CANDIDATE)
        .collect();
    let feedback = feedback_of(&bus, 1);
    for f in &feedback {
        eprintln!(
            "iteration {}: free {} round {} {}/{} check {:.1} ms {}",
            f.iteration, f.collision_free, f.round, f.link_a, f.link_b, f.check_ms, f.error
        );
    }
    assert!(candidates.len() > 1, "{} candidates", candidates.len());
    assert_eq!(feedback.len(), candidates.len());
    let (last, colliding) = feedback.split_last().expect("feedback");
    for (c, f) in candidates.iter().zip(&feedback) {
        assert_eq!(c.iteration, f.iteration);
        assert!(f.error.is_empty(), "{}", f.error);
    }
    for f in colliding {
        assert!(!f.collision_free && f.round >= 0 && !f.link_a.is_empty() && !f.arm_b.is_empty());
    }
    assert!(last.collision_free && last.round == -1, "{last:?}");
    let fin = final_sequence(&bus, 1);
    assert_eq!(fin.kind, tma::Sequence::KIND_FINAL);
    let json: serde_json::Value = serde_json::from_str(&done.result_json).expect("result JSON");
    assert_eq!(json["strategy"], "hybrid");
    assert_eq!(
        json["predicted_collisions"].as_array().map(Vec::len),
        Some(0),
        "CR-BILP's sequence needs no resolution"
    );
    assert_eq!(json["executed"], false);

    // Every balanced sequence collides: CR-BILP falls back to the first,
    // and the hybrid strategy resolves its collisions.
    bus.publish(
        channels::TASK_REQUEST,
        &task(
            3,
            tma::TaskRequest::ALGORITHM_CR_BILP,
            true,
            ALL_COLLIDE_SEED,
            tma::TaskRequest::BALANCE_AUTO,
        ),
    );
    let done = outcome(&bus, &procs, 3, Duration::from_secs(45));
    assert_eq!(done.state, tma::TaskStatus::STATE_DONE, "{}", done.error);
    let fb = feedback_of(&bus, 3);
    assert!(
        fb.len() > 1 && fb.iter().all(|f| !f.collision_free && f.error.is_empty()),
        "{fb:?}"
    );
    assert_eq!(
        final_sequence(&bus, 3).kind,
        tma::Sequence::KIND_FINAL_COLLIDING
    );
    let plan = bus
        .decoded::<tma::ExecutionPlan>(channels::EXECUTION_PLAN)
        .into_iter()
        .find(|p| p.request_id == 3)
        .expect("the execution plan");
    eprintln!(
        "TMA_EXECUTION_PLAN: {} steps, {} bytes, makespan {:.2} s",
        plan.num_steps,
        plan.encode().unwrap().len(),
        plan.makespan_s
    );
    assert!(plan.steps.windows(2).all(|w| w[0].start_s <= w[1].start_s));
    let json: serde_json::Value = serde_json::from_str(&done.result_json).expect("result JSON");
    assert!(
        json["predicted_collisions"]
            .as_array()
            .is_some_and(|c| !c.is_empty()),
        "hybrid resolved the fallback's collisions"
    );

    // Executed, but no bridge: a clear error within a few seconds of the plan.
    bus.publish(
        channels::TASK_REQUEST,
        &task(
            2,
            tma::TaskRequest::ALGORITHM_R_BILP,
            false,
            SEED,
            tma::TaskRequest::BALANCE_AUTO,
        ),
    );
    let planning = bus
        .wait_for::<tma::TaskStatus>(channels::TASK_STATUS, Duration::from_secs(30), |s| {
            s.request_id == 2 && s.state == tma::TaskStatus::STATE_PLANNING
        })
        .expect("planning status");
    let _ = planning;
    let began = Instant::now();
    let failed = outcome(&bus, &procs, 2, Duration::from_secs(30));
    assert_eq!(failed.state, tma::TaskStatus::STATE_FAILED);
    assert!(
        failed.error.contains("no ARM_STATUS_LEFT for 2.0 s")
            || failed.error.contains("no ARM_STATUS_RIGHT for 2.0 s"),
        "{}",
        failed.error
    );
    assert!(began.elapsed() < Duration::from_secs(15));
    assert!(procs.is_running("gmp"), "{}", procs.stderr_of("gmp"));
}

/// A seed (balance off) whose async-objective candidates all collide in
/// rounds and whose best answer is a delayed one (found in process).
const DELAYED_SEED: u64 = 11;

#[test]
fn async_cr_bilp_over_the_bus_agrees_with_in_process() {
    use std::sync::Arc;
    use tma_cli::pipeline::{run, PipelineOptions};
    let url = unique_url();
    let bus = Recorder::start(&url);
    let mut procs = Processes::new("gmp_async_cr_bilp", &url);
    planners(&mut procs, &bus, &[]);
    let mut request = task(
        4,
        tma::TaskRequest::ALGORITHM_CR_BILP,
        true,
        DELAYED_SEED,
        tma::TaskRequest::BALANCE_OFF,
    );
    request.strategy = tma::TaskRequest::STRATEGY_ASYNC;
    request.objective = tma::TaskRequest::OBJECTIVE_ASYNC;
    bus.publish(channels::TASK_REQUEST, &request);
    let done = outcome(&bus, &procs, 4, Duration::from_secs(60));
    assert_eq!(done.state, tma::TaskStatus::STATE_DONE, "{}", done.error);
    let feedback = feedback_of(&bus, 4);
    assert!(
        feedback.iter().any(|f| f.delayed_makespan_s > 0.0),
        "{feedback:?}"
    );
    assert_eq!(
        final_sequence(&bus, 4).kind,
        tma::Sequence::KIND_FINAL_COLLIDING
    );
    let json: serde_json::Value = serde_json::from_str(&done.result_json).expect("result JSON");
    let bus_s = json["planned_makespan_s"]
        .as_f64()
        .expect("planned makespan");
    let shortest = feedback
        .iter()
        .map(|f| f.delayed_makespan_s)
        .filter(|m| *m > 0.0)
        .fold(f64::INFINITY, f64::min);
    assert!((bus_s - shortest).abs() < 1e-6, "{bus_s} vs {shortest}");

    let cell = Arc::new(tma_cell::Cell::load(MODELS).expect("cell"));
    let scenario = tma_cell::scenario::Scenario::random(&cell, 4, DELAYED_SEED).expect("scenario");
    let options = PipelineOptions {
        algorithm: tma_task_planner::Algorithm::CrBilp,
        objective: tma_task_planner::Objective::Async,
        balance: tma_task_planner::BalanceRule::Off,
        strategy: Some(tma_global_motion_planner::Strategy::Async),
        ..PipelineOptions::default()
    };
    let report = run(cell, &scenario, &options).expect("in process");
    let in_process = report.execution.expect("planned").makespan_s;
    assert!(
        (bus_s - in_process).abs() < 1e-6,
        "bus {bus_s} s vs in process {in_process} s"
    );
}

#[test]
fn the_whole_chain_executes_a_hybrid_plan_in_mujoco() {
    let url = unique_url();
    let bus = Recorder::start(&url);
    let mut procs = Processes::new("gmp_sim", &url);
    let seed = SEED.to_string();
    procs.spawn(
        "sim",
        "tma-sim-bridge",
        &["--speed", "max", "--seed", &seed, "--models", MODELS],
    );
    planners(&mut procs, &bus, &[]);
    assert!(
        bus.wait_heartbeat("tma-sim-bridge", Some("ready"), Duration::from_secs(30)),
        "{}",
        procs.stderr_of("sim")
    );

    bus.publish(
        channels::TASK_REQUEST,
        &task(
            7,
            tma::TaskRequest::ALGORITHM_R_BILP,
            false,
            SEED,
            tma::TaskRequest::BALANCE_AUTO,
        ),
    );
    let done = outcome(&bus, &procs, 7, Duration::from_secs(55));
    let json: serde_json::Value = serde_json::from_str(&done.result_json).unwrap_or_default();
    eprintln!(
        "planned {} s, executed {} s, planning {} ms, tracking ≤ {} rad, {} predicted collisions",
        json["planned_makespan_s"],
        json["executed_s"],
        json["planning_ms"],
        json["max_tracking_error_rad"],
        json["predicted_collisions"].as_array().map_or(0, Vec::len)
    );
    assert_eq!(
        done.state,
        tma::TaskStatus::STATE_DONE,
        "{}\n{}",
        done.error,
        procs.stderr_of("gmp")
    );
    assert_eq!((done.pieces_placed, done.pieces_total), (4, 4));
    let planned = json["planned_makespan_s"]
        .as_f64()
        .expect("planned makespan");
    assert!(
        (done.executed_s - planned).abs() < 0.1,
        "{} vs {planned}",
        done.executed_s
    );
    let executing = bus
        .decoded::<tma::TaskStatus>(channels::TASK_STATUS)
        .into_iter()
        .filter(|s| s.request_id == 7 && s.state == tma::TaskStatus::STATE_EXECUTING)
        .count();
    assert!(executing > 0, "progress while executing");
    let cells = bus.decoded::<tma::CellState>(channels::CELL_STATE);
    assert!(!cells.is_empty());
    let arm_arm: Vec<&tma::Contact> = cells
        .iter()
        .flat_map(|c| &c.contacts)
        .filter(|c| c.kind == tma::Contact::KIND_ARM_ARM)
        .collect();
    assert!(
        arm_arm.is_empty(),
        "arm-arm contacts: {:?}",
        arm_arm.first()
    );
    for arm in ["left", "right"] {
        let t = bus
            .decoded::<tma::JointTrajectory>(&channels::arm_trajectory(arm))
            .into_iter()
            .next()
            .expect("a trajectory per arm");
        eprintln!(
            "ARM_TRAJECTORY_{arm}: {} points, {} bytes",
            t.num_points,
            t.encode().unwrap().len()
        );
    }
}
