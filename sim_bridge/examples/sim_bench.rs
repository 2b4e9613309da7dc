//! Prints this crate's benchmark medians and the realtime factors: of the physics
//! (`dt / sim_step`) and of the bridge (`1e6 / sim_realtime_factor`).
//!
//! `cargo run --release -p tma-sim-bridge --example sim_bench` (`tma bench`
//! runs the same benchmarks among the project's, without the factors); the
//! cell is built from `$TMA_MODELS` (default `models/`) as the bridge starts.

use tma_bench::{measure, Budget};
use tma_sim_bridge::bench::{
    benches, default_cell, models_dir, realtime_factor, realtime_factor_of_median,
};

fn main() {
    let dt = match default_cell(&models_dir()) {
        Ok(sim) => sim.timestep(),
        Err(e) => {
            eprintln!("{e}");
            std::process::exit(1);
        }
    };
    for mut b in benches() {
        if let Err(e) = b.check() {
            eprintln!("{e}");
            std::process::exit(1);
        }
        let m = measure(&mut b, Budget::default());
        println!(
            "{:<22} median {:>8.1} µs  p10 {:>8.1}  p90 {:>8.1}  ({} runs)  {}",
            m.name, m.median_us, m.p10_us, m.p90_us, m.runs, m.what
        );
        if m.name == "sim_step" {
            println!(
                "{:<22} {:>8.1} x real time at dt = {dt} s (dt / sim_step median)",
                "  physics alone",
                realtime_factor(dt, m.median_us)
            );
        }
        if m.name == "sim_realtime_factor" {
            println!(
                "{:<22} {:>8.1} x real time (1e6 / median: the bridge with its messages)",
                "  bridge",
                realtime_factor_of_median(m.median_us)
            );
        }
    }
}
