//! Runs this crate's benchmarks and prints their medians (what `tma bench`
//! does for every crate): `cargo run --release -p tma-motion-planner --example bench`.

fn main() {
    for mut b in tma_motion_planner::benches() {
        let m = tma_bench::measure(&mut b, tma_bench::Budget::default());
        println!(
            "{:<20} median {:>9.1} µs  p10 {:>9.1}  p90 {:>9.1}  runs {:>6}  {}",
            m.name, m.median_us, m.p10_us, m.p90_us, m.runs, m.what
        );
    }
}
