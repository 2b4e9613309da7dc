//! `tma-task-planner`: the task planner process on LCM.
use anyhow::Context;
use clap::Parser;
use std::time::Duration;
use tma_auth::{AuthArgs, Policy};
use tma_bus::runtime::{CommonArgs, Component};
use tma_task_planner::node::{run, NodeConfig};

#[derive(Parser)]
#[command(
    name = "tma-task-planner",
    version,
    about = "BILP / R-BILP / CR-BILP task planner on LCM"
)]
struct Args {
    #[command(flatten)]
    common: CommonArgs,
    /// Arms whose motion planners are asked for estimates, comma-separated
    #[arg(long, default_value = "left,right", value_delimiter = ',')]
    arms: Vec<String>,
    /// Seconds to wait for every motion planner's estimates
    #[arg(long, default_value_t = 10.0)]
    estimate_timeout_s: f64,
    /// Seconds to wait for the global motion planner's verdict on one candidate
    #[arg(long, default_value_t = 10.0)]
    feedback_timeout_s: f64,
    /// Task requests must be authenticated with the cell's key
    #[command(flatten)]
    auth: AuthArgs,
}

fn main() -> anyhow::Result<()> {
    let args = Args::parse();
    let secs = |name: &str, s: f64| {
        if s.is_finite() && s > 0.0 {
            Ok(Duration::from_secs_f64(s))
        } else {
            Err(anyhow::anyhow!(
                "--{name}: expected a positive number of seconds, got {s}"
            ))
        }
    };
    let config = NodeConfig {
        arms: args.arms.clone(),
        estimate_timeout: secs("estimate-timeout-s", args.estimate_timeout_s)?,
        feedback_timeout: secs("feedback-timeout-s", args.feedback_timeout_s)?,
    };
    let auth = args
        .auth
        .verifier(Policy::Require)
        .context("task requests must be authenticated unless --insecure")?;
    let mut comp = Component::start(&args.common, "tma-task-planner")?;
    let auth = auth.share_count(comp.refused_counter());
    run(&mut comp, &config, auth)?;
    Ok(())
}
