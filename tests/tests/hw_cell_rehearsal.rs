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
//! The coordinated run is recorded by `lcm-logger`; then a fresh hardware
//! cell (new driver emulator, grippers and bridge) starts on the same URL
//! and `lcm-logplayer` plays the log's command channels onto it: the arms
//! do not move, and every trajectory and gripper command is refused as
//! `replayed` (signed for the old bridge's session), not for a stale start
//! time or a start pose away from the arm.
//!
//! Real-time tests, one at a time (about a minute each).

use serde_json::Value;
use std::path::Path;
use std::time::Duration;
use tma_integration_tests::realtime::one_at_a_time;
use tma_integration_tests::{hw, lcm_log, log_dir, unique_url, Processes, Recorder};
use tma_lcmtypes::channels;
use tma_lcmtypes::drake::{LcmtIiwaCommand, LcmtIiwaStatus};
use tma_lcmtypes::tma::{ArmStatus, TaskStatus};

fn root() -> &'static Path {
    Path::new(concat!(env!("CARGO_MANIFEST_DIR"), "/.."))
}

/// Replayed onto a fresh cell: the channels that command.
const COMMANDS: &str = "^(ARM_TRAJECTORY_.*|GRIPPER_COMMAND_.*|TMA_ESTOP|TMA_TASK_REQUEST)$";

fn rehearse(strategy: &str) {
    rehearse_and(strategy, false);
}

fn rehearse_and(strategy: &str, replay: bool) {
    let _rt = one_at_a_time();
    let url = unique_url();
    let mut procs = Processes::new(&format!("rehearsal_{strategy}"), &url);
    let bus = Recorder::start(&url);
    let log = log_dir(&format!("rehearsal_{strategy}")).join("run.lcmlog");
    if replay {
        lcm_log::start_logger(&mut procs, &bus, &url, &log, "PROBE");
    }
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
    if replay {
        replay_onto_a_fresh_cell(&mut procs, &bus, &url, &log);
    }
}

#[test]
fn coordinated_on_the_hardware_bridge_then_its_log_replayed_onto_a_fresh_cell() {
    rehearse_and("coordinated", true);
}

/// Stops the logger, starts a fresh hardware cell on the URL and plays the
/// log's commands onto it (see the module docs).
fn replay_onto_a_fresh_cell(procs: &mut Processes, bus: &Recorder, url: &str, log: &Path) {
    assert_eq!(procs.stop("logger", Duration::from_secs(10)), Some(0));
    let events = lcm_log::read(log).expect("the run's log");
    let commands: Vec<_> = events
        .iter()
        .filter(|e| {
            e.channel.starts_with("ARM_TRAJECTORY_") || e.channel.starts_with("GRIPPER_COMMAND_")
        })
        .collect();
    assert!(commands.len() >= 10, "{} commands logged", commands.len());
    hw::emulated_cell(procs, bus, &[]);
    let before = bus
        .wait_for::<ArmStatus>("ARM_STATUS_LEFT", Duration::from_secs(10), |s| {
            s.num_joints == 7
        })
        .expect("the fresh bridge's status");
    bus.clear();
    let path = log.display().to_string();
    procs.spawn_program(
        "player",
        "lcm-logplayer",
        &["-s", "20", "-e", COMMANDS, "-l", url, &path],
    );
    assert_eq!(
        procs.wait_exit("player", Duration::from_secs(60)),
        Some(0),
        "{}",
        procs.stderr_of("player")
    );
    let trajectories = commands
        .iter()
        .filter(|e| e.channel.starts_with("ARM_TRAJECTORY_"))
        .count() as i32;
    let grippers = commands.len() as i32 - trajectories;
    let all = bus.wait_for::<ArmStatus>("ARM_STATUS_LEFT", Duration::from_secs(10), |s| {
        s.refused_replayed >= trajectories + grippers
    });
    let bridge_log = procs.stderr_of("bridge");
    let all = all.unwrap_or_else(|| panic!("not every command refused as replayed: {bridge_log}"));
    assert_eq!(
        all.refused_replayed,
        trajectories + grippers,
        "{bridge_log}"
    );
    assert_eq!((all.refused_unsigned, all.refused_forged), (0, 0));
    assert!(!bridge_log.contains("trajectory accepted"), "{bridge_log}");
    assert!(bridge_log.contains("replayed: for session"), "{bridge_log}");
    assert!(
        !bridge_log.contains("start_utime"),
        "refused for its clock, not as replayed: {bridge_log}"
    );
    for s in bus.decoded::<LcmtIiwaStatus>("IIWA_STATUS") {
        for (a, b) in s.joint_position_measured.iter().zip(&before.position) {
            assert!((a - b).abs() < 1e-3, "an arm moved: {a} vs {b}");
        }
    }
    eprintln!(
        "replayed {trajectories} trajectories and {grippers} gripper commands onto a fresh cell: all refused as replayed"
    );
}

#[test]
fn hybrid_on_the_hardware_bridge() {
    rehearse("hybrid");
}

#[test]
fn parallel_on_the_hardware_bridge() {
    rehearse("parallel");
}
