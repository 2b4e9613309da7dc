//! Runs this crate's benchmarks and prints medians (the same registry `tma bench` gathers):
//! `cargo run --release -p tma-global-motion-planner --example bench [NAME…]`.

fn main() {
    let only: Vec<String> = std::env::args().skip(1).collect();
    let mut failed = 0;
    for mut b in tma_global_motion_planner::benches() {
        if !only.is_empty() && !only.iter().any(|n| n == b.name) {
            continue;
        }
        if let Err(e) = b.check() {
            eprintln!("{e}");
            failed += 1;
            continue;
        }
        let m = tma_bench::measure(&mut b, tma_bench::Budget::default());
        println!(
            "{:28} median {:9.1} µs  p10 {:9.1}  p90 {:9.1}  ({} runs)  {}",
            m.name, m.median_us, m.p10_us, m.p90_us, m.runs, m.what
        );
    }
    if failed > 0 {
        std::process::exit(1);
    }
}
