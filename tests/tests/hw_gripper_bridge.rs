//! The hardware bridge's gripper link against the emulated Robotiq 3-finger
//! over Modbus TCP on loopback, on a udpm URL of their own per test:
//! activation, close on an object, open; and a link that throws exceptions
//! and drops the connection is reported and retried.

use std::time::Duration;
use tma_integration_tests::{hw, unique_url, Processes, Recorder};
use tma_lcmtypes::tma::{GripperCommand, GripperStatus};

const BRIDGE: &str = "tma-hw-bridge";
const LONG: Duration = Duration::from_secs(30);

fn gripper(p: &mut Processes, args: &[&str]) -> String {
    let mut a = vec!["--activation-s", "0.2"];
    a.extend_from_slice(args);
    hw::spawn_gripper_emu(p, "gripper", &a)
}

/// Publishes `cmd` for `arm` (again every 2 s, in case the first one was
/// sent before the bridge subscribed) until a status for it satisfies `pred`.
fn until(
    rec: &Recorder,
    cmd: &GripperCommand,
    pred: impl Fn(&GripperStatus) -> bool,
) -> Option<GripperStatus> {
    let arm = cmd.arm.to_uppercase();
    rec.publish_until(
        &format!("GRIPPER_COMMAND_{arm}"),
        cmd,
        Duration::from_secs(2),
        &format!("GRIPPER_STATUS_{arm}"),
        LONG,
        |s: &GripperStatus| s.command_id == cmd.command_id && pred(s),
    )
}

#[test]
fn the_gripper_activates_closes_on_the_object_and_opens() {
    let url = unique_url();
    let mut p = Processes::new("gripper", &url);
    let addr = gripper(&mut p, &["--object-at", "150"]);
    let rec = Recorder::start(&url);
    let g = format!("left={addr}");
    p.spawn("bridge", BRIDGE, &["--gripper", &g]);
    rec.wait_for::<GripperStatus>("GRIPPER_STATUS_LEFT", LONG, |s| {
        s.message.contains("activating") || s.state == GripperStatus::STATE_OPEN
    })
    .expect("the bridge polls the gripper");
    let s = until(
        &rec,
        &hw::gripper_command(1, "left", GripperCommand::ACTION_CLOSE),
        |s| s.state == GripperStatus::STATE_HOLDING,
    )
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
    let s = until(
        &rec,
        &hw::gripper_command(2, "left", GripperCommand::ACTION_OPEN),
        |s| s.state == GripperStatus::STATE_OPEN,
    )
    .expect("opened");
    assert!(!s.object_detected);
    assert!(s.finger_position.iter().all(|x| *x == 0.0));
    // An arm without a gripper says so instead of leaving the planner waiting.
    let fault = until(
        &rec,
        &hw::gripper_command(3, "right", GripperCommand::ACTION_CLOSE),
        |_| true,
    )
    .expect("answered");
    assert_eq!(fault.state, GripperStatus::STATE_FAULT);
    assert!(
        fault.message.contains("no gripper configured"),
        "{}",
        fault.message
    );
    assert!(p.is_running("bridge"));
}

#[test]
fn exceptions_and_dropped_connections_are_reported_and_retried() {
    let url = unique_url();
    let mut p = Processes::new("gripper-faults", &url);
    let addr = gripper(&mut p, &["--exception-every", "5", "--drop-every", "17"]);
    let rec = Recorder::start(&url);
    let g = format!("left={addr}");
    p.spawn(
        "bridge",
        BRIDGE,
        &["--gripper", &g, "--gripper-poll-s", "0.02"],
    );
    until(
        &rec,
        &hw::gripper_command(1, "left", GripperCommand::ACTION_CLOSE),
        |s| s.state == GripperStatus::STATE_CLOSED,
    )
    .expect("closes despite the faults");
    until(
        &rec,
        &hw::gripper_command(2, "left", GripperCommand::ACTION_OPEN),
        |s| s.state == GripperStatus::STATE_OPEN,
    )
    .expect("opens despite the faults");
    let all = rec.decoded::<GripperStatus>("GRIPPER_STATUS_LEFT");
    let exception = all.iter().find(|s| s.message.contains("exception 6"));
    let dropped = all.iter().find(|s| s.message.contains("link: modbus read"));
    assert!(
        exception.is_some_and(
            |s| s.state == GripperStatus::STATE_UNKNOWN && s.message.contains("retrying")
        ),
        "exception reported"
    );
    assert!(dropped.is_some(), "dropped connection reported");
    assert!(p.is_running("bridge"), "{}", p.stderr_of("bridge"));
    assert!(p.stderr_of("gripper").contains("dropping the connection"));
}
