//! Mean makespan per strategy over seeded random 4-piece tasks.
//!
//! `cargo run --release -p tma-global-motion-planner --example compare [SEEDS]`
use std::time::Instant;
use tma_global_motion_planner::*;

fn main() {
    let seeds: u64 = std::env::args()
        .nth(1)
        .and_then(|s| s.parse().ok())
        .unwrap_or(100);
    let cell = match tma_cell::Cell::load(concat!(env!("CARGO_MANIFEST_DIR"), "/../../models")) {
        Ok(c) => c,
        Err(e) => return eprintln!("cannot load the cell: {e}"),
    };
    let planner = SimplePlanner::new(&cell);
    let opts = StrategyOptions::default();
    let mut sums = [0.0f64; 4];
    let mut ms = [0.0f64; 4];
    let mut ok = [0usize; 4];
    let mut colliding = 0;
    let mut n = 0;
    for seed in 0..seeds {
        let sharing = if std::env::args().nth(2).as_deref() == Some("random") {
            scenario::Sharing::Random
        } else {
            scenario::Sharing::Nearest
        };
        let Some(seq) = scenario::sequence(&cell, 4, seed, sharing) else {
            continue;
        };
        let Ok(rounds) = plan_rounds(&cell, &seq, &planner) else {
            continue;
        };
        n += 1;
        if !verify_rounds(&cell, &rounds).is_free() {
            colliding += 1;
        }
        let mut row = Vec::new();
        for (k, s) in Strategy::ALL.into_iter().enumerate() {
            let t = Instant::now();
            match plan_strategy(&cell, &planner, &rounds, s, &opts) {
                Ok(p) => {
                    ok[k] += 1;
                    sums[k] += p.makespan_s();
                    ms[k] += t.elapsed().as_secs_f64() * 1e3;
                    row.push(format!("{:.1}", p.makespan_s()));
                }
                Err(e) => {
                    row.push("ERR".into());
                    eprintln!("seed {seed} {}: {e}", s.name());
                }
            }
        }
        println!("seed {seed}: {}", row.join(" "));
    }
    println!("{n} tasks, {colliding} collide when run simultaneously");
    for (k, s) in Strategy::ALL.into_iter().enumerate() {
        let c = ok[k].max(1) as f64;
        println!(
            "{:12} planned {}/{n}  mean makespan {:.2} s  mean GMP time {:.1} ms",
            s.name(),
            ok[k],
            sums[k] / c,
            ms[k] / c
        );
    }
}
