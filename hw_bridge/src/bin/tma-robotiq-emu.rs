//! `tma-robotiq-emu`: an emulated Robotiq 3-finger gripper behind a Modbus
//! TCP server (see `tma_hw_bridge::robotiq_emu`). Prints `listening on
//! ADDR` on stdout once bound (with `--bind 127.0.0.1:0` the port is picked).

use clap::Parser;
use std::io::Write;
use std::sync::atomic::AtomicBool;
use std::sync::Arc;
use tma_hw_bridge::robotiq_emu::{self, EmuConfig};

#[derive(Parser, Debug)]
#[command(
    name = "tma-robotiq-emu",
    about = "Emulated Robotiq 3-finger gripper over Modbus TCP"
)]
struct Args {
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
    /// Log filter
    #[arg(long, default_value = "info")]
    log: String,
}

fn main() -> anyhow::Result<()> {
    let a = Args::parse();
    tma_bus::runtime::init_logging(&a.log);
    let cfg = EmuConfig {
        activation_s: a.activation_s,
        object_at: a.object_at,
        exception_every: a.exception_every,
        drop_every: a.drop_every,
    };
    let stop = Arc::new(AtomicBool::new(false));
    let (addr, handle) = robotiq_emu::spawn(&a.bind, cfg, stop)?;
    println!("listening on {addr}");
    std::io::stdout().flush()?;
    tracing::info!(%addr, "Robotiq 3-finger emulator");
    handle
        .join()
        .map_err(|_| anyhow::anyhow!("server thread panicked"))?;
    Ok(())
}
