//! Runs the task planner's benchmarks alone and prints their medians:
//! `cargo run --release -p tma-task-planner --example bench [NAME...]`
//! (`tma bench` runs them with every other crate's). A benchmark whose
//! set-up failed is named on stderr and makes the run fail, as in `tma bench`.

fn main() {
    let filter: Vec<String> = std::env::args().skip(1).collect();
    println!(
        "{:<14} {:>12} {:>12} {:>12} {:>8}  what",
        "name", "median_us", "p10_us", "p90_us", "runs"
    );
    let mut failed = 0;
    for mut b in tma_task_planner::benches() {
        if !filter.is_empty() && !filter.iter().any(|f| b.name.contains(f.as_str())) {
            continue;
        }
        if let Err(e) = b.check() {
            eprintln!("{e}");
            failed += 1;
            continue;
        }
        let m = tma_bench::measure(&mut b, tma_bench::Budget::default());
        println!(
            "{:<14} {:>12.1} {:>12.1} {:>12.1} {:>8}  {}",
            m.name, m.median_us, m.p10_us, m.p90_us, m.runs, m.what
        );
    }
    if failed > 0 {
        eprintln!("{failed} benchmark(s) could not be set up");
        std::process::exit(1);
    }
}
