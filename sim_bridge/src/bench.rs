//! This crate's entries for `tma bench`: `sim_step`, `mj_step` and `sim_realtime_factor`.
//!
//! * `sim_step`: one physics step ([`CellSim::step`]: `mj_step1`, the servo of
//!   both arms, `mj_step2`) of the generated two-iiwa cell while both arms move
//!   (each swings ±0.2 rad around its start position on every joint); the
//!   pieces rest on the table and, as in a run, sleep there after 0.25 s
//!   ([`crate::physics::resting`]).
//! * `mj_step`: one bare `mj_step` of the same cell, without `CellSim`: both
//!   arms' position servos swing out 0.2 rad and back in the same 2 s, gravity
//!   compensated from the previous step's `qfrc_bias`, every piece awake on the
//!   table (16 contacts). `sim_step − mj_step` is what `CellSim` adds (servo,
//!   trajectory sampling) minus what its sleeping pieces save.
//! * `sim_realtime_factor`: one repetition is one simulated second of the
//!   bridge as `--speed max` runs it, without the network: every physics step
//!   of both moving arms plus every message the bridge builds and encodes in
//!   that second (`ARM_STATUS` ×2 at 200 Hz, `GRIPPER_STATUS` ×2 and
//!   `CELL_STATE` at 50 Hz). Its median in µs is wall µs per simulated second,
//!   so the realtime factor (simulated s per wall s) is `1e6 / median_us`
//!   ([`realtime_factor_of_median`]); with the cell's dt = 5 ms, a 50 µs
//!   `sim_step` median is 100× ([`realtime_factor`]).
//!
//! The cell is built as the sim bridge builds it at start
//! ([`crate::bridge::setup::build`]): from the cell file in `$TMA_MODELS`, or
//! else the workspace's `models/`, and the bridge's default task (seed 0,
//! `DEFAULT_PIECES` random pieces). When it does not load, [`benches`] lists
//! each benchmark with that error (`tma_bench::Bench::failed`), never a
//! meaningless number.

use std::path::{Path, PathBuf};

use tma_bench::Bench;

use crate::bridge::setup::{self, PieceSource, DEFAULT_SEED};
use crate::physics::{ArmTrajectory, CellSim, PhysicsError};

/// Simulated seconds per wall second, from the timestep (s) and the median of one step (µs).
pub fn realtime_factor(timestep_s: f64, step_median_us: f64) -> f64 {
    timestep_s * 1e6 / step_median_us
}

/// The realtime factor from `sim_realtime_factor`'s median (µs per simulated second).
pub fn realtime_factor_of_median(median_us: f64) -> f64 {
    1e6 / median_us
}

/// The folder of the cell file the benchmarks build from: `$TMA_MODELS`, else the workspace's `models/`.
pub fn models_dir() -> PathBuf {
    std::env::var_os("TMA_MODELS")
        .map(PathBuf::from)
        .unwrap_or_else(|| Path::new(env!("CARGO_MANIFEST_DIR")).join("../models"))
}

/// The bridge's default task in the cell of `models` (`--seed 0`, the default piece count).
pub fn default_task(
    models: &Path,
) -> Result<(tma_cell::Cell, tma_cell::scenario::Scenario), String> {
    let cell = tma_cell::Cell::load(models).map_err(|e| e.to_string())?;
    let source = PieceSource::Seed {
        seed: DEFAULT_SEED,
        pieces: tma_cell::scenario::DEFAULT_PIECES,
    };
    let task = setup::scenario(&cell, &source).map_err(|e| e.to_string())?;
    Ok((cell, task))
}

/// The MJCF the sim bridge generates at start from the cell file in
/// `models` and its default task ([`default_task`]).
pub fn cell_mjcf(models: &Path) -> Result<String, String> {
    let (cell, task) = default_task(models)?;
    Ok(tma_cell::mjcf::generate(&cell, &task))
}

/// The simulated cell the sim bridge starts with from the cell file in
/// `models` ([`default_task`], both arms at home).
pub fn default_cell(models: &Path) -> Result<CellSim, String> {
    let (cell, task) = default_task(models)?;
    setup::build_in(&cell, &task, None)
        .map(|(sim, _)| sim)
        .map_err(|e| e.to_string())
}

/// Name and description of each benchmark (also of its set-up failure).
const SIM_STEP: (&str, &str) = (
    "sim_step",
    "one physics step of the two-arm cell, both arms moving",
);
const MJ_STEP: (&str, &str) = (
    "mj_step",
    "one bare mj_step of the two-arm cell, both arms' position servos swinging (no CellSim)",
);
const REALTIME: (&str, &str) = (
    "sim_realtime_factor",
    "one simulated second of the bridge at --speed max (physics + messages, no network); factor = 1e6 / median µs",
);

/// This crate's benchmarks on the generated cell, each on a cell of its own;
/// when the cell does not load, each is listed with the error
/// ([`Bench::failed`]), so `tma bench` names it rather than leaving it out.
pub fn benches() -> Vec<Bench> {
    benches_on(&models_dir())
}

/// [`benches`] on the cell file in `models` ([`default_cell`]).
pub fn benches_on(models: &Path) -> Vec<Bench> {
    let on_a_cell = |(name, what): (&'static str, &'static str), bench: fn(CellSim) -> Bench| {
        match default_cell(models) {
            Ok(sim) => bench(sim),
            Err(e) => Bench::failed(name, what, format!("{}: {e}", models.display())),
        }
    };
    vec![
        on_a_cell(SIM_STEP, step_bench),
        on_a_cell(MJ_STEP, mj_step_bench),
        on_a_cell(REALTIME, realtime_bench),
    ]
}

/// Both arms swing ±0.2 rad (within limits) around their start position and back, in `period` s.
fn swing(sim: &mut CellSim, period: f64) -> Result<(), PhysicsError> {
    let t0 = sim.time();
    for arm in 0..sim.layout().arms.len() {
        let l = &sim.layout().arms[arm];
        let mut q0 = vec![0.0; l.joints.len()];
        sim.arm_joints_into(arm, &mut q0)?;
        let away: Vec<f64> = q0
            .iter()
            .zip(&l.limits)
            .map(|(&q, &(lo, hi))| (q + 0.2).min(hi - 0.01).max(lo + 0.01))
            .collect();
        // Out and back, at rest at each sample: the Hermite spline is a smooth swing.
        let zero = vec![0.0; q0.len()];
        let traj = ArmTrajectory::new(
            vec![0.0, period / 2.0, period],
            vec![q0.clone(), away, q0],
            vec![zero.clone(), zero.clone(), zero],
        )?;
        sim.execute(arm, traj, t0, 0)?;
    }
    Ok(())
}

/// The `sim_step` benchmark over a given cell: one [`CellSim::step`] per repetition.
pub fn step_bench(mut sim: CellSim) -> Bench {
    let period = 2.0;
    let mut next_swing = sim.time();
    Bench::new(SIM_STEP.0, SIM_STEP.1, move || {
        if sim.time() >= next_swing {
            if let Err(e) = swing(&mut sim, period) {
                tracing::warn!("sim_step: cannot start the swing: {e}");
            }
            next_swing = sim.time() + period;
        }
        if let Err(e) = sim.step() {
            tracing::error!("sim_step: {e}");
        }
    })
}

/// The `mj_step` benchmark over a given cell: one bare `mj_step` per repetition
/// (the cell only lends its model, data and layout; its servo does not run).
pub fn mj_step_bench(mut sim: CellSim) -> Bench {
    let period = 2.0;
    let arms: Vec<_> = sim
        .layout()
        .arms
        .iter()
        .map(|l| {
            let q0: Vec<f64> = l.qpos.iter().map(|&i| sim.data().qpos()[i]).collect();
            (l.actuators.clone(), l.dofs.clone(), l.limits.clone(), q0)
        })
        .collect();
    Bench::new(MJ_STEP.0, MJ_STEP.1, move || {
        let (model, data) = sim.model_and_data_mut();
        let t = data.time();
        let out = 0.1 * (1.0 - (2.0 * std::f64::consts::PI * t / period).cos());
        for (actuators, dofs, limits, q0) in &arms {
            for i in 0..actuators.len() {
                let (lo, hi) = limits[i];
                data.ctrl_mut()[actuators[i]] = (q0[i] + out).min(hi - 0.01).max(lo + 0.01);
                let bias = data.qfrc_bias()[dofs[i]];
                data.qfrc_applied_mut()[dofs[i]] = bias;
            }
        }
        if let Err(e) = model.step(data) {
            tracing::error!("mj_step: {e}");
        }
    })
}

/// The `sim_realtime_factor` benchmark over a given cell: one simulated second of the bridge per repetition.
pub fn realtime_bench(sim: CellSim) -> Bench {
    let pieces = (0..sim.layout().pieces.len())
        .map(|index| crate::bridge::translate::BusPiece {
            index,
            id: tma_wire::bus_piece_id(index),
        })
        .collect();
    let mut bridge =
        crate::bridge::SimBridge::new(sim, pieces, crate::bridge::BridgeOptions::default());
    let period = 2.0;
    let mut next_swing = 0.0;
    let mut bytes = 0usize;
    Bench::new(REALTIME.0, REALTIME.1, move || {
        let end = bridge.time() + 1.0;
        while bridge.time() < end {
            if bridge.time() >= next_swing {
                let sim = bridge.sim_mut();
                if let Err(e) = swing(sim, period) {
                    tracing::warn!("sim_realtime_factor: cannot start the swing: {e}");
                }
                next_swing = bridge.time() + period;
            }
            if let Err(e) = bridge.step(0, &mut |_, b| bytes += b.len()) {
                tracing::error!("sim_realtime_factor: {e}");
                return;
            }
        }
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn realtime_factor_is_timestep_over_step_time() {
        assert_eq!(realtime_factor(0.002, 40.0), 50.0);
        assert_eq!(realtime_factor(0.001, 10.0), 100.0);
        assert_eq!(realtime_factor_of_median(20_000.0), 50.0);
    }

    #[test]
    fn a_cell_that_does_not_load_lists_every_benchmark_with_the_error() {
        let benches = benches_on(Path::new("/nonexistent/models"));
        let names: Vec<_> = benches.iter().map(|b| b.name).collect();
        assert_eq!(names, ["sim_step", "mj_step", "sim_realtime_factor"]);
        for b in &benches {
            let e = b.check().expect_err("a set-up error");
            assert!(e.to_string().contains("/nonexistent/models"), "{e}");
        }
    }
}
