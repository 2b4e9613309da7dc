//! The bridge's gripper link against the emulated Robotiq 3-finger over
//! Modbus TCP on loopback: activation, close on an object, open; and a link
//! that throws exceptions and drops the connection is reported and retried.

mod common;

use common::{bus, Procs, Recorder};
use std::time::{Duration, Instant};
use tma_lcmtypes::tma::{GripperCommand, GripperStatus};

const BRIDGE: &str = env!("CARGO_BIN_EXE_tma-hw-bridge");
const LONG: Duration = Duration::from_secs(30);

fn gripper(p: &mut Procs, args: &[&str]) -> String {
    let mut a = vec!["--activation-s", "0.2"];
    a.extend_from_slice(args);
    common::spawn_gripper_emu(p, "gripper", &a)
}

fn command(id: i64, action: i8) -> GripperCommand {
    GripperCommand {
        utime: tma_bus::runtime::now_utime(),
        command_id: id,
        arm: "left".into(),
        action,
        position: 0.0,
        speed: 1.0,
        force: 0.5,
    }
}

/// Publishes `cmd` (again every 2 s, in case the first one was sent before
/// the bridge subscribed) until a status for it satisfies `pred`.
fn until(
    p: &Procs,
    rec: &Recorder,
    cmd: &GripperCommand,
    pred: impl Fn(&GripperStatus) -> bool,
) -> Option<GripperStatus> {
    let lcm = bus(&p.url);
    let end = Instant::now() + LONG;
    while Instant::now() < end {
        lcm.publish("GRIPPER_COMMAND_LEFT", cmd).unwrap();
        if let Some(s) =
            rec.wait::<GripperStatus>("GRIPPER_STATUS_LEFT", Duration::from_secs(2), |s| {
                s.command_id == cmd.command_id && pred(s)
            })
        {
            return Some(s);
        }
    }
    None
}

#[test]
fn the_gripper_activates_closes_on_the_object_and_opens() {
    let mut p = Procs::new("gripper");
    let addr = gripper(&mut p, &["--object-at", "150"]);
    let rec = Recorder::start(&p.url);
    let g = format!("left={addr}");
    p.spawn("bridge", BRIDGE, &["--gripper", &g], true);
    rec.wait::<GripperStatus>("GRIPPER_STATUS_LEFT", LONG, |s| {
        s.message.contains("activating") || s.state == GripperStatus::STATE_OPEN
    })
    .expect("the bridge polls the gripper");
    let s = until(&p, &rec, &command(1, GripperCommand::ACTION_CLOSE), |s| {
        s.state == GripperStatus::STATE_HOLDING
    })
    .expect("closed on the object");
    assert!(s.object_detected);
    assert_eq!(s.num_fingers, 3);
    assert!(
        s.finger_position
            .iter()
            .all(|x| (x - 150.0 / 255.0).abs() < 0.01),
        "{:?}",
        s.finger_position
    );
    let s = until(&p, &rec, &command(2, GripperCommand::ACTION_OPEN), |s| {
        s.state == GripperStatus::STATE_OPEN
    })
    .expect("opened");
    assert!(!s.object_detected);
    assert!(s.finger_position.iter().all(|x| *x == 0.0));
    // An arm without a gripper says so instead of leaving the planner waiting.
    let mut right = command(3, GripperCommand::ACTION_CLOSE);
    right.arm = "right".into();
    let lcm = bus(&p.url);
    let end = Instant::now() + LONG;
    let mut fault = None;
    while fault.is_none() && Instant::now() < end {
        lcm.publish("GRIPPER_COMMAND_RIGHT", &right).unwrap();
        fault = rec.wait::<GripperStatus>("GRIPPER_STATUS_RIGHT", Duration::from_secs(2), |s| {
            s.command_id == 3
        });
    }
    let fault = fault.expect("answered");
    assert_eq!(fault.state, GripperStatus::STATE_FAULT);
    assert!(
        fault.message.contains("no gripper configured"),
        "{}",
        fault.message
    );
    assert!(p.running("bridge"));
}

#[test]
fn exceptions_and_dropped_connections_are_reported_and_retried() {
    let mut p = Procs::new("gripper-faults");
    let addr = gripper(&mut p, &["--exception-every", "5", "--drop-every", "17"]);
    let rec = Recorder::start(&p.url);
    let g = format!("left={addr}");
    p.spawn(
        "bridge",
        BRIDGE,
        &["--gripper", &g, "--gripper-poll-s", "0.02"],
        true,
    );
    until(&p, &rec, &command(1, GripperCommand::ACTION_CLOSE), |s| {
        s.state == GripperStatus::STATE_CLOSED
    })
    .expect("closes despite the faults");
    until(&p, &rec, &command(2, GripperCommand::ACTION_OPEN), |s| {
        s.state == GripperStatus::STATE_OPEN
    })
    .expect("opens despite the faults");
    let all = rec.all::<GripperStatus>("GRIPPER_STATUS_LEFT");
    let exception = all.iter().find(|s| s.message.contains("exception 6"));
    let dropped = all.iter().find(|s| s.message.contains("link: modbus read"));
    assert!(
        exception.is_some_and(
            |s| s.state == GripperStatus::STATE_UNKNOWN && s.message.contains("retrying")
        ),
        "exception reported"
    );
    assert!(dropped.is_some(), "dropped connection reported");
    assert!(p.running("bridge"), "{}", p.stderr("bridge"));
    assert!(p.stderr("gripper").contains("dropping the connection"));
}
