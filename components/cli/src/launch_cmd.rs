//! `tma launch FILE [--bridge sim|hw]`: run a cell until Ctrl-C, saying
//! when it is ready (every process alive, every `ready = true` bridge
//! `ready` in its `TMA_HEARTBEAT`), and when it stops and starts being so.

use crate::cell_ready::{blockers, Beats, CellReadiness};
use crate::launch::{expected_names, Launch, LaunchFile};
use std::collections::HashMap;
use std::path::PathBuf;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;
use std::time::{Duration, Instant};
use tma_lcmtypes::{channels, tma};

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
    /// File of the cell's key, given to every process (made there if
    /// missing) [default: $TMA_KEY_FILE, else ~/.config/tma/cell.key]
    #[arg(long)]
    key_file: Option<PathBuf>,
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
    let specs = file.selected(&bridge);
    crate::run::cell_key(args.key_file.as_deref(), true)?;
    let (expect, ready) = expected_names(&specs);
    let mut lcm = tma_bus::Lcm::new(&url)?;
    let heartbeats = lcm.inbox::<tma::Heartbeat>(channels::HEARTBEAT)?.1;
    let mut launch = Launch::start(specs, &url)?;
    tracing::info!(%url, %bridge, "cell launched; Ctrl-C stops it");
    let mut beats: Beats = HashMap::new();
    let mut cell = CellReadiness::new();
    while !stop.load(Ordering::Relaxed) {
        launch.supervise();
        let running = launch.running();
        if running.is_empty() {
            anyhow::bail!("every process has exited");
        }
        lcm.handle_timeout(Duration::from_millis(100))?;
        for h in heartbeats.try_iter() {
            beats.insert(h.msg.name.clone(), (Instant::now(), h.msg.state));
        }
        // A process that is not running is named as such, not by its last beat.
        let gone: Vec<&String> = expect.iter().filter(|n| !running.contains(n)).collect();
        let mut why: Vec<String> = gone.iter().map(|n| format!("{n} (not running)")).collect();
        why.extend(
            blockers(&expect, &ready, &beats, Instant::now())
                .into_iter()
                .filter(|b| !gone.iter().any(|n| b.starts_with(&format!("{n} (")))),
        );
        if let Some(line) = cell.update(&why, &ready) {
            if cell.is_ready() {
                tracing::info!("{line}");
            } else {
                tracing::warn!("{line}");
            }
        }
    }
    tracing::info!("stopping the cell");
    launch.stop(Duration::from_secs(5));
    Ok(())
}
