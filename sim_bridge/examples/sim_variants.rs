//! `mj_step` and `sim_step` (see `tma_sim_bridge::bench`) of variants of the cell
//! MJCF, measured interleaved in one run so that they share the machine's load.
//!
//! `cargo run --release -p tma-sim-bridge --example sim_variants -- [NAME=FILE ...]`
//!
//! Variants: `cell` (the MJCF the bridge generates at start from the cell
//! file in `$TMA_MODELS`, default `models/`, and its default task), each of its speed
//! settings undone: `newton` (`CellSim` always with Newton), `awake` (without
//! sleeping pieces, as `mj_step` always is), `no culling` (MuJoCo's full
//! collision pass every step), `reference` (the model of before issue #15:
//! 2 ms, servo damping explicit; no run-time speed-up), `implicit`
//! (`integrator="implicit"`), `dense` (dense Jacobians), `base contact`
//! (without the link0–link1 excludes); and every `NAME=FILE` given (e.g. an
//! MJCF written by an older `tma model mjcf`), with neither run-time speed-up of `CellSim`.
//! Prints, per variant, `mj_step`, `sim_step` and `sim_realtime_factor` (one
//! simulated second of the bridge): wall median and p10, and the median of
//! the thread's CPU time (the load-independent number for the long runs); and
//! the worst joint tracking error (rad, any joint of either arm, every step)
//! while both arms run a planned pick-and-place round (`Cell::simple_round`)
//! at once.

use std::time::Instant;

use tma_bench::Bench;
use tma_cell::mjcf::MjcfOptions;
use tma_cell::simple_round::PlanarPose;
use tma_cell::Cell;
use tma_sim_bridge::bench::{
    cell_mjcf, default_task, mj_step_bench, models_dir, realtime_bench, step_bench,
};
use tma_sim_bridge::mujoco::Model;
use tma_sim_bridge::physics::{ArmSpec, ArmTrajectory, CellSim, SimOptions};

/// `CellSim` as it runs: with sleeping pieces and PGS when only limits are active.
fn fast() -> SimOptions {
    SimOptions::default()
}

/// `CellSim` without its run-time speed-ups.
fn plain() -> SimOptions {
    SimOptions {
        resting_pieces_sleep: false,
        pgs_without_contacts: false,
        cull_collisions: false,
        ..fast()
    }
}

/// `(name, MJCF text, CellSim options)`; `reference` is the MJCF of
/// `tma_cell::mjcf::MjcfOptions::reference`.
fn variants(cell: &str, reference: &str) -> Vec<(String, String, SimOptions)> {
    let undo = |from: &str, to: &str| cell.replace(from, to);
    let mut v = vec![
        ("cell".to_string(), cell.to_string(), fast()),
        (
            "newton".to_string(),
            cell.to_string(),
            SimOptions {
                pgs_without_contacts: false,
                ..fast()
            },
        ),
        (
            "awake".to_string(),
            cell.to_string(),
            SimOptions {
                resting_pieces_sleep: false,
                ..fast()
            },
        ),
        (
            "no culling".to_string(),
            cell.to_string(),
            SimOptions {
                cull_collisions: false,
                ..fast()
            },
        ),
        ("reference".to_string(), reference.to_string(), plain()),
        (
            "implicit".into(),
            undo("integrator=\"Euler\"", "integrator=\"implicit\""),
            fast(),
        ),
        ("dense".into(), undo(" jacobian=\"sparse\"", ""), fast()),
        (
            "base contact".into(),
            cell.lines()
                .filter(|l| !(l.contains("<exclude") && l.contains("_link0\"")))
                .collect::<Vec<_>>()
                .join("\n"),
            fast(),
        ),
    ];
    for arg in std::env::args().skip(1) {
        let Some((name, file)) = arg.split_once('=') else {
            eprintln!("argument {arg:?}: expected NAME=FILE");
            std::process::exit(2);
        };
        match std::fs::read_to_string(file) {
            Ok(text) => v.push((name.to_string(), text, plain())),
            Err(e) => {
                eprintln!("{file}: {e}");
                std::process::exit(2);
            }
        }
    }
    v
}

fn cell(xml: &str, options: SimOptions) -> Result<CellSim, String> {
    let specs = [ArmSpec::standard("left"), ArmSpec::standard("right")];
    let model = Model::from_xml_str(xml).map_err(|e| e.to_string())?;
    CellSim::new(model, &specs, options).map_err(|e| e.to_string())
}

/// Worst |q − q*| (rad) over both arms and every step of both arms' planned rounds.
fn tracking(cell: &Cell, xml: &str, options: SimOptions) -> Result<f64, String> {
    let mut s = self::cell(xml, options)?;
    let rounds = [
        ("left", (-0.1, 0.05, 0.3), (-0.1, 0.4, 0.0)),
        ("right", (0.1, -0.05, -0.3), (0.1, -0.4, 0.0)),
    ];
    let mut end: f64 = 0.0;
    for (k, (name, pick, place)) in rounds.iter().enumerate() {
        let arm = cell.arm(name).map_err(|e| e.to_string())?;
        s.set_arm_joints(k, &arm.home).map_err(|e| e.to_string())?;
        let pose = |(x, y, yaw)| PlanarPose { x, y, yaw };
        let round = cell
            .simple_round(arm, &pose(*pick), &pose(*place))
            .map_err(|e| format!("{name} round: {e}"))?;
        let t = ArmTrajectory::from(&round.trajectory);
        end = end.max(0.05 + t.duration());
        s.execute(k, t, 0.05, k as i64).map_err(|e| e.to_string())?;
    }
    let mut worst: f64 = 0.0;
    while s.time() < end + 0.5 {
        s.step().map_err(|e| e.to_string())?;
        for k in 0..2 {
            let st = s.arm_status(k).map_err(|e| e.to_string())?;
            for (q, q_set) in st.q.iter().zip(&st.q_setpoint) {
                worst = worst.max((q - q_set).abs());
            }
        }
    }
    Ok(worst)
}

fn quantile(sorted: &[f64], q: f64) -> f64 {
    sorted[((sorted.len() - 1) as f64 * q).round() as usize]
}

/// This thread's CPU time, s (`CLOCK_THREAD_CPUTIME_ID`): on a shared machine a
/// 20 ms run is often descheduled, which wall time counts and CPU time does not.
fn thread_cpu_s() -> f64 {
    #[repr(C)]
    struct Timespec {
        sec: i64,
        nsec: i64,
    }
    unsafe extern "C" {
        fn clock_gettime(clock: i32, t: *mut Timespec) -> i32;
    }
    const CLOCK_THREAD_CPUTIME_ID: i32 = 3;
    let mut t = Timespec { sec: 0, nsec: 0 };
    // SAFETY: `t` is a valid, writable timespec (64-bit Linux layout).
    unsafe { clock_gettime(CLOCK_THREAD_CPUTIME_ID, &mut t) };
    t.sec as f64 + t.nsec as f64 * 1e-9
}

/// One benchmark of one variant with its wall and CPU samples, µs.
struct Series {
    bench: Bench,
    reps: usize,
    wall: Vec<f64>,
    cpu: Vec<f64>,
}

impl Series {
    fn new(bench: Bench, reps: usize) -> Self {
        Series {
            bench,
            reps,
            wall: Vec::new(),
            cpu: Vec::new(),
        }
    }

    fn round(&mut self) {
        for _ in 0..self.reps {
            let (t, c) = (Instant::now(), thread_cpu_s());
            (self.bench.run)();
            self.cpu.push((thread_cpu_s() - c) * 1e6);
            self.wall.push(t.elapsed().as_secs_f64() * 1e6);
        }
    }

    /// Wall median, wall p10, CPU median, µs.
    fn stats(&self) -> [f64; 3] {
        let (mut w, mut c) = (self.wall.clone(), self.cpu.clone());
        w.sort_by(f64::total_cmp);
        c.sort_by(f64::total_cmp);
        [quantile(&w, 0.5), quantile(&w, 0.1), quantile(&c, 0.5)]
    }
}

fn main() {
    let models = models_dir();
    let texts = cell_mjcf(&models).and_then(|t| {
        let (cell, task) = default_task(&models)?;
        let reference = MjcfOptions::reference();
        Ok((t, tma_cell::mjcf::generate_with(&cell, &task, &reference)))
    });
    let (text, reference) = match texts {
        Ok(t) => t,
        Err(e) => {
            eprintln!("{}: {e}", models.display());
            std::process::exit(1);
        }
    };
    let planned = match Cell::load(&models) {
        Ok(c) => c,
        Err(e) => {
            eprintln!("{}: {e}", models.display());
            std::process::exit(1);
        }
    };
    let mut rows = Vec::new();
    let mut errors = Vec::new();
    for (name, xml, options) in variants(&text, &reference) {
        errors.push(tracking(&planned, &xml, options).unwrap_or_else(|e| {
            eprintln!("variant {name}: tracking: {e}");
            f64::NAN
        }));
        match (
            cell(&xml, plain()),
            cell(&xml, options),
            cell(&xml, options),
        ) {
            (Ok(a), Ok(b), Ok(c)) => rows.push((
                name,
                [
                    Series::new(mj_step_bench(a), 100),
                    Series::new(step_bench(b), 100),
                    Series::new(realtime_bench(c), 1),
                ],
            )),
            (Err(e), ..) | (_, Err(e), _) | (.., Err(e)) => {
                eprintln!("variant {name}: {e}");
                std::process::exit(1);
            }
        }
    }
    // 20 rounds: per variant 100 mj_step, 100 sim_step, 1 simulated second of the bridge.
    for _ in 0..20 {
        for (_, series) in &mut rows {
            for s in series.iter_mut() {
                s.round();
            }
        }
    }
    println!("wall median / wall p10 / thread-CPU median, µs; the bridge per simulated second");
    println!(
        "{:<13} {:>24} {:>24} {:>30} {:>16}",
        "variant", "mj_step", "sim_step", "sim_realtime_factor", "tracking"
    );
    for ((name, series), err) in rows.iter().zip(&errors) {
        let [m, s, r] = [series[0].stats(), series[1].stats(), series[2].stats()];
        println!(
            "{name:<13} {:>7.1} {:>7.1} {:>7.1}   {:>7.1} {:>7.1} {:>7.1}   {:>8.0} {:>8.0} {:>8.0} ({:.1}x cpu) {err:.3e} rad",
            m[0],
            m[1],
            m[2],
            s[0],
            s[1],
            s[2],
            r[0],
            r[1],
            r[2],
            1e6 / r[2]
        );
    }
}
