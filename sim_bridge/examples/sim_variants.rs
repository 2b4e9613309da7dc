//! `mj_step` and `sim_step` (see `tma_sim_bridge::bench`) of variants of the cell
//! MJCF, measured interleaved in one run so that they share the machine's load.
//!
//! `cargo run --release -p tma-sim-bridge --example sim_variants -- [NAME=FILE ...]`
//!
//! Variants: `cell` (the committed `models/cell.xml`), each of its speed
//! settings undone by a text edit (`implicit`: `integrator="implicit"`,
//! `dense`: dense Jacobians, `base contact`: without the link0–link1
//! excludes), and every `NAME=FILE` given (e.g. an older `cell.xml` from git).
//! Prints median and p10 of each per step, and their difference (what `CellSim` adds).

use std::time::Instant;

use tma_bench::Bench;
use tma_sim_bridge::bench::{cell_mjcf_path, mj_step_bench, step_bench};
use tma_sim_bridge::mujoco::Model;
use tma_sim_bridge::physics::{ArmSpec, CellSim, SimOptions};

fn variants(cell: &str) -> Vec<(String, String)> {
    let undo = |from: &str, to: &str| cell.replace(from, to);
    let mut v = vec![
        ("cell".to_string(), cell.to_string()),
        (
            "implicit".into(),
            undo("integrator=\"Euler\"", "integrator=\"implicit\""),
        ),
        ("dense".into(), undo(" jacobian=\"sparse\"", "")),
        (
            "base contact".into(),
            cell.lines()
                .filter(|l| !(l.contains("<exclude") && l.contains("_link0\"")))
                .collect::<Vec<_>>()
                .join("\n"),
        ),
    ];
    for arg in std::env::args().skip(1) {
        let Some((name, file)) = arg.split_once('=') else {
            eprintln!("argument {arg:?}: expected NAME=FILE");
            std::process::exit(2);
        };
        match std::fs::read_to_string(file) {
            Ok(text) => v.push((name.to_string(), text)),
            Err(e) => {
                eprintln!("{file}: {e}");
                std::process::exit(2);
            }
        }
    }
    v
}

fn cell(xml: &str) -> Result<CellSim, String> {
    let specs = [ArmSpec::standard("left"), ArmSpec::standard("right")];
    let model = Model::from_xml_str(xml).map_err(|e| e.to_string())?;
    CellSim::new(model, &specs, SimOptions::default()).map_err(|e| e.to_string())
}

fn quantile(sorted: &[f64], q: f64) -> f64 {
    sorted[((sorted.len() - 1) as f64 * q).round() as usize]
}

fn main() {
    let path = cell_mjcf_path();
    let text = match std::fs::read_to_string(&path) {
        Ok(t) => t,
        Err(e) => {
            eprintln!("{}: {e}", path.display());
            std::process::exit(1);
        }
    };
    struct Row {
        name: String,
        raw: (Bench, Vec<f64>),
        sim: (Bench, Vec<f64>),
    }
    let mut rows = Vec::new();
    for (name, xml) in variants(&text) {
        match (cell(&xml), cell(&xml)) {
            (Ok(a), Ok(b)) => rows.push(Row {
                name,
                raw: (mj_step_bench(a), Vec::new()),
                sim: (step_bench(b), Vec::new()),
            }),
            (Err(e), _) | (_, Err(e)) => {
                eprintln!("variant {name}: {e}");
                std::process::exit(1);
            }
        }
    }
    // Rounds of 100 steps per variant and kind, 4 simulated seconds in all.
    let (rounds, chunk) = (20, 100);
    for _ in 0..rounds {
        for row in &mut rows {
            for (bench, samples) in [&mut row.raw, &mut row.sim] {
                for _ in 0..chunk {
                    let t = Instant::now();
                    (bench.run)();
                    samples.push(t.elapsed().as_secs_f64() * 1e6);
                }
            }
        }
    }
    println!(
        "{:<14} {:>10} {:>10} {:>10} {:>10} {:>10}",
        "variant", "mj_step", "p10", "sim_step", "p10", "sim−mj"
    );
    for row in &rows {
        let (mut r, mut s) = (row.raw.1.clone(), row.sim.1.clone());
        r.sort_by(f64::total_cmp);
        s.sort_by(f64::total_cmp);
        let (rm, sm) = (quantile(&r, 0.5), quantile(&s, 0.5));
        println!(
            "{:<14} {:>8.1}µs {:>8.1}µs {:>8.1}µs {:>8.1}µs {:>8.1}µs",
            row.name,
            rm,
            quantile(&r, 0.1),
            sm,
            quantile(&s, 0.1),
            sm - rm
        );
    }
}
