//! lcm-spy's view of the bus: the Java classes built by
//! `scripts/lcm-spy --build-jar` decode every TMA and drake type published by
//! Rust, and only garbage is undecodable. Runs `scripts/lcm-spy --check`,
//! which decodes exactly as `lcm.spy.Spy` does.

use std::collections::BTreeMap;
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};
use tma_integration_tests::{unique_url, Recorder};
use tma_lcmtypes::wire::{Random, Rng};
use tma_lcmtypes::{drake, tma, Message};

/// Channel name and encoded bytes of one random value of every type.
macro_rules! every_type {
    ($rng:expr, $($t:ty),* $(,)?) => {
        vec![$((<$t>::TYPE_NAME, <$t>::random($rng).encode().expect("random values are consistent"))),*]
    };
}

#[test]
fn lcm_spy_decodes_every_type_rust_publishes() {
    let root = concat!(env!("CARGO_MANIFEST_DIR"), "/..");
    let url = unique_url();
    let bus = Recorder::start(&url);
    let mut rng = Rng::new(7);
    let messages = every_type!(
        &mut rng,
        tma::ArmSequence,
        tma::ArmStatus,
        tma::Auth,
        tma::CellState,
        tma::Conflict,
        tma::Contact,
        tma::EstimateRequest,
        tma::Estimate,
        tma::Estop,
        tma::ExecutionPlan,
        tma::ExecutionStep,
        tma::GripperCommand,
        tma::GripperStatus,
        tma::Heartbeat,
        tma::JointTrajectory,
        drake::LcmtIiwaCommand,
        drake::LcmtIiwaStatus,
        tma::MotionSegment,
        tma::NodeReach,
        tma::Node,
        tma::Obstacle,
        tma::PieceCondition,
        tma::PieceState,
        tma::Piece,
        tma::PlanRequest,
        tma::Plan,
        tma::Pose,
        tma::RoundMotion,
        tma::SequenceFeedback,
        tma::Sequence,
        tma::TaskRequest,
        tma::TaskStatus
    );
    assert_eq!(
        messages.len(),
        tma_lcmtypes::TYPES.len(),
        "a type is missing from this test's list"
    );

    let check = Command::new(format!("{root}/scripts/lcm-spy"))
        .args(["--check", "12", "--lcm-url", &url])
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("scripts/lcm-spy runs");
    // Java needs a few seconds to start; publish until its listening time is nearly over.
    let channel = |name: &str| format!("SPY_{}", name.replace('.', "_").to_uppercase());
    let end = Instant::now() + Duration::from_secs(10);
    while Instant::now() < end {
        for (name, bytes) in &messages {
            bus.publish_raw(&channel(name), bytes);
        }
        bus.publish_raw(
            "SPY_GARBAGE",
            b"\x00\x01\x02\x03\x04\x05\x06\x07 not a message",
        );
        std::thread::sleep(Duration::from_millis(200));
    }
    let out = check.wait_with_output().expect("lcm-spy --check finishes");
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert!(
        out.status.success(),
        "lcm-spy --check failed: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    let rows: BTreeMap<String, (String, u64, u64)> = stdout
        .lines()
        .filter_map(|l| {
            let f: Vec<&str> = l.split('\t').collect();
            Some((
                f.first()?.to_string(),
                (
                    f.get(1)?.to_string(),
                    f.get(2)?.parse().ok()?,
                    f.get(3)?.parse().ok()?,
                ),
            ))
        })
        .collect();
    for (name, _) in &messages {
        let (ty, count, bad) = rows
            .get(&channel(name))
            .unwrap_or_else(|| panic!("lcm-spy saw no {name}: {stdout}"));
        assert_eq!(ty, name, "lcm-spy decoded {} as {ty}", channel(name));
        assert!(
            *count > 0 && *bad == 0,
            "{name}: {count} seen, {bad} undecodable"
        );
    }
    let (_, count, bad) = rows.get("SPY_GARBAGE").expect("garbage channel seen");
    assert_eq!(count, bad, "garbage must be undecodable");
}
