//! A task is never sent to, nor executed on, a bridge that does not take
//! trajectories — the real cell's first day, where `tma run --bridge hw`
//! sent the task during the hardware bridge's start-up hold and, with no
//! driver at all, planned and then waited until its timeout:
//! * `tma run --bridge hw` from `launch/cell.toml` with no driver: it ends
//!   `not_ready` within its `--ready-timeout-s`, naming `hw-bridge` and the
//!   reason its heartbeat gives, and exits 1;
//! * a task sent straight to the GMP (real planners and `tma-hw-bridge`, no
//!   driver): `FAILED` within 1 s naming the bridge's reason, its final
//!   sequence refused with the same reason, and no `ARM_TRAJECTORY_*` or
//!   `GRIPPER_COMMAND_*` ever published.

use serde_json::Value;
use std::path::Path;
use std::time::{Duration, Instant};
use tma_integration_tests::cell_tasks::{planners, send_task};
use tma_integration_tests::{unique_url, Processes, Recorder};
use tma_lcmtypes::{channels, tma};

fn root() -> &'static Path {
    Path::new(concat!(env!("CARGO_MANIFEST_DIR"), "/.."))
}

/// The hardware bridge's heartbeat with no `IIWA_STATUS` (tma_wire::readiness).
const NO_DRIVER: &str = "waiting: no IIWA_STATUS on IIWA_STATUS";

#[test]
fn tma_run_with_no_driver_ends_not_ready_naming_the_hw_bridge() {
    let url = unique_url();
    let bus = Recorder::start(&url);
    let mut procs = Processes::new("gmp_readiness-run", &url);
    let args = [
        "run",
        "--launch",
        "launch/cell.toml",
        "--bridge",
        "hw",
        "--seed",
        "3",
        "--ready-timeout-s",
        "5",
    ];
    let began = Instant::now();
    procs.spawn_in(root(), "tma", "tma", &args);
    let code = procs.wait_exit("tma", Duration::from_secs(60));
    let took = began.elapsed();
    let stderr = procs.stderr_of("tma");
    assert_eq!(code, Some(1), "{stderr}");
    let report: Value = procs
        .stdout_of("tma")
        .lines()
        .last()
        .and_then(|l| serde_json::from_str(l).ok())
        .unwrap_or_else(|| panic!("no JSON line; stderr:\n{stderr}"));
    assert_eq!(report["state"], "not_ready", "{report}");
    let error = report["error"].as_str().unwrap_or_default();
    let expected = format!("hw-bridge ({NO_DRIVER})");
    assert!(
        error.starts_with(&format!("not ready within 5 s on {url}: ")) && error.contains(&expected),
        "{error}"
    );
    assert!(
        stderr.contains(&format!("waiting for hw-bridge: {NO_DRIVER}")),
        "{stderr}"
    );
    // 5 s of waiting, then the cell is stopped (3 s grace at most).
    eprintln!("tma run ended not_ready after {took:?}");
    assert!(took < Duration::from_secs(12), "{took:?}");
    assert!(
        bus.count(channels::TASK_REQUEST) == 0,
        "no task was sent to a cell that is not ready"
    );
}

#[test]
fn the_gmp_refuses_a_task_at_once_when_the_bridge_is_not_ready() {
    let url = unique_url();
    let bus = Recorder::start(&url);
    let mut procs = Processes::new("gmp_readiness-gmp", &url);
    procs.spawn("hw", "tma-hw-bridge", &[]);
    planners(&mut procs, &bus, &[]);
    assert!(
        bus.wait_for::<tma::Heartbeat>(channels::HEARTBEAT, Duration::from_secs(30), |h| {
            h.name == "tma-hw-bridge" && h.state == NO_DRIVER
        })
        .is_some(),
        "the hw bridge says it waits for its driver: {}",
        procs.stderr_of("hw")
    );
    // The GMP has heard the bridge's statuses for a while.
    std::thread::sleep(Duration::from_millis(500));

    let id = 21;
    let sent = Instant::now();
    send_task(&bus, id, 3);
    let failed = bus
        .wait_for::<tma::TaskStatus>(channels::TASK_STATUS, Duration::from_secs(10), |s| {
            s.request_id == id && s.state == tma::TaskStatus::STATE_FAILED
        })
        .unwrap_or_else(|| panic!("no FAILED: {}", procs.stderr_of("gmp")));
    let took = sent.elapsed();
    eprintln!("FAILED {took:?} after the request: {}", failed.error);
    assert!(took < Duration::from_secs(1), "{took:?}");
    let reason = format!(
        "the bridge of arm left (ARM_STATUS_LEFT) is not ready: waiting for IIWA_STATUS; \
         tma-hw-bridge: {NO_DRIVER}"
    );
    assert_eq!(failed.error, reason);
    assert_eq!(failed.message, "global motion planner refused the task");

    // The task planner still plans and sends its sequence: refused alike.
    let refused = bus
        .wait_for::<tma::TaskStatus>(channels::TASK_STATUS, Duration::from_secs(30), |s| {
            s.request_id == id
                && s.state == tma::TaskStatus::STATE_FAILED
                && s.message == "global motion planner cannot execute the sequence"
        })
        .unwrap_or_else(|| panic!("sequence not refused: {}", procs.stderr_of("gmp")));
    assert_eq!(
        refused.error,
        format!("the task request was refused: {reason}")
    );
    std::thread::sleep(Duration::from_millis(500));
    let moved: Vec<String> = bus
        .counts()
        .into_keys()
        .filter(|c| c.starts_with("ARM_TRAJECTORY_") || c.starts_with("GRIPPER_COMMAND_"))
        .collect();
    assert!(moved.is_empty(), "published to the bridge: {moved:?}");
    assert_eq!(bus.count(channels::EXECUTION_PLAN), 0);
    assert!(procs.is_running("gmp"), "{}", procs.stderr_of("gmp"));
}
