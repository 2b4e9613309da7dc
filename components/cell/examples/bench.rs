//! Prints the medians of this crate's benchmarks (what `tma bench` shows):
//! `cargo run --release -p tma-cell --example bench`.

fn main() {
    for mut b in tma_cell::benches() {
        let m = tma_bench::measure(&mut b, tma_bench::Budget::default());
        println!(
            "{:<24} median {:>10.3} µs  (p10 {:.3}, p90 {:.3}, {} runs)  {}",
            m.name, m.median_us, m.p10_us, m.p90_us, m.runs, m.what
        );
    }
}
