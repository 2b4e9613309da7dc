//! `tma experiment` as a user runs it: the built binary on a few
//! configurations, and what it writes.

use std::path::PathBuf;
use std::process::Command;

#[test]
fn a_small_experiment_writes_the_csv_tables_and_figures() {
    let out = std::env::temp_dir().join(format!("tma-experiment-test-{}", std::process::id()));
    let models = PathBuf::from(concat!(env!("CARGO_MANIFEST_DIR"), "/../../models"));
    let o = Command::new(env!("CARGO_BIN_EXE_tma"))
        .args([
            "experiment",
            "--configs",
            "2",
            "--seed",
            "7",
            "--strategies",
            "sequential,async",
        ])
        .arg("--models")
        .arg(&models)
        .arg("--out")
        .arg(&out)
        .output();
    let o = o.unwrap_or_else(|e| panic!("cannot run tma: {e}"));
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let csv = std::fs::read_to_string(out.join("results.csv")).unwrap_or_default();
    let mut lines = csv.lines();
    let header: Vec<&str> = lines.next().unwrap_or_default().split(',').collect();
    assert_eq!(header[0], "config");
    let rows: Vec<Vec<&str>> = lines.map(|l| l.split(',').collect()).collect();
    // 12 variants (the capped ones too: the default space is uncapped) × 2
    // strategies per configuration, fewer only where BILP is invalid (one row then).
    for c in ["0", "1"] {
        let n = rows.iter().filter(|r| r[0] == c).count();
        assert!((23..=24).contains(&n), "configuration {c}: {n} rows\n{csv}");
    }
    let col = |name: &str| header.iter().position(|h| *h == name).unwrap_or(usize::MAX);
    let (alg, strat, exec) = (
        col("algorithm"),
        col("strategy"),
        col("executed_makespan_s"),
    );
    for r in rows
        .iter()
        .filter(|r| r[alg] == "r-bilp" && !r[strat].is_empty())
    {
        let t: f64 = r[exec].parse().unwrap_or(f64::NAN);
        assert!(t > 10.0, "R-BILP {} executed in {t} s", r[strat]);
        assert!(
            !r[col("collision_free")].is_empty(),
            "R-BILP is checked: {r:?}"
        );
    }
    // The interference-free limit is filled in, and no execution is far below it.
    for r in rows
        .iter()
        .filter(|r| r[alg] == "r-bilp" && !r[strat].is_empty())
    {
        let bound: f64 = r[col("async_bound_s")].parse().unwrap_or(f64::NAN);
        let t: f64 = r[exec].parse().unwrap_or(f64::NAN);
        assert!(bound > 10.0, "limit {bound} s: {r:?}");
        assert!(t > 0.9 * bound, "{} {t} s vs limit {bound} s", r[strat]);
    }
    let tables = std::fs::read_to_string(out.join("tables.md")).unwrap_or_default();
    for t in [
        "Table 1",
        "Section 4.2",
        "Table 2",
        "Table 3",
        "Table 4",
        "Calibration",
        "The asynchronous limit",
    ] {
        assert!(tables.contains(t), "{t} missing:\n{tables}");
    }
    for f in [
        "figure7_sequential.svg",
        "figure7_sequential.png",
        "figure11_async.png",
    ] {
        let bytes = std::fs::read(out.join("figures").join(f)).unwrap_or_default();
        assert!(bytes.len() > 500, "{f}: {} bytes", bytes.len());
    }
    let _ = std::fs::remove_dir_all(&out);
}
