//! [`spawn_gripper`]: one thread per gripper putting [`GripperDriver`] on a
//! Modbus TCP connection. Every `poll_s` it reads the 8 input registers
//! (function 4), writes the 8 output registers (function 16) when what they
//! should hold changed (or after a reconnect), and publishes
//! `GRIPPER_STATUS_<ARM>`. A failed exchange — exception, timeout, dropped
//! connection — is published with the reason (state `UNKNOWN`, "link: …;
//! retrying") and retried with a backoff doubling up to 1 s; it never ends
//! the thread. Commands arrive from the bus thread over a channel.

use crate::gripper::GripperDriver;
use crate::modbus_client::ModbusClient;
use crate::robotiq::{Request, Status, REGISTERS};
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::mpsc::Receiver;
use std::sync::Arc;
use std::thread::JoinHandle;
use std::time::{Duration, Instant};
use tma_bus::Publisher;
use tma_lcmtypes::channels;
use tma_lcmtypes::tma::{GripperCommand, GripperStatus};

/// Where and how to reach one gripper.
#[derive(Clone, Debug, PartialEq)]
pub struct GripperConfig {
    /// The arm it is on (`left`, `right`).
    pub arm: String,
    /// `host:port` of its Modbus TCP server.
    pub addr: String,
    /// Modbus unit id.
    pub unit: u8,
    /// Poll period, s.
    pub poll_s: f64,
    /// Connect, read and write timeout, s.
    pub timeout_s: f64,
}

/// Appends `:502` (Modbus TCP's port) to a bare host.
pub fn with_default_port(host: &str) -> String {
    let bare_v6 = host.matches(':').count() > 1 && !host.starts_with('[');
    if bare_v6 {
        format!("[{host}]:502")
    } else if host
        .rsplit_once(':')
        .is_some_and(|(_, p)| p.parse::<u16>().is_ok())
    {
        host.to_string()
    } else {
        format!("{host}:502")
    }
}

/// Starts the gripper's thread; it ends when `stop` is set.
pub fn spawn_gripper(
    cfg: GripperConfig,
    commands: Receiver<GripperCommand>,
    publisher: Publisher,
    stop: Arc<AtomicBool>,
) -> std::io::Result<JoinHandle<()>> {
    std::thread::Builder::new()
        .name(format!("gripper-{}", cfg.arm))
        .spawn(move || run(cfg, commands, publisher, stop))
}

fn run(
    cfg: GripperConfig,
    commands: Receiver<GripperCommand>,
    publisher: Publisher,
    stop: Arc<AtomicBool>,
) {
    let channel = channels::gripper_status(&cfg.arm);
    let poll = Duration::from_secs_f64(cfg.poll_s.max(0.001));
    let mut client = ModbusClient::new(&cfg.addr, cfg.unit, Duration::from_secs_f64(cfg.timeout_s));
    let mut driver = GripperDriver::new();
    let mut written: Option<(Request, u64)> = None;
    let mut status: Option<Status> = None;
    let mut backoff = poll;
    let mut msg = GripperStatus {
        arm: cfg.arm.clone(),
        ..GripperStatus::default()
    };
    let mut failures = 0u64;
    while !stop.load(Ordering::Relaxed) {
        let started = Instant::now();
        while let Ok(cmd) = commands.try_recv() {
            if let Err(e) = driver.on_command(&cmd) {
                tracing::warn!(arm = %cfg.arm, error = %e, "gripper command refused");
            }
        }
        let res = exchange(&mut client, &driver, &mut written);
        let error = match res {
            Ok(s) => {
                status = Some(s);
                backoff = poll;
                None
            }
            Err(e) => {
                failures += 1;
                if failures <= 5 || failures.is_multiple_of(100) {
                    tracing::warn!(arm = %cfg.arm, addr = %cfg.addr, error = %e, failures, "gripper link");
                }
                Some(e.to_string())
            }
        };
        driver.fill_status(status.as_ref(), error.as_deref(), &mut msg);
        msg.utime = tma_bus::runtime::now_utime();
        if let Err(e) = publisher.publish(&channel, &msg) {
            tracing::warn!(error = %e, "gripper status not published");
        }
        let wait = if error.is_some() {
            let w = backoff;
            backoff = (backoff * 2).min(Duration::from_secs(1));
            w
        } else {
            poll.saturating_sub(started.elapsed())
        };
        sleep_unless_stopped(wait, &stop);
    }
}

/// One poll: read the status, write the outputs if they should change.
fn exchange(
    client: &mut ModbusClient,
    driver: &GripperDriver,
    written: &mut Option<(Request, u64)>,
) -> crate::Result<Status> {
    let mut regs = [0u16; REGISTERS];
    client.read_input_registers(0, &mut regs)?;
    let status = Status::from_registers(&regs);
    let want = driver.desired(&status);
    let connection = client.connections();
    if *written != Some((want, connection)) {
        client.write_registers(0, &want.to_registers())?;
        *written = Some((want, connection));
    }
    Ok(status)
}

fn sleep_unless_stopped(d: Duration, stop: &AtomicBool) {
    let end = Instant::now() + d;
    while !stop.load(Ordering::Relaxed) {
        let left = end.saturating_duration_since(Instant::now());
        if left.is_zero() {
            return;
        }
        std::thread::sleep(left.min(Duration::from_millis(20)));
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn bare_hosts_get_port_502() {
        assert_eq!(with_default_port("192.168.1.11"), "192.168.1.11:502");
        assert_eq!(with_default_port("gripper-left:1502"), "gripper-left:1502");
        assert_eq!(with_default_port("fe80::1"), "[fe80::1]:502");
        assert_eq!(with_default_port("[fe80::1]:503"), "[fe80::1]:503");
    }
}
