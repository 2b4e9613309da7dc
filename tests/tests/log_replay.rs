//! Logging and replay: `lcm-logger` records both motion planners answering
//! estimate requests (with their heartbeats); `lcm-logplayer` replays the
//! file on a fresh URL, where a [`Recorder`] sees every logged message again,
//! byte for byte, and `tma spy --once --json` the same channels, types and
//! counts.
//!
//! Heartbeats are compared like everything else: the logger is listening
//! before the planners start and until after they stopped, so it holds every
//! heartbeat they sent. Left out is `LCM_SELF_TEST`, LCM's own udpm loopback
//! check that every new LCM instance publishes once (the player's and the
//! spy's show up on the replay bus, on top of the logged ones): not a message
//! of the run.

use std::collections::BTreeMap;
use std::process::{Command, Stdio};
use std::time::Duration;
use tma_cell::scenario::Scenario;
use tma_cell::Cell;
use tma_integration_tests::{bin, lcm_log, log_dir, unique_url, Processes, Recorder};
use tma_lcmtypes::{channels, tma};
use tma_wire::convert::pose_from_frame;

const PROBE: &str = "LOG_REPLAY_PROBE";
const SELF_TEST: &str = "LCM_SELF_TEST";

/// An estimate request for `arm`: home, then pick and place of a seeded scenario's pieces.
fn estimate_request(cell: &Cell, arm: &str, request_id: i64) -> tma::EstimateRequest {
    let sc = Scenario::random(cell, 2, 5).expect("seeded scenario");
    let mut nodes = vec![tma::Node {
        id: 0,
        kind: tma::Node::KIND_HOME,
        piece_id: -1,
        pose: tma::Pose {
            position: [0.0; 3],
            quaternion: [1.0, 0.0, 0.0, 0.0],
        },
    }];
    for (i, p) in sc.pieces.iter().enumerate() {
        for (k, kind, pose) in [
            (1, tma::Node::KIND_PICK, &p.pick),
            (2, tma::Node::KIND_PLACE, &p.place),
        ] {
            nodes.push(tma::Node {
                id: (2 * i + k) as i32,
                kind,
                piece_id: tma_wire::bus_piece_id(i),
                pose: pose_from_frame(&cell.grasp_pose(pose.x, pose.y, pose.yaw)),
            });
        }
    }
    tma::EstimateRequest {
        utime: 0,
        request_id,
        arm: arm.into(),
        num_nodes: nodes.len() as i32,
        nodes,
    }
}

/// Messages per channel, `LCM_SELF_TEST` left out.
fn counts<'a>(channels: impl Iterator<Item = &'a str>) -> BTreeMap<String, usize> {
    let mut m = BTreeMap::new();
    for c in channels.filter(|c| *c != SELF_TEST) {
        *m.entry(c.to_string()).or_insert(0) += 1;
    }
    m
}

#[test]
fn a_logged_run_replays_with_the_same_channels_and_counts() {
    let models = concat!(env!("CARGO_MANIFEST_DIR"), "/../models");
    let cell = Cell::load(models).expect("the committed cell loads");
    let live_url = unique_url();
    let live = Recorder::start(&live_url);
    let mut procs = Processes::new("log_replay", &live_url);
    let log = log_dir("log_replay").join("run.lcmlog");
    lcm_log::start_logger(&mut procs, &live, &live_url, &log, PROBE);

    for arm in channels::ARMS {
        procs.spawn(
            arm,
            "tma-motion-planner",
            &["--arm", arm, "--models", models, "--name", arm],
        );
    }
    for arm in channels::ARMS {
        assert!(
            live.wait_heartbeat(arm, Some("ready"), Duration::from_secs(60)),
            "{arm} planner not ready: {}",
            procs.stderr_of(arm)
        );
    }
    for id in [1, 2] {
        for arm in channels::ARMS {
            live.publish(
                &channels::estimate_request(arm),
                &estimate_request(&cell, arm, id),
            );
        }
    }
    for arm in channels::ARMS {
        for id in [1, 2] {
            let e = live
                .wait_for::<tma::Estimate>(&channels::estimate(arm), Duration::from_secs(60), |e| {
                    e.request_id == id
                })
                .unwrap_or_else(|| panic!("no estimate {id} from {arm}: {}", procs.stderr_of(arm)));
            assert!(e.error.is_empty(), "{arm}: {}", e.error);
        }
    }
    for arm in channels::ARMS {
        assert_eq!(
            procs.stop(arm, Duration::from_secs(10)),
            Some(0),
            "{arm} did not stop cleanly"
        );
    }
    // The planners' last heartbeats ("stopped") reach the logger before it stops.
    std::thread::sleep(Duration::from_millis(500));
    assert_eq!(procs.stop("logger", Duration::from_secs(10)), Some(0));

    let events = lcm_log::read(&log).expect("the log reads");
    let logged = counts(events.iter().map(|e| e.channel.as_str()));
    for arm in channels::ARMS {
        assert_eq!(
            logged.get(&channels::estimate_request(arm)),
            Some(&2),
            "{logged:?}"
        );
        assert_eq!(logged.get(&channels::estimate(arm)), Some(&2), "{logged:?}");
    }
    let beats = logged.get(channels::HEARTBEAT).copied().unwrap_or(0);
    assert!(beats >= 4, "too few heartbeats logged: {logged:?}");
    // The live bus carried the same, except probes sent before the logger listened.
    let live_counts = counts(live.all().iter().map(|r| r.channel.as_str()));
    let without_probe = |m: &BTreeMap<String, usize>| {
        let mut m = m.clone();
        m.remove(PROBE);
        m
    };
    assert_eq!(
        without_probe(&live_counts),
        without_probe(&logged),
        "live bus vs log"
    );

    // Replay on a fresh URL, watched by a Recorder and by `tma spy`.
    let replay_url = unique_url();
    let replay = Recorder::start(&replay_url);
    let span_s = (events.last().expect("events").utime - events[0].utime) as f64 * 1e-6;
    let spy = Command::new(bin("tma"))
        .args([
            "spy",
            "--once",
            "--json",
            "--lcm-url",
            &replay_url,
            "--duration",
        ])
        .arg(format!("{:.1}", span_s + 6.0))
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("tma spy starts");
    // `tma spy` subscribes within milliseconds of starting; give it a second.
    std::thread::sleep(Duration::from_secs(1));
    let player = Command::new("lcm-logplayer")
        .arg(format!("--lcm-url={replay_url}"))
        .arg(&log)
        .output()
        .expect("lcm-logplayer runs");
    assert!(
        player.status.success(),
        "lcm-logplayer: {}",
        String::from_utf8_lossy(&player.stderr)
    );
    std::thread::sleep(Duration::from_millis(500));

    let replayed = replay.all();
    assert_eq!(
        counts(replayed.iter().map(|r| r.channel.as_str())),
        logged,
        "replay vs log"
    );
    for channel in logged.keys() {
        let from_log: Vec<&[u8]> = events
            .iter()
            .filter(|e| &e.channel == channel)
            .map(|e| e.data.as_slice())
            .collect();
        let from_replay: Vec<&[u8]> = replayed
            .iter()
            .filter(|r| &r.channel == channel)
            .map(|r| r.data.as_slice())
            .collect();
        assert!(
            from_log == from_replay,
            "{channel}: replayed bytes differ from the log"
        );
    }

    let out = spy.wait_with_output().expect("tma spy finishes");
    assert!(
        out.status.success(),
        "tma spy: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    let mut seen = BTreeMap::new();
    for line in String::from_utf8_lossy(&out.stdout).lines() {
        let row: serde_json::Value = serde_json::from_str(line).expect("one JSON object per line");
        // After the channels, one row per process heard (its heartbeat counts).
        let Some(channel) = row["channel"].as_str().map(str::to_string) else {
            assert!(
                row["process"].is_string(),
                "neither a channel nor a process: {row}"
            );
            continue;
        };
        if channel == SELF_TEST {
            continue;
        }
        let logged_type = events
            .iter()
            .find(|e| e.channel == channel)
            .and_then(|e| tma_lcmtypes::type_of(&e.data))
            .map_or("?", |t| t.name);
        assert_eq!(row["type"], logged_type, "{channel}: type");
        assert_eq!(row["undecodable"], 0, "{channel}: undecodable");
        seen.insert(channel, row["count"].as_u64().expect("count") as usize);
    }
    assert_eq!(seen, logged, "tma spy on the replay vs log");
}
