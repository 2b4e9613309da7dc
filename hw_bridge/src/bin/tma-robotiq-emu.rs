//! `tma-robotiq-emu`: an emulated Robotiq 3-finger gripper behind a Modbus
//! TCP server (see `tma_hw_bridge::robotiq_emu`). Prints `listening on
//! ADDR` on stdout once bound (with `--bind 127.0.0.1:0` the port is picked).
//! Like every process of a cell it sends `TMA_HEARTBEAT` (so `tma launch`
//! and `tma run` see it alive); the gripper itself speaks only Modbus.

use clap::Parser;
use std::io::Write;
use tma_bus::runtime::{CommonArgs, Component};
use tma_hw_bridge::robotiq_emu::{self, EmuConfig};

#[derive(Parser, Debug)]
#[command(
    name = "tma-robotiq-emu",
    about = "Emulated Robotiq 3-finger gripper over Modbus TCP"
)]
struct Args {
    #[command(flatten)]
    common: CommonArgs,
    /// Address to listen on (port 0: any free port)
    #[arg(long, default_value = "127.0.0.1:502")]
    bind: String,
    /// Activation time, s
    #[arg(long, default_value_t = 0.5)]
    activation_s: f64,
    /// Position count (0 open .. 255 closed) at which an object stops closing fingers
    #[arg(long)]
    object_at: Option<u8>,
    /// Answer every N-th request with exception 6 (server busy); 0 = never
    #[arg(long, default_value_t = 0)]
    exception_every: u64,
    /// Drop the connection at every N-th request; 0 = never
    #[arg(long, default_value_t = 0)]
    drop_every: u64,
}

fn main() -> anyhow::Result<()> {
    let a = Args::parse();
    let comp = Component::start(&a.common, "tma-robotiq-emu")?;
    let cfg = EmuConfig {
        activation_s: a.activation_s,
        object_at: a.object_at,
        exception_every: a.exception_every,
        drop_every: a.drop_every,
    };
    let (addr, handle) = robotiq_emu::spawn(&a.bind, cfg, comp.stop_flag())?;
    println!("listening on {addr}");
    std::io::stdout().flush()?;
    tracing::info!(%addr, "Robotiq 3-finger emulator");
    comp.set_state("running");
    handle
        .join()
        .map_err(|_| anyhow::anyhow!("server thread panicked"))?;
    Ok(())
}
