//! The whole cell as processes — task planner, global motion planner, both
//! motion planners, the MuJoCo bridge at `--speed max` — launched by the main
//! job `tma run` from `launch/cell.toml`, for every algorithm × strategy on a
//! fixed seed, with the outcome asserted from `tma run`'s JSON line: done,
//! every piece where MuJoCo sees it at its slot, no arm–arm contact (all four
//! strategies avoid collisions; sequential trivially), CR-BILP's candidates
//! and verdicts on the bus. And lcm-spy's view of one executed run: every
//! message decodes.
//!
//! The sim bridge cannot be reset or re-seeded while it runs (its pieces are
//! placed once at start-up), so every combination is its own launch; the
//! launch costs about a second of the ~11 s a run takes here. One test per
//! algorithm runs its four strategies one after another, so the test harness
//! runs two algorithms at a time on this 2-core machine.

use serde_json::Value;
use std::collections::BTreeMap;
use std::path::Path;
use std::process::{Command, Stdio};
use std::time::Duration;
use tma_integration_tests::{unique_url, Processes, Recorder};
use tma_lcmtypes::channels;

/// Seed 3: R-BILP's time-optimal sequence collides when both arms move
/// together, so CR-BILP has to iterate (three candidates, two colliding).
const SEED: &str = "3";
const STRATEGIES: [&str; 5] = ["sequential", "hybrid", "parallel", "coordinated", "async"];

fn root() -> &'static Path {
    Path::new(concat!(env!("CARGO_MANIFEST_DIR"), "/.."))
}

/// Runs `tma run` on `url` for one combination; its JSON line when it
/// succeeded, or why it did not.
fn run_cell(
    procs: &mut Processes,
    label: &str,
    algorithm: &str,
    strategy: &str,
) -> Result<Value, String> {
    let (code, report, stderr) = run_report(procs, label, SEED, algorithm, strategy)?;
    if code != Some(0) {
        return Err(format!("exit {code:?}: {report}\nstderr:\n{stderr}"));
    }
    Ok(report)
}

/// Runs `tma run` for one combination: its exit code, JSON line and the tail
/// of its standard error; `Err` when there is no JSON line.
fn run_report(
    procs: &mut Processes,
    label: &str,
    seed: &str,
    algorithm: &str,
    strategy: &str,
) -> Result<(Option<i32>, Value, String), String> {
    let args = [
        "run",
        "--launch",
        "launch/cell.toml",
        "--bridge",
        "sim",
        "--seed",
        seed,
        "--algorithm",
        algorithm,
        "--strategy",
        strategy,
        "--speed",
        "max",
        "--timeout-s",
        "300",
    ];
    procs.spawn_in(root(), label, "tma", &args);
    let code = procs.wait_exit(label, Duration::from_secs(420));
    let out = procs.stdout_of(label);
    let tail = |s: String| {
        s.lines()
            .rev()
            .take(15)
            .collect::<Vec<_>>()
            .into_iter()
            .rev()
            .collect::<Vec<_>>()
            .join("\n")
    };
    let report: Value = out
        .lines()
        .last()
        .and_then(|l| serde_json::from_str(l).ok())
        .ok_or_else(|| {
            format!(
                "no JSON line (exit {code:?}); stderr:\n{}",
                tail(procs.stderr_of(label))
            )
        })?;
    Ok((code, report, tail(procs.stderr_of(label))))
}

/// What every run must show; `Err` lists what it did not.
fn check(algorithm: &str, strategy: &str, r: &Value) -> Result<(), String> {
    let mut bad = Vec::new();
    let mut expect = |ok: bool, what: &str| {
        if !ok {
            bad.push(what.to_string());
        }
    };
    expect(r["state"] == "done", "state done");
    expect(r["algorithm"] == algorithm, "algorithm echoed");
    expect(r["strategy"] == strategy, "strategy echoed");
    expect(
        r["pieces_total"] == 4 && r["pieces_placed"] == 4,
        "4 of 4 pieces placed in MuJoCo",
    );
    expect(r["gmp_pieces_placed"] == 4, "GMP reports 4 placed");
    expect(r["arm_arm_contacts"] == 0, "no arm-arm contact");
    expect(
        r["executed_s"].as_f64().is_some_and(|s| s > 0.0),
        "executed time > 0",
    );
    let placed: usize = r["sequence"].as_object().map_or(0, |arms| {
        arms.values()
            .filter_map(Value::as_array)
            .map(Vec::len)
            .sum()
    });
    expect(placed == 4, "the sequence holds the 4 pieces");
    expect(
        r["predicted_collisions"].is_array(),
        "the GMP's predicted collisions",
    );
    let candidates = r["candidates"].as_u64().unwrap_or(0);
    if algorithm == "cr-bilp" && strategy == "sequential" {
        // The GMP checks candidates for the task's strategy: executed one
        // arm at a time, R-BILP's sequence (colliding when simultaneous)
        // is free, so it is kept (the paper: the same sequence).
        expect(
            candidates == 1 && r["collision_free_candidates"].as_u64() == Some(1),
            "one candidate, free under the sequential strategy",
        );
        expect(r["iterations"].as_u64() == Some(1), "one iteration");
        expect(
            r["predicted_collisions"]
                .as_array()
                .is_some_and(|c| !c.is_empty()),
            "R-BILP's sequence (it collides when simultaneous)",
        );
    } else if algorithm == "cr-bilp" {
        expect(
            candidates >= 2,
            "CR-BILP iterated (seed 3 collides under R-BILP)",
        );
        expect(
            r["colliding_candidates"].as_u64() >= Some(1),
            "a colliding candidate",
        );
        expect(
            r["colliding_candidates"]
                .as_u64()
                .zip(r["collision_free_candidates"].as_u64())
                == Some((candidates - 1, 1)),
            "every candidate answered, the last one free",
        );
        expect(
            r["iterations"].as_u64() == Some(candidates),
            "the final sequence is the last candidate",
        );
    } else {
        expect(candidates == 0, "no CR-BILP candidates");
    }
    if bad.is_empty() {
        Ok(())
    } else {
        Err(format!(
            "{algorithm} + {strategy}: not {}: {r}",
            bad.join(", not ")
        ))
    }
}

fn every_strategy(algorithm: &str) {
    let mut failures = Vec::new();
    for strategy in STRATEGIES {
        let url = unique_url();
        let label = format!("{algorithm}-{strategy}");
        let mut procs = Processes::new(&format!("whole_cell-{label}"), &url);
        match run_cell(&mut procs, &label, algorithm, strategy) {
            Ok(r) => {
                eprintln!("{label}: {r}");
                if let Err(e) = check(algorithm, strategy, &r) {
                    failures.push(e);
                }
            }
            Err(e) => failures.push(format!("{label}: {e}")),
        }
    }
    assert!(failures.is_empty(), "{}", failures.join("\n\n"));
}

#[test]
fn bilp_every_strategy() {
    every_strategy("bilp");
}

/// BILP minimises straight-line distances and ignores reachability (the
/// paper's BILP). Seed 0's BILP sequence gives the left arm a piece it cannot
/// reach (`tma plan --seed 0 --algorithm bilp` says `valid: false`): the task
/// must fail before anything moves, naming the arm, the piece and why.
#[test]
fn bilp_unreachable_assignment_fails_before_anything_moves() {
    let url = unique_url();
    let mut procs = Processes::new("whole_cell-bilp-invalid", &url);
    let (code, r, stderr) =
        run_report(&mut procs, "bilp", "0", "bilp", "hybrid").unwrap_or_else(|e| panic!("{e}"));
    assert_ne!(code, Some(0), "{r}");
    let error = r["error"].as_str().unwrap_or_default();
    assert!(
        r["state"] == "failed"
            && error.contains("cannot plan the motion to the")
            && error.contains("of piece")
            && error.contains("unreachable"),
        "{r}\n{stderr}"
    );
    assert_eq!(r["pieces_placed"], 0, "{r}");
    assert!(r["executed_s"].is_null(), "nothing moved: {r}");
}

#[test]
fn r_bilp_every_strategy() {
    every_strategy("r-bilp");
}

#[test]
fn cr_bilp_every_strategy() {
    every_strategy("cr-bilp");
}

#[test]
fn bseq_every_strategy() {
    every_strategy("bseq");
}

#[test]
fn wseq_every_strategy() {
    every_strategy("wseq");
}

#[test]
fn rseq_every_strategy() {
    every_strategy("rseq");
}

/// The channels whose messages are few and all part of the task: lcm-spy
/// must count exactly what the Recorder counted (the high-rate status
/// channels only need to decode).
fn task_channel(c: &str) -> bool {
    [
        channels::TASK_REQUEST,
        channels::SEQUENCE,
        channels::SEQUENCE_FEEDBACK,
        channels::EXECUTION_PLAN,
        channels::TASK_STATUS,
    ]
    .contains(&c)
        || [
            "TMA_ESTIMATE",
            "TMA_PLAN",
            "ARM_TRAJECTORY_",
            "GRIPPER_COMMAND_",
        ]
        .iter()
        .any(|p| c.starts_with(p))
}

#[test]
fn lcm_spy_decodes_every_message_of_an_executed_run() {
    let url = unique_url();
    let bus = Recorder::start(&url);
    let mut procs = Processes::new("whole_cell-lcm_spy", &url);
    let spy = Command::new(root().join("scripts/lcm-spy"))
        .args(["--check", "60", "--lcm-url", &url])
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("scripts/lcm-spy runs");
    // lcm-spy builds its jar and starts Java first (a few seconds; the
    // exact counts below fail if it was not listening in time).
    std::thread::sleep(Duration::from_secs(15));
    let report = run_cell(&mut procs, "run", "cr-bilp", "hybrid").unwrap_or_else(|e| panic!("{e}"));
    check("cr-bilp", "hybrid", &report).unwrap_or_else(|e| panic!("{e}"));
    let mut spy = spy;
    assert!(
        matches!(spy.try_wait(), Ok(None)),
        "lcm-spy --check stopped listening before the run ended; give it more seconds"
    );
    let out = spy.wait_with_output().expect("lcm-spy --check finishes");
    assert!(
        out.status.success(),
        "lcm-spy --check: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    let stdout = String::from_utf8_lossy(&out.stdout);
    let rows: BTreeMap<&str, (&str, u64, u64)> = stdout
        .lines()
        .filter_map(|l| {
            let f: Vec<&str> = l.split('\t').collect();
            Some((
                *f.first()?,
                (*f.get(1)?, f.get(2)?.parse().ok()?, f.get(3)?.parse().ok()?),
            ))
        })
        .collect();

    let mut seen: BTreeMap<String, (&'static str, u64)> = BTreeMap::new();
    for r in bus.all().iter().filter(|r| r.channel != "LCM_SELF_TEST") {
        let ty = tma_lcmtypes::type_of(&r.data).map_or("?", |t| t.name);
        let e = seen.entry(r.channel.clone()).or_insert((ty, 0));
        assert_eq!(e.0, ty, "{}: two types on one channel", r.channel);
        e.1 += 1;
    }
    for needed in [
        channels::TASK_REQUEST,
        channels::SEQUENCE_FEEDBACK,
        channels::EXECUTION_PLAN,
        channels::CELL_STATE,
    ] {
        assert!(
            seen.contains_key(needed),
            "the run sent no {needed}: {seen:?}"
        );
    }
    for (channel, (ty, count)) in &seen {
        let (spy_ty, spy_count, undecodable) = rows
            .get(channel.as_str())
            .unwrap_or_else(|| panic!("lcm-spy saw nothing on {channel}:\n{stdout}"));
        assert_eq!(spy_ty, ty, "{channel}: lcm-spy's type");
        assert_eq!(
            *undecodable, 0,
            "{channel}: lcm-spy could not decode {undecodable} of {spy_count}"
        );
        if task_channel(channel) {
            assert_eq!(
                spy_count, count,
                "{channel}: lcm-spy's count vs the Recorder's"
            );
        }
    }
}
