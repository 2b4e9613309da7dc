//! Runs the task planner's benchmarks and prints their medians, until
//! `tma bench` gathers them: `cargo run --release -p tma-task-planner --example bench [NAME...]`.

fn main() {
    let filter: Vec<String> = std::env::args().skip(1).collect();
    println!(
        "{:<14} {:>12} {:>12} {:>12} {:>8}  what",
        "name", "median_us", "p10_us", "p90_us", "runs"
    );
    for mut b in tma_task_planner::benches() {
        if !filter.is_empty() && !filter.iter().any(|f| b.name.contains(f.as_str())) {
            continue;
        }
        let m = tma_bench::measure(&mut b, tma_bench::Budget::default());
        println!(
            "{:<14} {:>12.1} {:>12.1} {:>12.1} {:>8}  {}",
            m.name, m.median_us, m.p10_us, m.p90_us, m.runs, m.what
        );
    }
}
