//! `tma launch FILE [--bridge sim|hw]`: run a cell until Ctrl-C.

use std::path::PathBuf;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;
use std::time::Duration;
use tma_cli::launch::{Launch, LaunchFile};

/// Flags of `tma launch`.
#[derive(clap::Args)]
pub struct Args {
    /// The launch file (TOML)
    #[arg(default_value = "launch/cell.toml")]
    file: PathBuf,
    /// Override the file's bridge: sim or hw
    #[arg(long)]
    bridge: Option<String>,
    /// Override the file's LCM URL
    #[arg(long)]
    lcm_url: Option<String>,
}

/// Starts the processes, supervises them, stops them on SIGINT/SIGTERM.
pub fn run(args: Args) -> anyhow::Result<()> {
    tma_bus::runtime::init_logging("info");
    let file = LaunchFile::load(&args.file)?;
    let bridge = args.bridge.unwrap_or_else(|| file.bridge.clone());
    if bridge != "sim" && bridge != "hw" {
        anyhow::bail!("--bridge: expected sim or hw, got {bridge:?}");
    }
    let url = args
        .lcm_url
        .or(file.lcm_url.clone())
        .unwrap_or_else(tma_bus::url_from_env);
    let stop = Arc::new(AtomicBool::new(false));
    for sig in [signal_hook::consts::SIGINT, signal_hook::consts::SIGTERM] {
        signal_hook::flag::register(sig, stop.clone())?;
    }
    let mut launch = Launch::start(file.selected(&bridge), &url)?;
    tracing::info!(%url, %bridge, "cell launched; Ctrl-C stops it");
    while !stop.load(Ordering::Relaxed) {
        launch.supervise();
        if launch.running().is_empty() {
            anyhow::bail!("every process has exited");
        }
        std::thread::sleep(Duration::from_millis(100));
    }
    tracing::info!("stopping the cell");
    launch.stop(Duration::from_secs(5));
    Ok(())
}
