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
}

fn main() -> anyhow::Result<()> {
    let a = Args::parse();
    let mut cfg = DriverConfig {
        num_robots: a.num_robots,
        period_s: a.period_s,
        lag_s: a.lag_s,
        max_step_rad: a.max_step_rad,
        unsynced_statuses: a.unsynced_statuses,
        ..DriverConfig::two_arms()
    };
    if !a.initial.is_empty() {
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
