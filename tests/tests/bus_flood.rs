//! Load: a cell from `tma launch` (its sim bridge at twice real time, so
//! 2 × 400 = 800 `ARM_STATUS_LEFT` a second) does a one-piece task while a
//! flooder publishes ten times that, 8 000 a second, of `arm_status_t`-typed
//! garbage on `ARM_STATUS_LEFT` (the type's fingerprint, then random bytes)
//! and as many random messages on a foreign channel. The task is done; the
//! GMP's heartbeat counts what it could not decode, and `tma spy` shows the
//! counts per channel and per process.

use serde_json::Value;
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::{Duration, Instant};
use tma_integration_tests::realtime::one_at_a_time;
use tma_integration_tests::{launched, log_dir, unique_url, Processes, Recorder};
use tma_lcmtypes::tma::{ArmStatus, Heartbeat};
use tma_lcmtypes::wire::Rng;
use tma_lcmtypes::{channels, Message};

/// Garbage messages a second on each flooded channel.
const RATE: u32 = 8_000;
const BATCH: u32 = 40;

/// Floods until `stop`; returns how many it sent.
fn flood(bus: &Recorder, stop: &AtomicBool) -> u64 {
    let mut rng = Rng::new(3);
    let period = Duration::from_secs_f64(f64::from(BATCH) / f64::from(RATE));
    let mut next = Instant::now();
    let mut sent = 0;
    while !stop.load(Ordering::Relaxed) {
        for _ in 0..BATCH {
            let mut typed = ArmStatus::FINGERPRINT.to_be_bytes().to_vec();
            typed.extend((0..rng.next_u64() % 200).map(|_| rng.u8()));
            bus.publish_raw("ARM_STATUS_LEFT", &typed);
            let foreign: Vec<u8> = (0..rng.next_u64() % 300).map(|_| rng.u8()).collect();
            bus.publish_raw("SOMEONE_ELSES_CHANNEL", &foreign);
            sent += 2;
        }
        next += period;
        std::thread::sleep(next.saturating_duration_since(Instant::now()));
    }
    sent
}

#[test]
fn a_task_is_done_under_a_flood_of_garbage_and_the_counts_show_it() {
    let _rt = one_at_a_time();
    let url = unique_url();
    let mut procs = Processes::new("bus_flood", &url);
    let bus = Recorder::start(&url);
    let (from, to) = (r#""--speed", "max""#, r#""--speed", "2""#);
    let launch = launched::variant(&log_dir("bus_flood"), "cell-x2.toml", &[(from, to)]);
    launched::launch(&mut procs, &bus, &launch);
    let stop = AtomicBool::new(false);
    let started = Instant::now();
    let (sent, (code, r), spy) = std::thread::scope(|s| {
        let flooder = s.spawn(|| flood(&bus, &stop));
        let args = ["--pieces", "1", "--seed", "5", "--timeout-s", "120"];
        launched::send(&mut procs, &launch, "task", &args);
        let result = launched::report(&mut procs, "task", Duration::from_secs(150));
        procs.spawn(
            "spy",
            "tma",
            &["spy", "--once", "--duration", "1.5", "--json"],
        );
        assert_eq!(procs.wait_exit("spy", Duration::from_secs(20)), Some(0));
        stop.store(true, Ordering::Relaxed);
        (
            flooder.join().expect("flooder"),
            result,
            procs.stdout_of("spy"),
        )
    });
    let rate = sent as f64 / started.elapsed().as_secs_f64();
    eprintln!("{sent} garbage messages, {rate:.0} a second: {r}");
    assert!(rate > 1.5 * f64::from(RATE), "the flood ran at {rate:.0}/s");
    assert_eq!(code, Some(0), "{r}");
    assert_eq!(r["state"], "done", "{r}");

    let rows: Vec<Value> = spy
        .lines()
        .filter_map(|l| serde_json::from_str(l).ok())
        .collect();
    let channel = rows.iter().find(|v| v["channel"] == "ARM_STATUS_LEFT");
    let channel = channel.unwrap_or_else(|| panic!("no ARM_STATUS_LEFT row: {spy}"));
    assert!(channel["undecodable"].as_u64() > Some(1000), "{channel}");
    let gmp = rows
        .iter()
        .find(|v| v["process"] == "global-motion-planner");
    let gmp = gmp.unwrap_or_else(|| panic!("no GMP row: {spy}"));
    assert!(gmp["undecodable"].as_i64() > Some(1000), "{gmp}");
    let hb = bus
        .decoded::<Heartbeat>(channels::HEARTBEAT)
        .into_iter()
        .rev()
        .find(|h| h.name == "global-motion-planner")
        .expect("the GMP's heartbeat");
    eprintln!("the GMP's heartbeat: {} undecodable", hb.undecodable);
    assert!(hb.undecodable > 10_000, "{}", hb.undecodable);
}
