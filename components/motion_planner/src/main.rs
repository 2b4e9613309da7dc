//! `tma-motion-planner --arm left|right`: one arm's motion planner on the bus.
//!
//! Answers `TMA_ESTIMATE_REQUEST_<ARM>` on `TMA_ESTIMATE_<ARM>` and
//! `TMA_PLAN_REQUEST_<ARM>` on `TMA_PLAN_<ARM>` (see
//! `tma_motion_planner::service`), heartbeats on `TMA_HEARTBEAT`, stops on
//! SIGINT / SIGTERM.

use anyhow::Context;
use clap::Parser;
use std::path::PathBuf;
use std::sync::Arc;
use std::time::Duration;
use tma_bus::runtime::{CommonArgs, Component};
use tma_cell::Cell;
use tma_lcmtypes::channels;
use tma_lcmtypes::tma::{EstimateRequest, PlanRequest};
use tma_motion_planner::service::Service;
use tma_motion_planner::{MotionPlanner, PlannerConfig};

/// One arm's motion planner: reachability, time estimates, trajectories.
#[derive(Parser, Debug)]
#[command(name = "tma-motion-planner", version)]
struct Args {
    /// The arm this planner serves (an arm of the cell file: left or right)
    #[arg(long)]
    arm: String,
    /// Directory holding cell.toml and the URDF it names
    #[arg(long, default_value = "models")]
    models: PathBuf,
    #[command(flatten)]
    common: CommonArgs,
}

fn main() -> anyhow::Result<()> {
    let args = Args::parse();
    let cell = Cell::load(&args.models)
        .with_context(|| format!("loading the cell from {}", args.models.display()))?;
    let config = PlannerConfig::from_cell(&cell);
    let planner = MotionPlanner::new(Arc::new(cell), &args.arm, config)?;
    let mut service = Service::new(planner);
    let arm = args.arm.clone();
    let mut component = Component::start(&args.common, &format!("tma-motion-planner-{arm}"))?;
    let (_, estimates) = component
        .lcm
        .inbox::<EstimateRequest>(&channels::estimate_request(&arm))?;
    let (_, plans) = component
        .lcm
        .inbox::<PlanRequest>(&channels::plan_request(&arm))?;
    let publisher = component.lcm.publisher();
    let (estimate_out, plan_out) = (channels::estimate(&arm), channels::plan(&arm));
    component.spin(Duration::from_millis(50), |_| {
        while let Ok(r) = estimates.try_recv() {
            if service.ignores(&r.msg.arm) {
                tracing::debug!(arm = %r.msg.arm, "estimate request for another arm ignored");
                continue;
            }
            let reply = service.estimate(&r.msg);
            if !reply.error.is_empty() {
                tracing::warn!(request_id = reply.request_id, error = %reply.error, "estimate request refused");
            }
            if let Err(e) = publisher.publish(&estimate_out, &reply) {
                tracing::warn!(error = %e, "estimate not sent");
            }
        }
        while let Ok(r) = plans.try_recv() {
            if service.ignores(&r.msg.arm) {
                tracing::debug!(arm = %r.msg.arm, "plan request for another arm ignored");
                continue;
            }
            let reply = service.plan(&r.msg);
            if !reply.error.is_empty() {
                tracing::warn!(request_id = reply.request_id, error = %reply.error, "plan failed");
            }
            if let Err(e) = publisher.publish(&plan_out, &reply) {
                tracing::warn!(error = %e, "plan not sent");
            }
        }
    })?;
    Ok(())
}
