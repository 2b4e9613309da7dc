//! Fuzzing the live bus: a cell from `tma launch` (the sim bridge requiring
//! authentication, as the hardware bridge does) does a task; then every
//! channel of that run is played back mangled onto the running cell (bit
//! flips, truncations, extensions and random bytes, thousands of messages;
//! the few commands of a task mangled a thousand times each).
//! Every process keeps its heartbeat, none exits or panics; after an
//! authenticated e-stop release (a mangled engage that still decodes is
//! obeyed by design), the next task is done.

use serde_json::Value;
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};
use tma_integration_tests::realtime::one_at_a_time;
use tma_integration_tests::{launched, log_dir, unique_url, Processes, Recorder};
use tma_lcmtypes::channels;
use tma_lcmtypes::tma::{ArmStatus, Estop, Heartbeat};
use tma_lcmtypes::wire::Rng;

const NAMES: [&str; 5] = [
    "motion-planner-left",
    "motion-planner-right",
    "task-planner",
    "global-motion-planner",
    "sim-bridge",
];
/// Mangled messages at most per channel.
const PER_CHANNEL: usize = 1500;

/// `launch/cell.toml` with the sim bridge requiring authentication.
fn launch_file(dir: &Path) -> PathBuf {
    let (from, to) = (
        r#""--speed", "max","#,
        r#""--speed", "max", "--require-auth","#,
    );
    launched::variant(dir, "cell-strict.toml", &[(from, to)])
}

/// Uniform in 0..n (0 for n = 0) from the seeded stream, so a failure repeats.
fn below(rng: &mut Rng, n: usize) -> usize {
    (rng.next_u64() % n.max(1) as u64) as usize
}

/// `data` mangled one of four ways.
fn mangle(rng: &mut Rng, data: &[u8]) -> Vec<u8> {
    let mut b = data.to_vec();
    match below(rng, 4) {
        0 => {
            for _ in 0..1 + below(rng, 8) {
                let i = below(rng, b.len());
                if let Some(x) = b.get_mut(i) {
                    *x ^= 1 << below(rng, 8);
                }
            }
        }
        1 => b.truncate(below(rng, b.len())),
        2 => b.extend((0..1 + below(rng, 64)).map(|_| rng.u8())),
        _ => b.iter_mut().for_each(|x| *x = rng.u8()),
    }
    b
}

/// `tma run --attach` for a seeded 4-piece task; its exit code and report.
fn task(procs: &mut Processes, launch: &Path, label: &str, seed: &str) -> (Option<i32>, Value) {
    launched::send(
        procs,
        launch,
        label,
        &["--seed", seed, "--timeout-s", "240"],
    );
    launched::report(procs, label, Duration::from_secs(300))
}

#[test]
fn a_mangled_replay_of_a_run_on_every_channel_leaves_every_process_serving() {
    let _rt = one_at_a_time();
    let url = unique_url();
    let mut procs = Processes::new("bus_fuzz", &url);
    let bus = Recorder::start(&url);
    let launch = launch_file(&log_dir("bus_fuzz"));
    launched::launch(&mut procs, &bus, &launch);
    let (code, r) = task(&mut procs, &launch, "first", "1");
    assert_eq!(code, Some(0), "the first task: {r}");

    // Up to PER_CHANNEL messages of every channel the run used, mangled.
    let mut by_channel: BTreeMap<String, Vec<Vec<u8>>> = BTreeMap::new();
    for m in bus.all() {
        let v = by_channel.entry(m.channel).or_default();
        if v.len() < PER_CHANNEL {
            v.push(m.data);
        }
    }
    let mut rng = Rng::new(18);
    let mut sent = 0;
    let started = Instant::now();
    // A command channel carries a handful per task: its messages are mangled
    // again and again; every other message once (a decodable mangled plan
    // request is planned, so repeating those only queues planning work).
    let is_command = |c: &str| {
        c.starts_with("ARM_TRAJECTORY_")
            || c.starts_with("GRIPPER_COMMAND_")
            || c == channels::ESTOP
            || c == channels::TASK_REQUEST
    };
    for round in 0..PER_CHANNEL {
        for (channel, msgs) in &by_channel {
            let pick = if is_command(channel) && !msgs.is_empty() {
                msgs.get(round % msgs.len())
            } else {
                msgs.get(round)
            };
            if let Some(d) = pick {
                bus.publish_raw(channel, &mangle(&mut rng, d));
                sent += 1;
            }
        }
        std::thread::sleep(Duration::from_micros(500));
    }
    eprintln!(
        "{sent} mangled messages on {} channels in {:.1} s",
        by_channel.len(),
        started.elapsed().as_secs_f64()
    );
    assert!(
        sent > 2000 && by_channel.len() > 15,
        "{sent} on {}",
        by_channel.len()
    );

    // Every process still beats, none exited or panicked.
    bus.clear();
    std::thread::sleep(Duration::from_millis(1500));
    let beats = bus.decoded::<Heartbeat>(channels::HEARTBEAT);
    for name in NAMES {
        assert!(
            beats.iter().any(|h| h.name == name && h.state != "stopped"),
            "{name} has no heartbeat after the fuzzing: {}",
            procs.stderr_of("launch")
        );
    }
    // The mangled commands that still decode were refused, and counted.
    let st = bus
        .wait_for::<ArmStatus>("ARM_STATUS_LEFT", Duration::from_secs(5), |s| {
            s.num_joints == 7
        })
        .expect("a status after the fuzzing");
    let refused = (st.refused_unsigned, st.refused_forged, st.refused_replayed);
    eprintln!("the sim bridge refused (unsigned, forged, replayed) = {refused:?}");
    assert!(refused.1 > 100, "{refused:?}");
    let log = procs.stderr_of("launch");
    for bad in ["panicked", "exited"] {
        assert!(!log.contains(bad), "{bad} in the cell's log: {log}");
    }

    // A mangled engage may have held the bridge; the authenticated release frees it.
    bus.publish(
        channels::ESTOP,
        &Estop {
            utime: tma_bus::runtime::now_utime(),
            engaged: false,
            source: "bus_fuzz".into(),
            reason: "after the fuzzing".into(),
            ..Default::default()
        },
    );
    assert!(
        bus.wait_heartbeat("sim-bridge", Some("ready"), Duration::from_secs(10)),
        "the bridge did not come back ready: {}",
        procs.stderr_of("launch")
    );
    let (code, r) = task(&mut procs, &launch, "after", "2");
    assert_eq!(code, Some(0), "the task after the fuzzing: {r}");
    assert_eq!(r["state"], "done", "{r}");
}
