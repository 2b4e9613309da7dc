//! This crate's entries for `tma bench`: `sim_step`, and how `sim_realtime_factor` derives from it.
//!
//! * `sim_step`: one physics step ([`CellSim::step`]: `mj_step1`, the servo of
//!   both arms, `mj_step2`) of the generated two-iiwa cell while both arms move
//!   (each swings ±0.2 rad around its start position on every joint, so there
//!   are contacts of the pieces with the table and constraint work as in a run).
//! * `sim_realtime_factor` = simulated seconds per wall second at the model's
//!   timestep = `timestep / median(sim_step)`; see [`realtime_factor`]. It is a
//!   ratio, not a time, so it is computed from the `sim_step` median rather
//!   than measured as a separate benchmark: with dt = 2 ms, a 40 µs step
//!   median is 50× real time.
//!
//! The cell comes from `$TMA_CELL_MJCF` or else `models/cell.xml` of the
//! workspace; when it is missing or does not load, [`benches`] logs why and
//! returns no entries rather than a meaningless number.

use std::path::{Path, PathBuf};

use tma_bench::Bench;

use crate::physics::{ArmSpec, ArmTrajectory, CellSim, PhysicsError, SimOptions};

/// Simulated seconds per wall second, from the timestep (s) and the median of one step (µs).
pub fn realtime_factor(timestep_s: f64, step_median_us: f64) -> f64 {
    timestep_s * 1e6 / step_median_us
}

/// Where the generated cell MJCF is looked for.
pub fn cell_mjcf_path() -> PathBuf {
    std::env::var_os("TMA_CELL_MJCF")
        .map(PathBuf::from)
        .unwrap_or_else(|| Path::new(env!("CARGO_MANIFEST_DIR")).join("../models/cell.xml"))
}

/// This crate's benchmarks on the generated cell (none when the cell does not load).
pub fn benches() -> Vec<Bench> {
    let path = cell_mjcf_path();
    let specs = [ArmSpec::standard("left"), ArmSpec::standard("right")];
    match CellSim::from_file(&path, &specs, SimOptions::default()) {
        Ok(sim) => vec![step_bench(sim)],
        Err(e) => {
            tracing::warn!("sim benches skipped: {}: {e}", path.display());
            vec![]
        }
    }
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
    Bench::new(
        "sim_step",
        "one physics step of the two-arm cell, both arms moving",
        move || {
            if sim.time() >= next_swing {
                if let Err(e) = swing(&mut sim, period) {
                    tracing::warn!("sim_step: cannot start the swing: {e}");
                }
                next_swing = sim.time() + period;
            }
            if let Err(e) = sim.step() {
                tracing::error!("sim_step: {e}");
            }
        },
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn realtime_factor_is_timestep_over_step_time() {
        assert_eq!(realtime_factor(0.002, 40.0), 50.0);
        assert_eq!(realtime_factor(0.001, 10.0), 100.0);
    }
}
