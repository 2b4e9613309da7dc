//! What the GMP process tests share: a seeded 4-piece task request, the
//! planner processes (both MPs, TP, GMP) on a test's URL, and waiting for a
//! task's outcome.

use crate::{Processes, Recorder};
use std::time::Duration;
use tma_cell::scenario::Scenario;
use tma_cell::Cell;
use tma_cli::run::task::pieces;
use tma_lcmtypes::{channels, tma};

/// The committed models folder.
pub const MODELS: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/../models");

/// A 4-piece task of the seeded scenario, the pieces numbered 1.. in scenario
/// order (as `tma-sim-bridge --seed` numbers them), hybrid strategy.
pub fn task(
    request_id: i64,
    algorithm: i8,
    plan_only: bool,
    seed: u64,
    balance: i8,
) -> tma::TaskRequest {
    let cell = Cell::load(MODELS).expect("the committed cell loads");
    let sc = Scenario::random(&cell, 4, seed).expect("seeded scenario");
    let pieces = pieces(&cell, &sc);
    tma::TaskRequest {
        request_id,
        algorithm,
        strategy: tma::TaskRequest::STRATEGY_HYBRID,
        plan_only,
        balance,
        max_iterations: 60,
        num_pieces: pieces.len() as i32,
        pieces,
        ..Default::default()
    }
}

/// Sends task `id` of the seeded scenario `seed` (R-BILP, hybrid, executed,
/// balance AUTO) on `TMA_TASK_REQUEST`.
pub fn send_task(bus: &Recorder, id: i64, seed: u64) {
    bus.publish(
        channels::TASK_REQUEST,
        &task(
            id,
            tma::TaskRequest::ALGORITHM_R_BILP,
            false,
            seed,
            tma::TaskRequest::BALANCE_AUTO,
        ),
    );
}

/// The planners (both MPs, TP, GMP with `--bridge-timeout-s 2` and
/// `gmp_args`) on `procs`' URL, ready.
pub fn planners(procs: &mut Processes, bus: &Recorder, gmp_args: &[&str]) {
    for arm in ["left", "right"] {
        procs.spawn(
            &format!("mp_{arm}"),
            "tma-motion-planner",
            &["--arm", arm, "--models", MODELS],
        );
    }
    procs.spawn("tp", "tma-task-planner", &["--feedback-timeout-s", "30"]);
    let mut args = vec!["--models", MODELS, "--bridge-timeout-s", "2"];
    args.extend_from_slice(gmp_args);
    procs.spawn("gmp", "tma-global-motion-planner", &args);
    for (name, label) in [
        ("tma-task-planner", "tp"),
        ("tma-global-motion-planner", "gmp"),
    ] {
        assert!(
            bus.wait_heartbeat(name, Some("ready"), Duration::from_secs(30)),
            "{name} not ready: {}",
            procs.stderr_of(label)
        );
    }
}

/// The GMP's final status of `id` (DONE or FAILED); panics with the TP's and
/// GMP's logs when none comes within `timeout`.
pub fn outcome(bus: &Recorder, procs: &Processes, id: i64, timeout: Duration) -> tma::TaskStatus {
    bus.wait_for::<tma::TaskStatus>(channels::TASK_STATUS, timeout, |s| {
        s.request_id == id
            && (s.state == tma::TaskStatus::STATE_DONE || s.state == tma::TaskStatus::STATE_FAILED)
    })
    .unwrap_or_else(|| {
        panic!(
            "no outcome for task {id}: {:?}\nTP: {}\nGMP: {}",
            bus.decoded::<tma::TaskStatus>(channels::TASK_STATUS),
            procs.stderr_of("tp"),
            procs.stderr_of("gmp")
        )
    })
}
