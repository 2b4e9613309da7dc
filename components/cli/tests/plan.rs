//! `tma plan` as a user runs it: the built binary, its JSON and its errors.

use serde_json::Value;
use std::collections::HashMap;
use std::path::PathBuf;
use std::process::{Command, Output};

fn models() -> PathBuf {
    PathBuf::from(concat!(env!("CARGO_MANIFEST_DIR"), "/../../models"))
}

fn tma(args: &[&str]) -> Output {
    match Command::new(env!("CARGO_BIN_EXE_tma"))
        .arg("plan")
        .arg("--models")
        .arg(models())
        .args(args)
        .env("RUST_BACKTRACE", "0")
        .output()
    {
        Ok(o) => o,
        Err(e) => panic!("cannot run tma: {e}"),
    }
}

fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

/// Runs `tma plan … --json`, expects success, returns the JSON.
fn plan_json(args: &[&str]) -> Value {
    let o = tma(&[args, &["--json"]].concat());
    assert!(
        o.status.success(),
        "tma plan {args:?} failed: {}",
        stderr(&o)
    );
    match serde_json::from_slice(&o.stdout) {
        Ok(v) => v,
        Err(e) => panic!(
            "tma plan {args:?}: not JSON ({e}): {}",
            String::from_utf8_lossy(&o.stdout)
        ),
    }
}

fn num(v: &Value, what: &str) -> f64 {
    v.as_f64()
        .unwrap_or_else(|| panic!("{what} is not a number: {v}"))
}

fn temp_file(name: &str, text: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("tma-plan-test-{}", std::process::id()));
    if let Err(e) = std::fs::create_dir_all(&dir) {
        panic!("{e}");
    }
    let path = dir.join(name);
    if let Err(e) = std::fs::write(&path, text) {
        panic!("{e}");
    }
    path
}

/// [`assert_consistent_n`] for the default four pieces.
fn assert_consistent(j: &Value) {
    assert_consistent_n(j, 4);
}

/// `n` pieces, every one once; rounds are the r-th piece of every arm; totals add up.
fn assert_consistent_n(j: &Value, n: usize) {
    let pieces: Vec<&str> = j["pieces"]
        .as_array()
        .map(|a| a.iter().filter_map(|p| p["id"].as_str()).collect())
        .unwrap_or_default();
    assert_eq!(pieces.len(), n, "{j}");
    let arms = j["sequence"].as_array().cloned().unwrap_or_default();
    assert_eq!(arms.len(), 2, "{j}");
    let mut seen: HashMap<&str, usize> = HashMap::new();
    let orders: Vec<Vec<&str>> = arms
        .iter()
        .map(|a| {
            a["pieces"]
                .as_array()
                .map(|p| p.iter().filter_map(Value::as_str).collect())
                .unwrap_or_default()
        })
        .collect();
    for p in orders.iter().flatten() {
        *seen.entry(p).or_default() += 1;
    }
    for p in &pieces {
        assert_eq!(seen.get(p), Some(&1), "piece {p} not exactly once: {j}");
    }
    assert_eq!(seen.len(), pieces.len());
    let rounds = j["rounds"].as_array().cloned().unwrap_or_default();
    assert_eq!(rounds.len(), orders.iter().map(Vec::len).max().unwrap_or(0));
    for (r, round) in rounds.iter().enumerate() {
        for t in round["tasks"].as_array().cloned().unwrap_or_default() {
            let k = arms.iter().position(|a| a["arm"] == t["arm"]);
            let Some(k) = k else {
                panic!("round {r} names an unknown arm: {t}")
            };
            assert_eq!(
                t["piece"].as_str(),
                orders[k].get(r).copied(),
                "round {r}: {j}"
            );
        }
    }
    let total: f64 = arms.iter().map(|a| num(&a["time_s"], "arm time")).sum();
    assert!(
        (total - num(&j["estimated_total_s"], "total")).abs() < 1e-6,
        "{j}"
    );
    let makespan: f64 = rounds.iter().map(|r| num(&r["time_s"], "round time")).sum();
    assert!(
        (makespan - num(&j["makespan_s"], "makespan")).abs() < 1e-6,
        "{j}"
    );
    assert!(num(&j["timings"]["sequence_ms"], "sequence_ms") > 0.0);
    assert!(num(&j["timings"]["collision_check_ms"], "collision_check_ms") >= 0.0);
}

#[test]
fn rbilp_json_has_every_field_and_a_consistent_sequence() {
    let j = plan_json(&["--seed", "3", "--algorithm", "r-bilp"]);
    assert_eq!(j["algorithm"], "r-bilp");
    assert_eq!(j["objective"], "total");
    assert_eq!(j["iterations"], 1);
    assert_eq!(j["valid"], true);
    assert!(j["collision_free"].is_null(), "not checked: {j}");
    assert!(j["timings"]["gmp_ms"].is_null());
    assert!(j["strategy"].is_null() && j["execution"].is_null());
    assert_consistent(&j);
    // --check verifies the same sequence.
    let c = plan_json(&["--seed", "3", "--algorithm", "r-bilp", "--check"]);
    assert!(c["collision_free"].is_boolean(), "{c}");
    assert_eq!(c["sequence"], j["sequence"]);
}

#[test]
fn bseq_is_the_rbilp_optimum_and_wseq_rseq_are_no_better() {
    let total = |a: &str| {
        let j = plan_json(&["--seed", "5", "--algorithm", a]);
        assert_consistent(&j);
        num(&j["estimated_total_s"], "total")
    };
    let (r, b, w, x) = (total("r-bilp"), total("bseq"), total("wseq"), total("rseq"));
    assert!((r - b).abs() < 1e-6, "R-BILP {r} vs BSEQ {b}");
    assert!(
        w >= r - 1e-9 && x >= r - 1e-9 && x <= w + 1e-9,
        "{r} {w} {x}"
    );
    let j = plan_json(&["--seed", "5", "--algorithm", "bseq"]);
    assert!(
        j["feasible_sequences"].as_u64().is_some_and(|n| n >= 2),
        "{j}"
    );
}

#[test]
fn makespan_objective_never_has_a_longer_makespan() {
    for seed in ["1", "2"] {
        let t = plan_json(&["--seed", seed, "--algorithm", "r-bilp"]);
        let m = plan_json(&[
            "--seed",
            seed,
            "--algorithm",
            "r-bilp",
            "--objective",
            "makespan",
        ]);
        assert_eq!(m["objective"], "makespan");
        assert_consistent(&m);
        assert!(num(&m["makespan_s"], "m") <= num(&t["makespan_s"], "t") + 1e-6);
        assert!(num(&m["estimated_total_s"], "m") >= num(&t["estimated_total_s"], "t") - 1e-6);
    }
}

#[test]
fn crbilp_with_a_strategy_plans_a_verified_execution() {
    for (seed, strategy) in [("3", "hybrid"), ("4", "parallel"), ("6", "coordinated")] {
        let j = plan_json(&[
            "--seed",
            seed,
            "--algorithm",
            "cr-bilp",
            "--strategy",
            strategy,
        ]);
        assert_consistent(&j);
        assert_eq!(j["strategy"], strategy);
        assert_eq!(j["safe_point"].is_string(), strategy == "hybrid", "{j}");
        let iterations = j["iterations"].as_u64().unwrap_or(0);
        // Every colliding candidate reports at least one conflict.
        let cuts = j["collisions"].as_array().map_or(0, Vec::len) as u64;
        let predicted = j["predicted_collisions"]
            .as_array()
            .cloned()
            .unwrap_or_default();
        match j["collision_free"].as_bool() {
            // The strategy plans the very rounds CR-BILP verified.
            Some(true) => {
                assert!(iterations >= 1 && cuts + 1 >= iterations, "{j}");
                assert_eq!(cuts == 0, iterations == 1, "{j}");
                assert!(predicted.is_empty(), "{j}");
            }
            Some(false) => {
                assert!(cuts >= iterations, "{j}");
                assert!(!predicted.is_empty(), "{j}");
            }
            None => panic!("CR-BILP left collision_free null: {j}"),
        }
        for p in &predicted {
            assert!(p["resolved"]["how"].is_string(), "{p}");
        }
        let exec = &j["execution"];
        let makespan = num(&exec["makespan_s"], "execution makespan");
        // Rounds cannot be faster than their longest arm.
        assert!(makespan >= num(&j["makespan_s"], "makespan") - 1e-6, "{j}");
        assert!(num(&exec["closest_m"], "closest") > 0.0);
        for arm in exec["arms"].as_array().cloned().unwrap_or_default() {
            let mut t = 0.0;
            for s in arm["segments"].as_array().cloned().unwrap_or_default() {
                let (a, b) = (num(&s["start_s"], "start"), num(&s["end_s"], "end"));
                assert!(a >= t - 1e-9 && b >= a && b <= makespan + 1e-9, "{arm}");
                t = b;
            }
        }
        assert!(num(&j["timings"]["gmp_ms"], "gmp_ms") > 0.0);
        assert!(j["error"].is_null());
    }
}

#[test]
fn human_summary_names_the_algorithm_and_both_arms() {
    let o = tma(&[
        "--seed",
        "2",
        "--algorithm",
        "rseq",
        "--strategy",
        "sequential",
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let text = String::from_utf8_lossy(&o.stdout);
    assert!(text.starts_with("rseq (total objective)"), "{text}");
    assert!(
        text.contains("left") && text.contains("right") && text.contains("sequential execution"),
        "{text}"
    );
}

#[test]
fn a_bad_scenario_file_names_the_file_and_the_field() {
    let path = temp_file(
        "no_yaw.json",
        r#"{"pieces":[{"id":"red","pick":{"x":0.1,"y":0.05},"place":{"x":-0.1,"y":0.4,"yaw":0.0}}]}"#,
    );
    let o = tma(&[
        "--scenario",
        &path.to_string_lossy(),
        "--algorithm",
        "r-bilp",
    ]);
    let e = stderr(&o);
    assert!(!o.status.success());
    assert!(e.contains("no_yaw.json") && e.contains("`yaw`"), "{e}");
    assert!(o.stdout.is_empty());
}

#[test]
fn an_unreachable_piece_is_an_error_except_for_bilp_which_flags_it() {
    let path = temp_file(
        "far.json",
        r#"{"pieces":[{"id":"red","pick":{"x":-0.5,"y":0.0,"yaw":0.0},"place":{"x":-0.1,"y":0.4,"yaw":0.0}},
                     {"id":"green","pick":{"x":0.0,"y":0.1,"yaw":0.0},"place":{"x":0.1,"y":0.4,"yaw":0.0}}]}"#,
    );
    let file = path.to_string_lossy().into_owned();
    let o = tma(&["--scenario", &file, "--algorithm", "r-bilp"]);
    let e = stderr(&o);
    assert!(!o.status.success());
    assert!(e.contains("`red`") && e.contains("out of reach"), "{e}");
    let j = plan_json(&["--scenario", &file, "--algorithm", "bilp"]);
    assert_eq!(j["valid"], false, "{j}");
    let unreachable = j["unreachable"].as_array().cloned().unwrap_or_default();
    assert!(unreachable.iter().any(|u| u[1] == "red"), "{j}");
    // Asking to execute it fails, with the reason, after the JSON.
    let o = tma(&[
        "--scenario",
        &file,
        "--algorithm",
        "bilp",
        "--strategy",
        "hybrid",
    ]);
    assert!(!o.status.success());
    assert!(stderr(&o).contains("cannot handle `red`"), "{}", stderr(&o));
}

#[test]
fn unknown_flag_values_are_refused_with_the_choices() {
    let o = tma(&["--seed", "1", "--algorithm", "milp"]);
    assert!(!o.status.success());
    assert!(
        stderr(&o).contains("unknown algorithm `milp`"),
        "{}",
        stderr(&o)
    );
    let o = tma(&["--seed", "1", "--algorithm", "bseq", "--strategy", "fast"]);
    assert!(!o.status.success());
    assert!(
        stderr(&o).contains("unknown strategy `fast`"),
        "{}",
        stderr(&o)
    );
}

#[test]
fn random_tasks_of_twelve_pieces_are_planned_with_ids_p5_on() {
    let j = plan_json(&["--pieces", "12", "--seed", "2", "--algorithm", "r-bilp"]);
    assert_consistent_n(&j, 12);
    let ids: Vec<&str> = j["pieces"]
        .as_array()
        .map(|a| a.iter().filter_map(|p| p["id"].as_str()).collect())
        .unwrap_or_default();
    assert_eq!(&ids[..5], ["red", "green", "blue", "yellow", "p5"], "{j}");
    assert_eq!(ids[11], "p12", "{j}");
}

#[test]
fn the_committed_eight_piece_task_is_planned_by_its_own_ids() {
    let file = models().join("scenarios/pieces-8.json");
    let j = plan_json(&[
        "--scenario",
        &file.to_string_lossy(),
        "--algorithm",
        "r-bilp",
    ]);
    assert_consistent_n(&j, 8);
    assert!(j["pieces"][0]["id"] == "bolt-1", "{j}");
}

#[test]
fn a_task_with_three_bad_pieces_names_all_three_and_plans_nothing() {
    let path = temp_file(
        "three_bad.json",
        r#"{"pieces":[{"id":"a","pick":{"x":-0.05,"y":0.0,"yaw":0.0},"place":{"x":-0.05,"y":0.3,"yaw":0.0}},
                     {"id":"b","pick":{"x":-0.06,"y":0.01,"yaw":0.0},"place":{"x":0.05,"y":-0.3,"yaw":0.0}},
                     {"id":"c","pick":{"x":0.1,"y":0.1,"yaw":0.0},"place":{"x":0.95,"y":0.0,"yaw":0.0}},
                     {"id":"d","pick":{"x":12.0,"y":-0.1,"yaw":0.0},"place":{"x":0.1,"y":0.4,"yaw":0.0}}]}"#,
    );
    let o = tma(&["--scenario", &path.to_string_lossy(), "--algorithm", "bilp"]);
    let e = stderr(&o);
    assert!(!o.status.success());
    assert!(
        o.stdout.is_empty(),
        "{}",
        String::from_utf8_lossy(&o.stdout)
    );
    for needle in [
        "three_bad.json",
        "3 problems",
        "pieces[0] `a` and pieces[1] `b` overlap at pick",
        "pieces[2] `c`: place (0.950, 0.000)",
        "off the table",
        "pieces[3] `d`: `pick.x` = 12 m is beyond ±10 m",
    ] {
        assert!(e.contains(needle), "{needle:?} missing in\n{e}");
    }
}

#[test]
fn the_balance_rule_is_an_option_and_off_widens_the_space() {
    let (mut wider, mut better) = (0, 0);
    for seed in ["0", "1", "2", "3"] {
        let count = |balance: &str| {
            let j = plan_json(&["--seed", seed, "--algorithm", "bseq", "--balance", balance]);
            (
                j["feasible_sequences"].as_u64().unwrap_or(0),
                num(&j["estimated_total_s"], "estimated_total_s"),
            )
        };
        let ((auto, auto_s), (off, off_s)) = (count("auto"), count("off"));
        assert!(
            auto > 0 && off >= auto,
            "seed {seed}: {auto} capped, {off} uncapped"
        );
        assert!(
            off_s <= auto_s + 1e-9,
            "seed {seed}: a wider space cannot be worse"
        );
        wider += usize::from(off > auto);
        better += usize::from(off_s < auto_s - 1e-9);
    }
    assert!(wider >= 1 && better >= 1, "no seed where the cap mattered");
    let bad = tma(&["--seed", "0", "--algorithm", "r-bilp", "--balance", "half"]);
    assert!(!bad.status.success());
    assert!(
        stderr(&bad).contains("--balance") && stderr(&bad).contains("expected auto"),
        "{}",
        stderr(&bad)
    );
}
