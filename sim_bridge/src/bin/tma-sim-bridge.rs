//! `tma-sim-bridge`: the two-iiwa cell in MuJoCo on the bus — the transport loop
//! around [`tma_sim_bridge::bridge::SimBridge`].
//!
//! Receives on its own LCM instance into a queue (each message stamped with
//! its wall-clock receipt time), drains every pending message before each
//! physics step, steps when the pace ([`tma_sim_bridge::bridge::Pacer`]) says
//! so and publishes what came due; the heartbeat state follows
//! [`SimBridge::heartbeat_state`] (`ready`, `holding: …`, `waiting: …`).
//! The model is generated at start from `--models`' cell file and the task
//! (`--scenario`, else `--seed` and `--pieces`), and again for a task on
//! `TMA_TASK_REQUEST` with other pieces ([`SimBridge::follow_tasks`]). See
//! `sim_bridge/README.md` for channels, clock and safety semantics.

use std::path::PathBuf;
use std::sync::mpsc;
use std::time::{Duration, Instant};

use anyhow::Context;
use clap::Parser;
use tma_auth::{AuthArgs, Policy, TASK_PLANNER_NAME};
use tma_bus::runtime::{now_utime, CommonArgs, Component};
use tma_sim_bridge::bridge::auth::CommandAuth;
use tma_sim_bridge::bridge::{self, BridgeOptions, Pace, Pacer, PieceSource, SimBridge, Speed};
use tma_wire::BridgeArgs;

/// The MuJoCo two-iiwa cell behind ARM_TRAJECTORY/ARM_STATUS, GRIPPER_*, CELL_STATE (and IIWA_* with --iiwa-driver).
#[derive(Parser, Debug)]
#[command(name = "tma-sim-bridge", version)]
struct Args {
    #[command(flatten)]
    common: CommonArgs,
    /// Simulated seconds per wall second (1.0 = real time), or `max`: as fast as
    /// the physics goes while an arm moves, real time while every arm is idle
    #[arg(long, default_value = "1.0")]
    speed: Speed,
    /// Directory with cell.toml and the URDF; the MJCF is generated from them
    #[arg(long, default_value = "models")]
    models: PathBuf,
    /// Scenario JSON placing the pieces (else --seed and --pieces)
    #[arg(long, conflicts_with_all = ["seed", "pieces"])]
    scenario: Option<PathBuf>,
    /// Seed of the generated scenario [default: 0]
    #[arg(long)]
    seed: Option<u64>,
    /// Pieces of the generated scenario [default: 4]
    #[arg(long)]
    pieces: Option<usize>,
    /// Also speak drake-iiwa-driver's protocol: IIWA_STATUS every 5 ms of the
    /// bridge clock (7 joints per arm, left first), IIWA_COMMAND setpoints
    #[arg(long)]
    iiwa_driver: bool,
    /// Speak only the driver protocol and CELL_STATE, not ARM_*/GRIPPER_* (for
    /// rehearsing tma-hw-bridge, which speaks those, against --iiwa-driver)
    #[arg(long, requires = "iiwa_driver")]
    no_bridge_channels: bool,
    #[command(flatten)]
    bridge: BridgeArgs,
    /// Unsigned commands are taken and said as such; signed ones are
    /// checked with the cell's key (none: taken unverified)
    #[command(flatten)]
    auth: AuthArgs,
    /// Refuse unsigned commands too, as the hardware bridge does
    #[arg(long, conflicts_with = "insecure")]
    require_auth: bool,
    /// The task planner's name: a followed task request must name its session
    #[arg(long, default_value = TASK_PLANNER_NAME)]
    task_planner_name: String,
}

fn run(args: Args) -> anyhow::Result<()> {
    let mut comp = Component::start(&args.common, "tma-sim-bridge")?;
    let source = match (&args.scenario, args.seed) {
        (Some(p), _) => PieceSource::File(p.clone()),
        (None, s) => PieceSource::Seed {
            seed: s.unwrap_or(bridge::setup::DEFAULT_SEED),
            pieces: args.pieces.unwrap_or(tma_cell::scenario::DEFAULT_PIECES),
        },
    };
    let cell = tma_cell::Cell::load(&args.models)
        .with_context(|| format!("loading the cell from {}", args.models.display()))?;
    let scenario = bridge::setup::scenario(&cell, &source)?;
    let (sim, pieces) = bridge::build_in(&cell, &scenario, None)?;
    let admission = bridge::admission(&cell, args.bridge.admission()).context(
        "admission flags (--velocity-scale, --position-margin-deg, --start-tolerance-rad, --max-*)",
    )?;
    bridge::setup::check_admission(&sim, &admission).context("--position-margin-deg")?;
    let gmp_timeout_s = args.bridge.gmp_timeout_s().map_err(anyhow::Error::msg)?;
    let options = BridgeOptions {
        bridge_channels: !args.no_bridge_channels,
        iiwa_driver: args.iiwa_driver,
        admission,
        gmp_name: args.bridge.gmp_name.clone(),
        gmp_timeout_s,
        command_lead_s: BridgeOptions::command_lead_s(
            cell.config.grasp_dwell_s,
            cell.config.release_dwell_s,
        ),
        ..BridgeOptions::default()
    };
    let policy = if args.require_auth {
        Policy::Require
    } else {
        Policy::AcceptUnsigned
    };
    let auth = args.auth.verifier(policy)?;
    let mut bridge = SimBridge::new(sim, pieces, options).with_auth(CommandAuth::new(
        auth.share_count(comp.refused_counter()),
        comp.session(),
        &args.task_planner_name,
    ));
    bridge.follow_tasks(cell.clone());
    let (tx, rx) = mpsc::channel::<(String, Vec<u8>, i64)>();
    comp.lcm
        .subscribe_raw(&bridge.listen_pattern(), move |ch, data, _| {
            // The receiver lives as long as the loop; a send after it is gone is moot.
            let _ = tx.send((ch.to_string(), data.to_vec(), now_utime()));
        })?;
    let publisher = comp.lcm.publisher();
    let mut sink = |channel: &str, bytes: &[u8]| {
        if let Err(e) = publisher.publish_raw(channel, bytes) {
            tracing::warn!("{e}");
        }
    };
    tracing::info!(
        speed = ?args.speed,
        pieces = scenario.pieces.len(),
        iiwa_driver = args.iiwa_driver,
        "simulating the cell of {} with pieces {:?}",
        args.models.join("cell.toml").display(),
        bridge.model_pieces()
    );
    let mut state = bridge.heartbeat_state().to_string();
    comp.set_state(&state);
    let dt = bridge.sim().timestep();
    let mut pacer = Pacer::new(args.speed, bridge.time(), Instant::now());
    let mut last_report = Instant::now();
    let (mut steps, mut sim_at_report) = (0u64, bridge.time());
    while !comp.should_stop() {
        // Everything already queued first, so a late wake-up of this process
        // is not taken for a silent planner.
        comp.lcm.handle_pending()?;
        while let Ok((ch, bytes, at)) = rx.try_recv() {
            bridge.on_message_at(&ch, &bytes, at);
        }
        match pacer.pace(Instant::now(), bridge.time(), dt, bridge.busy()) {
            Pace::Step => {
                if let Err(e) = bridge.step(now_utime(), &mut sink) {
                    // A MuJoCo error poisons the state; nothing sensible can follow.
                    anyhow::bail!("physics failed at t = {:.3} s: {e}", bridge.time());
                }
                steps += 1;
            }
            Pace::Wait(d) => {
                if d >= Duration::from_millis(1) {
                    comp.lcm.handle_timeout(d)?;
                } else {
                    std::thread::sleep(d);
                }
            }
        }
        if bridge.heartbeat_state() != state {
            state.clear();
            state.push_str(bridge.heartbeat_state());
            comp.set_state(&state);
        }
        if last_report.elapsed() >= Duration::from_secs(10) {
            let wall = last_report.elapsed().as_secs_f64();
            tracing::info!(
                sim_time_s = bridge.time(),
                realtime_factor = (bridge.time() - sim_at_report) / wall,
                steps,
                lags_dropped = pacer.lags_dropped,
                "clock"
            );
            (last_report, sim_at_report) = (Instant::now(), bridge.time());
        }
    }
    comp.set_state("stopping");
    Ok(())
}

fn main() {
    let args = Args::parse();
    if let Err(e) = run(args) {
        tracing::error!("{e:#}");
        eprintln!("tma-sim-bridge: {e:#}");
        std::process::exit(1);
    }
}
