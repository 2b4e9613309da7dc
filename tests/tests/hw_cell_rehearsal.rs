//! A rehearsal of the whole cell on the hardware bridge, as a user runs it:
//! `tma run --launch launch/cell-rehearsal.toml --bridge hw` starts both
//! motion planners, the task planner, the GMP, `tma-hw-bridge` with two
//! grippers, the emulated drake-iiwa-driver on a controller clock far from
//! the host's (0 at its start, 50 ppm fast) and two emulated Robotiq
//! grippers, waits for the bridge's `ready`, and runs a 4-piece task at real
//! time. For coordinated, hybrid and parallel: `done` with 4/4 placed by the
//! GMP's count; no `IIWA_COMMAND` within 0.25 s of the first synchronised
//! `IIWA_STATUS`; no setpoint step above the bridge's step limit (a joint's
//! URDF speed × 7.5 ms); the measured joints within the GMP's tracking
//! tolerance of the plan throughout (its monitor fails the task otherwise;
//! the worst error is reported and bounded here).
//!
//! Real-time tests, one at a time (about a minute each).

use serde_json::Value;
use std::path::Path;
use std::time::Duration;
use tma_integration_tests::realtime::one_at_a_time;
use tma_integration_tests::{unique_url, Processes, Recorder};
use tma_lcmtypes::channels;
use tma_lcmtypes::drake::{LcmtIiwaCommand, LcmtIiwaStatus};
use tma_lcmtypes::tma::TaskStatus;

fn root() -> &'static Path {
    Path::new(concat!(env!("CARGO_MANIFEST_DIR"), "/.."))
}

fn rehearse(strategy: &str) {
    let _rt = one_at_a_time();
    let url = unique_url();
    let mut procs = Processes::new(&format!("rehearsal_{strategy}"), &url);
    let bus = Recorder::start(&url);
    let args = [
        "run",
        "--launch",
        "launch/cell-rehearsal.toml",
        "--bridge",
        "hw",
        "--seed",
        "3",
        "--algorithm",
        "cr-bilp",
        "--strategy",
        strategy,
        "--timeout-s",
        "240",
        "--ready-timeout-s",
        "60",
    ];
    procs.spawn_in(root(), "tma", "tma", &args);
    let code = procs.wait_exit("tma", Duration::from_secs(330));
    let out = procs.stdout_of("tma");
    let r: Value = out
        .lines()
        .last()
        .and_then(|l| serde_json::from_str(l).ok())
        .unwrap_or_else(|| panic!("no JSON line (exit {code:?}): {}", procs.stderr_of("tma")));
    assert_eq!(code, Some(0), "{r}\n{}", procs.stderr_of("tma"));
    assert_eq!(r["state"], "done", "{r}");
    assert_eq!(r["strategy"], strategy);
    assert_eq!(r["gmp_pieces_placed"], 4, "{r}");
    let done = bus
        .decoded::<TaskStatus>(channels::TASK_STATUS)
        .into_iter()
        .find(|s| s.state == TaskStatus::STATE_DONE)
        .expect("the GMP's DONE status");
    let result: Value = serde_json::from_str(&done.result_json).expect("result JSON");
    let worst = result["max_tracking_error_rad"]
        .as_f64()
        .unwrap_or(f64::NAN);
    assert!(worst < 0.05, "worst tracking error {worst} rad");

    let statuses = bus.decoded::<LcmtIiwaStatus>("IIWA_STATUS");
    let first = statuses
        .iter()
        .find(|s| s.utime > 0)
        .expect("synchronised IIWA_STATUS");
    assert!(
        first.utime < 1_000_000_000,
        "the controller clock starts near 0, not at the host's epoch: {}",
        first.utime
    );
    let commands = bus.decoded::<LcmtIiwaCommand>("IIWA_COMMAND");
    assert!(commands.len() > 1000, "{} commands", commands.len());
    let after = commands[0].utime - first.utime;
    assert!(
        after >= (tma_wire::drake_driver::START_COMMAND_GUARD_S * 1e6) as i64,
        "first command {after} µs after the first status"
    );
    let speed = tma_wire::Admission::iiwa14().limits().velocity;
    let mut worst_step = 0.0f64;
    for w in commands.windows(2) {
        for (j, (a, b)) in w[0]
            .joint_position
            .iter()
            .zip(&w[1].joint_position)
            .enumerate()
        {
            let limit = speed[j % 7] * 0.0075;
            worst_step = worst_step.max((b - a).abs() / limit);
            assert!(
                (b - a).abs() <= limit + 1e-9,
                "joint {j} stepped {} rad, limit {limit}",
                (b - a).abs()
            );
        }
    }
    eprintln!(
        "{strategy}: executed {} s, planned {} s, wall {} s, worst tracking {worst:.4} rad, \
         largest step {:.0} % of the limit, {} commands",
        r["executed_s"],
        r["makespan_s"],
        r["wall_s"],
        worst_step * 100.0,
        commands.len()
    );
}

#[test]
fn coordinated_on_the_hardware_bridge() {
    rehearse("coordinated");
}

#[test]
fn hybrid_on_the_hardware_bridge() {
    rehearse("hybrid");
}

#[test]
fn parallel_on_the_hardware_bridge() {
    rehearse("parallel");
}
