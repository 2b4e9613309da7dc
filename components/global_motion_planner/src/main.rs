//! `tma-global-motion-planner`: the GMP process on LCM (see
//! `tma_global_motion_planner::node`): verifies CR-BILP candidates, plans the
//! final sequence with the request's strategy, dispatches it to the bridges
//! and monitors it.
use anyhow::Context;
use clap::Parser;
use std::path::PathBuf;
use std::time::Duration;
use tma_auth::{AuthArgs, Policy, Signer, TASK_PLANNER_NAME};
use tma_bus::runtime::{CommonArgs, Component};
use tma_cell::Cell;
use tma_global_motion_planner::execution::ExecOptions;
use tma_global_motion_planner::node::{run, NodeAuth, NodeConfig};

#[derive(Parser)]
#[command(
    name = "tma-global-motion-planner",
    version,
    about = "Global motion planner on LCM: collision verification, strategies, dispatch and monitoring"
)]
struct Args {
    #[command(flatten)]
    common: CommonArgs,
    /// Directory holding cell.toml and the URDF it names
    #[arg(long, default_value = "models")]
    models: PathBuf,
    /// The two arms coordinated, comma-separated: the cell file's two arms
    #[arg(long, default_value = "left,right", value_delimiter = ',')]
    arms: Vec<String>,
    /// Seconds to wait for a motion planner's answer to one plan request
    #[arg(long, default_value_t = 5.0)]
    plan_timeout_s: f64,
    /// Seconds (wall) of ARM_STATUS silence after which a bridge counts as gone
    #[arg(long, default_value_t = 2.0)]
    bridge_timeout_s: f64,
    /// Largest joint distance from the plan at the same bridge time, rad
    #[arg(long, default_value_t = 0.1)]
    tracking_tolerance_rad: f64,
    /// Peers whose loss (a heartbeat heard, then silent for --peer-timeout-s
    /// or `stopped`) stops execution and holds the arms, comma-separated
    #[arg(
        long,
        default_value = "tma-task-planner,tma-motion-planner-left,tma-motion-planner-right",
        value_delimiter = ','
    )]
    peers: Vec<String>,
    /// Seconds (wall) of a peer's heartbeat silence after which it is lost
    #[arg(long, default_value_t = 1.0)]
    peer_timeout_s: f64,
    /// The task planner's process name: task requests must name its session
    #[arg(long, default_value = TASK_PLANNER_NAME)]
    task_planner_name: String,
    /// The cell's key: task requests are checked and every command to the
    /// bridges is signed with it
    #[command(flatten)]
    auth: AuthArgs,
}

fn positive(name: &str, x: f64) -> anyhow::Result<f64> {
    if x.is_finite() && x > 0.0 {
        Ok(x)
    } else {
        anyhow::bail!("--{name}: expected a positive number, got {x}")
    }
}

fn main() -> anyhow::Result<()> {
    let args = Args::parse();
    let cell = Cell::load(&args.models)
        .with_context(|| format!("loading the cell from {}", args.models.display()))?;
    let names: Vec<&str> = cell.arms.iter().map(|a| a.name.as_str()).collect();
    if args.arms.len() != 2 {
        anyhow::bail!("--arms: expected two arms, got {}", args.arms.join(","));
    }
    for a in &args.arms {
        if !names.contains(&a.as_str()) {
            anyhow::bail!(
                "--arms: `{a}` is not an arm of the cell (it has {})",
                names.join(", ")
            );
        }
    }
    if names.len() != 2 {
        anyhow::bail!(
            "the cell has {} arms ({}); the global motion planner coordinates two",
            names.len(),
            names.join(", ")
        );
    }
    let config = NodeConfig {
        plan_timeout: Duration::from_secs_f64(positive("plan-timeout-s", args.plan_timeout_s)?),
        exec: ExecOptions {
            bridge_timeout: Duration::from_secs_f64(positive(
                "bridge-timeout-s",
                args.bridge_timeout_s,
            )?),
            tracking_tolerance_rad: positive(
                "tracking-tolerance-rad",
                args.tracking_tolerance_rad,
            )?,
            peers: args.peers.clone(),
            peer_timeout: Duration::from_secs_f64(positive("peer-timeout-s", args.peer_timeout_s)?),
            ..ExecOptions::default()
        },
        task_planner: args.task_planner_name.clone(),
    };
    let requests = args
        .auth
        .verifier(Policy::Require)
        .context("task requests must be authenticated unless --insecure")?;
    let key = args
        .auth
        .key()
        .context("the global motion planner signs what it sends the bridges")?;
    let mut comp = Component::start(&args.common, "tma-global-motion-planner")?;
    let signer = Signer::new(key, comp.name());
    let requests = requests.share_count(comp.refused_counter());
    run(&mut comp, &cell, &config, NodeAuth { requests, signer })?;
    Ok(())
}
