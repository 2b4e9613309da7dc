//! `tma spy` as a separate process on its own udpm URL: it names the types it
//! sees and counts garbage without stopping.

use std::time::{Duration, Instant};
use tma_integration_tests::{unique_url, Processes, Recorder};
use tma_lcmtypes::tma::Heartbeat;

#[test]
fn spy_process_names_types_counts_garbage_and_keeps_running() {
    let url = unique_url();
    let bus = Recorder::start(&url);
    let mut procs = Processes::new("spy_garbage", &url);
    procs.spawn(
        "spy",
        "tma",
        &["spy", "--once", "--duration", "4", "--json"],
    );
    // Alternate good and bad messages for three seconds; the spy listens for four.
    let hb = Heartbeat {
        utime: 1,
        name: "test".into(),
        state: "ready".into(),
        pid: 1,
        uptime_s: 0.0,
        ..Default::default()
    };
    let end = Instant::now() + Duration::from_secs(3);
    while Instant::now() < end {
        bus.publish("TMA_HEARTBEAT", &hb);
        bus.publish_raw("TMA_HEARTBEAT", b"\xde\xad\xbe\xef garbage");
        std::thread::sleep(Duration::from_millis(50));
        assert!(
            procs.is_running("spy") || Instant::now() >= end,
            "spy died: {}",
            procs.stderr_of("spy")
        );
    }
    let code = procs.wait_exit("spy", Duration::from_secs(20));
    assert_eq!(code, Some(0), "spy stderr: {}", procs.stderr_of("spy"));
    let out = procs.stdout_of("spy");
    let row = out
        .lines()
        .filter_map(|l| serde_json::from_str::<serde_json::Value>(l).ok())
        .find(|v| v["channel"] == "TMA_HEARTBEAT")
        .unwrap_or_else(|| panic!("no TMA_HEARTBEAT row in {out:?}"));
    assert_eq!(row["type"], "tma.heartbeat_t");
    let count = row["count"].as_u64().unwrap();
    let bad = row["undecodable"].as_u64().unwrap();
    assert!(count >= 10, "spy saw only {count} messages");
    // Good and bad alternate, so about half are undecodable.
    assert!(
        bad.abs_diff(count - bad) <= 1,
        "{bad} undecodable of {count}"
    );
}
