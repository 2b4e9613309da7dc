//! `tma-iiwa-driver-emu`: an emulated drake-iiwa-driver for tests and
//! rehearsals (see `tma_hw_bridge::driver_emu`). Exits non-zero, saying why,
//! where the real driver would abort.

use anyhow::Context;
use clap::Parser;
use tma_bus::runtime::{CommonArgs, Component};
use tma_hw_bridge::driver_emu::{self, DriverConfig};

#[derive(Parser, Debug)]
#[command(
    name = "tma-iiwa-driver-emu",
    about = "Emulated drake-iiwa-driver: IIWA_STATUS every 5 ms, follows IIWA_COMMAND"
)]
struct Args {
    #[command(flatten)]
    common: CommonArgs,
    /// Arms, 7 joints each (drake-iiwa-driver --num_robots)
    #[arg(long = "num-robots", alias = "num_robots", default_value_t = 2)]
    num_robots: usize,
    /// Status channel (--lcm_status_channel)
    #[arg(long, default_value = "IIWA_STATUS")]
    lcm_status_channel: String,
    /// Command channel (--lcm_command_channel)
    #[arg(long, default_value = "IIWA_COMMAND")]
    lcm_command_channel: String,
    /// Status period, s
    #[arg(long, default_value_t = 0.005)]
    period_s: f64,
    /// First-order lag of the joints behind the setpoint, s (0: track directly)
    #[arg(long, default_value_t = 0.0)]
    lag_s: f64,
    /// Initial joint positions, 7·N comma-separated values, rad [default: a bent pose]
    #[arg(long, value_delimiter = ',', allow_hyphen_values = true)]
    initial: Vec<f64>,
    /// Abort when a setpoint moves a joint more than this from the last, rad (0: no check)
    #[arg(long, default_value_t = 0.05)]
    max_step_rad: f64,
    /// Statuses stamped utime -1 first (the real driver: until its clock sync settles)
    #[arg(long, default_value_t = 20)]
    unsynced_statuses: u64,
    /// The controller clock at start, s: IIWA_STATUS.utime is the KUKA cabinet's clock, not the host's
    #[arg(long, default_value_t = 0.0)]
    clock_start_s: f64,
    /// Controller clock drift against the host, ppm
    #[arg(long, default_value_t = 0.0, allow_hyphen_values = true)]
    clock_drift_ppm: f64,
    /// Start at the home poses of the cell file in DIR (its arms in order) instead of --initial
    #[arg(long, conflicts_with = "initial")]
    models: Option<std::path::PathBuf>,
}

fn main() -> anyhow::Result<()> {
    let a = Args::parse();
    let mut cfg = DriverConfig {
        num_robots: a.num_robots,
        period_s: a.period_s,
        lag_s: a.lag_s,
        max_step_rad: a.max_step_rad,
        unsynced_statuses: a.unsynced_statuses,
        clock_start_s: a.clock_start_s,
        clock_drift_ppm: a.clock_drift_ppm,
        ..DriverConfig::two_arms()
    };
    anyhow::ensure!(
        a.clock_start_s.is_finite()
            && a.clock_drift_ppm.is_finite()
            && a.clock_drift_ppm.abs() < 1e5,
        "--clock-start-s and --clock-drift-ppm must be finite (drift below 1e5 ppm)"
    );
    if let Some(dir) = &a.models {
        let cell =
            tma_cell::Cell::load(dir).with_context(|| format!("--models {}", dir.display()))?;
        anyhow::ensure!(
            cell.arms.len() == a.num_robots,
            "--models {}: the cell has {} arms, --num-robots is {}",
            dir.display(),
            cell.arms.len(),
            a.num_robots
        );
        cfg.initial = cell.arms.iter().flat_map(|arm| arm.home).collect();
    } else if !a.initial.is_empty() {
        anyhow::ensure!(
            a.initial.len() == 7 * a.num_robots,
            "--initial needs {} values",
            7 * a.num_robots
        );
        cfg.initial = a.initial.clone();
    } else {
        let pose = cfg.initial.clone();
        cfg.initial = pose
            .iter()
            .cycle()
            .take(7 * a.num_robots)
            .copied()
            .collect();
    }
    let mut comp = Component::start(&a.common, "tma-iiwa-driver-emu")?;
    comp.set_state("running");
    let stop = comp.stop_flag();
    driver_emu::run(
        cfg,
        &mut comp.lcm,
        &a.lcm_status_channel,
        &a.lcm_command_channel,
        move || stop.load(std::sync::atomic::Ordering::Relaxed),
    )
    .context("tma-iiwa-driver-emu")
}
