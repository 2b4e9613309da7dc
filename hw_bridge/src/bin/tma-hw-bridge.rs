//! `tma-hw-bridge`: the real two-iiwa cell on the TMA bus — drake-iiwa-driver
//! over LCM for the arms, Robotiq 3-finger grippers over Modbus TCP.
//!
//! Real cell (one driver for both arms, its defaults):
//! `drake-iiwa-driver --num_robots=2` then `tma-hw-bridge --gripper
//! left=192.168.1.11 --gripper right=192.168.1.12`.

use anyhow::Context;
use clap::Parser;
use tma_auth::{AuthArgs, Policy};
use tma_bus::runtime::{CommonArgs, Component};
use tma_hw_bridge::arm::ArmConfig;
use tma_hw_bridge::bridge::{Bridge, BridgeConfig};
use tma_hw_bridge::gripper_link::{with_default_port, GripperConfig};
use tma_hw_bridge::limits::JointLimits;
use tma_hw_bridge::transport::{self, TransportConfig};
use tma_wire::{Admission, BridgeArgs};

#[derive(Parser, Debug)]
#[command(
    name = "tma-hw-bridge",
    args_override_self = true,
    about = "Bridge between the TMA bus and the real cell: drake-iiwa-driver (LCM) and Robotiq 3-finger (Modbus TCP)"
)]
struct Args {
    #[command(flatten)]
    common: CommonArgs,
    /// The driver's status channel (drake-iiwa-driver --lcm_status_channel)
    #[arg(long, default_value = "IIWA_STATUS")]
    lcm_status_channel: String,
    /// The driver's command channel (drake-iiwa-driver --lcm_command_channel)
    #[arg(long, default_value = "IIWA_COMMAND")]
    lcm_command_channel: String,
    /// Arm names in the order of the driver's joint blocks (--num_robots = their count)
    #[arg(long, value_delimiter = ',', default_value = "left,right")]
    arms: Vec<String>,
    /// No command this long after the first status, s (the driver aborts within 0.25 s)
    #[arg(long, default_value_t = 0.3)]
    startup_delay_s: f64,
    /// Hold when no IIWA_STATUS came for this long, s (3 driver cycles)
    #[arg(long, default_value_t = 0.015)]
    stale_after_s: f64,
    #[command(flatten)]
    bridge: BridgeArgs,
    /// Commands must be authenticated with the cell's key (`--insecure`
    /// takes unsigned ones too)
    #[command(flatten)]
    auth: AuthArgs,
    /// Largest setpoint change per command, as time at the velocity limit, s
    #[arg(long, default_value_t = 0.0075)]
    step_s: f64,
    /// The arm's URDF, for the joint limits [default: the project's models/iiwa14.urdf, compiled in]
    #[arg(long)]
    urdf: Option<std::path::PathBuf>,
    /// A gripper: ARM=HOST[:PORT] (port 502 by default); repeat per arm
    #[arg(long = "gripper", value_name = "ARM=HOST[:PORT]")]
    grippers: Vec<String>,
    /// Modbus unit id of the grippers
    #[arg(long, default_value_t = 0)]
    gripper_unit_id: u8,
    /// Gripper poll (and GRIPPER_STATUS) period, s
    #[arg(long, default_value_t = 0.05)]
    gripper_poll_s: f64,
    /// Modbus connect/read/write timeout, s
    #[arg(long, default_value_t = 0.5)]
    gripper_timeout_s: f64,
}

fn main() -> anyhow::Result<()> {
    let a = Args::parse();
    anyhow::ensure!(!a.arms.is_empty(), "--arms needs at least one arm");
    let limits = match &a.urdf {
        Some(p) => JointLimits::load(p).with_context(|| format!("--urdf {}", p.display()))?,
        None => JointLimits::iiwa14(),
    };
    let admission = Admission::new(limits, a.bridge.admission()).context(
        "admission flags (--velocity-scale, --position-margin-deg, --start-tolerance-rad, --max-*)",
    )?;
    let arms = a
        .arms
        .iter()
        .map(|name| ArmConfig {
            name: name.clone(),
            admission: admission.clone(),
            step_s: a.step_s,
        })
        .collect();
    let mut grippers = Vec::new();
    for g in &a.grippers {
        let (arm, host) = g
            .split_once('=')
            .with_context(|| format!("--gripper {g:?}: expected ARM=HOST[:PORT]"))?;
        anyhow::ensure!(
            a.arms.iter().any(|x| x == arm),
            "--gripper {g:?}: no arm {arm:?} in --arms"
        );
        grippers.push(GripperConfig {
            arm: arm.to_string(),
            addr: with_default_port(host),
            unit: a.gripper_unit_id,
            poll_s: a.gripper_poll_s,
            timeout_s: a.gripper_timeout_s,
        });
    }
    let bridge = Bridge::new(BridgeConfig {
        arms,
        startup_delay_s: a.startup_delay_s,
        stale_after_s: a.stale_after_s,
        gmp_name: a.bridge.gmp_name.clone(),
        gmp_timeout_s: a.bridge.gmp_timeout_s().map_err(anyhow::Error::msg)?,
    });
    let auth = a
        .auth
        .verifier(Policy::Require)
        .context("the hardware bridge takes only authenticated commands unless --insecure")?;
    let mut comp = Component::start(&a.common, "tma-hw-bridge")?;
    if a.auth.insecure {
        tracing::warn!("--insecure: unsigned commands are taken");
    }
    let bridge = bridge.with_auth(auth.share_count(comp.refused_counter()), comp.session());
    tracing::info!(
        status = %a.lcm_status_channel,
        command = %a.lcm_command_channel,
        arms = ?a.arms,
        "driving {} arm(s) through drake-iiwa-driver (--num_robots={})",
        a.arms.len(),
        a.arms.len()
    );
    let cfg = TransportConfig {
        status_channel: a.lcm_status_channel,
        command_channel: a.lcm_command_channel,
        grippers,
        tick_s: 0.005,
        quiet_status_s: 0.1,
    };
    transport::run(bridge, &mut comp, &cfg)?;
    Ok(())
}
