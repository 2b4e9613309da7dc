//! `tma bench`: the one entry point for every benchmark of the project.

use std::time::Duration;
use tma_bench::{measure, Bench, Budget};

/// Flags of `tma bench`.
#[derive(clap::Args)]
pub struct Args {
    /// One JSON object per line: {"name", "median_us", "runs", "p10_us", "p90_us"}
    #[arg(long)]
    json: bool,
    /// List the benchmarks without running them
    #[arg(long)]
    list: bool,
    /// Measuring time per benchmark, ms
    #[arg(long, default_value_t = 1500)]
    time_ms: u64,
    /// Benchmarks to run: exact names, or prefixes ending in `*` [default: all]
    names: Vec<String>,
}

/// Every crate's benchmarks.
fn all() -> Vec<Bench> {
    let mut v = Vec::new();
    v.extend(tma_bus::benches::benches());
    v.extend(tma_cell::benches());
    v.extend(tma_sim_bridge::benches());
    v.extend(tma_motion_planner::benches());
    v.extend(tma_task_planner::benches());
    v.extend(tma_global_motion_planner::benches());
    v.extend(crate::pipeline::benches::benches());
    v.extend(crate::experiment::mujoco_bench::benches());
    v.extend(crate::experiment::safe_point_study::benches());
    v
}

fn selected(name: &str, patterns: &[String]) -> bool {
    patterns.is_empty()
        || patterns.iter().any(|p| match p.strip_suffix('*') {
            Some(prefix) => name.starts_with(prefix),
            None => name == p,
        })
}

/// Runs the selected benchmarks and prints the table (or JSON lines).
pub fn run(args: Args) -> anyhow::Result<()> {
    let mut benches: Vec<Bench> = all()
        .into_iter()
        .filter(|b| selected(b.name, &args.names))
        .collect();
    if let Some(p) = args.names.iter().find(|p| !benches_match(&benches, p)) {
        anyhow::bail!("no benchmark named {p:?}; `tma bench --list` shows them");
    }
    // A benchmark whose set-up failed is named on stderr, the others still run,
    // and the command fails at the end.
    let failed: Vec<tma_bench::SetupError> =
        benches.iter().filter_map(|b| b.check().err()).collect();
    for e in &failed {
        eprintln!("tma bench: {e}");
    }
    let failure = || {
        let names: Vec<&str> = failed.iter().map(|e| e.name).collect();
        anyhow::anyhow!(
            "{} benchmark(s) could not be set up: {}",
            failed.len(),
            names.join(", ")
        )
    };
    if args.list {
        for b in &benches {
            println!("{:<32} {}", b.name, b.what);
        }
        return if failed.is_empty() {
            Ok(())
        } else {
            Err(failure())
        };
    }
    let budget = Budget {
        time: Duration::from_millis(args.time_ms),
        ..Budget::default()
    };
    if !args.json {
        println!(
            "{:<32} {:>12} {:>12} {:>12} {:>9}  what",
            "name", "median µs", "p10 µs", "p90 µs", "runs"
        );
    }
    for b in benches.iter_mut().filter(|b| b.check().is_ok()) {
        let m = measure(b, budget);
        if args.json {
            println!(
                "{}",
                serde_json::json!({"name": m.name, "median_us": m.median_us, "runs": m.runs, "p10_us": m.p10_us, "p90_us": m.p90_us})
            );
        } else {
            println!(
                "{:<32} {:>12.3} {:>12.3} {:>12.3} {:>9}  {}",
                m.name, m.median_us, m.p10_us, m.p90_us, m.runs, m.what
            );
        }
    }
    if failed.is_empty() {
        Ok(())
    } else {
        Err(failure())
    }
}

fn benches_match(benches: &[Bench], pattern: &str) -> bool {
    benches
        .iter()
        .any(|b| selected(b.name, std::slice::from_ref(&pattern.to_string())))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn selection_by_exact_name_and_prefix() {
        let p = vec!["fk".to_string(), "safe_point_*".to_string()];
        assert!(selected("fk", &p));
        assert!(!selected("fk_all", &p));
        assert!(selected("safe_point_binary", &p));
        assert!(selected("anything", &[]));
    }

    #[test]
    fn every_benchmark_name_is_unique() {
        let mut names: Vec<_> = all().iter().map(|b| b.name).collect();
        let n = names.len();
        names.sort();
        names.dedup();
        assert_eq!(names.len(), n);
    }
}
