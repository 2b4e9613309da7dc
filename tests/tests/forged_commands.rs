//! Commands nobody in the cell signed, as separate processes on a udpm URL
//! of their own:
//!
//! * the hardware bridge (emulated driver on a controller clock, emulated
//!   grippers) refuses an unsigned trajectory, one signed with another key
//!   (forged), one with a bit changed after signing (tampered), the same
//!   signed bytes again and one signed for another session (replayed), an
//!   unsigned gripper command and an unsigned e-stop release; each with a log
//!   line and a count in `ARM_STATUS`; the arm never moves, and it still
//!   obeys an unsigned e-stop engage and the authenticated release;
//! * the sim bridge takes an unsigned trajectory and says so, and refuses a
//!   forged one.

use std::time::Duration;
use tma_auth::{Key, Signer};
use tma_integration_tests::signing::signer;
use tma_integration_tests::{hw, sim, unique_url, Processes, Recorder};
use tma_lcmtypes::drake::LcmtIiwaStatus;
use tma_lcmtypes::tma::{ArmStatus, Estop, GripperCommand, GripperStatus, Heartbeat};
use tma_lcmtypes::Message;

const LONG: Duration = Duration::from_secs(30);
const TRAJ: &str = "ARM_TRAJECTORY_LEFT";
const STATUS: &str = "ARM_STATUS_LEFT";

fn estop(engaged: bool) -> Estop {
    Estop {
        utime: tma_bus::runtime::now_utime(),
        engaged,
        source: "forged_commands".into(),
        reason: "test".into(),
        ..Default::default()
    }
}

#[test]
fn the_hardware_bridge_refuses_what_the_cell_did_not_sign_and_nothing_moves() {
    let url = unique_url();
    let mut p = Processes::new("forged_commands_hw", &url);
    let bus = Recorder::start(&url);
    hw::emulated_cell(&mut p, &bus, &[]);
    let st = bus
        .wait_for::<ArmStatus>(STATUS, LONG, |s| s.num_joints == 7 && s.session != 0)
        .expect("a status with the bridge's session");
    let (q0, session) = (st.position.clone(), st.session);
    let mut to = q0.clone();
    to[0] += 0.1;
    let mv = |id| hw::segment(id, "left", &q0, &to, 1.0, 0);

    bus.publish_unsigned(TRAJ, &mv(11));
    let mut forged = mv(12);
    let intruder = Signer::new(Key::generate().unwrap(), "global-motion-planner");
    intruder.sign(&mut forged, session).unwrap();
    bus.publish_unsigned(TRAJ, &forged);
    let mut tampered = mv(13);
    signer().sign(&mut tampered, session).unwrap();
    let mut bytes = tampered.encode().unwrap();
    let mid = bytes.len() / 2; // inside the joint positions
    bytes[mid] ^= 0x10;
    bus.publish_raw(TRAJ, &bytes);
    let mut elsewhere = mv(14);
    signer().sign(&mut elsewhere, session + 1).unwrap();
    bus.publish_unsigned(TRAJ, &elsewhere);
    // A signed hold where the arm is: taken; its bytes again: not newer.
    let mut hold = hw::segment(15, "left", &q0, &q0, 0.5, 0);
    signer().sign(&mut hold, session).unwrap();
    bus.publish_unsigned(TRAJ, &hold);
    assert!(
        bus.wait_for::<ArmStatus>(STATUS, LONG, |s| s.trajectory_id == 15)
            .is_some(),
        "the authenticated hold was not taken: {}",
        p.stderr_of("bridge")
    );
    bus.publish_unsigned(TRAJ, &hold);
    bus.publish_unsigned(
        "GRIPPER_COMMAND_LEFT",
        &hw::gripper_command(21, "left", GripperCommand::ACTION_CLOSE),
    );

    let counted = bus.wait_for::<ArmStatus>(STATUS, LONG, |s| {
        s.refused_unsigned >= 2 && s.refused_forged >= 2 && s.refused_replayed >= 2
    });
    let log = p.stderr_of("bridge");
    let counted = counted.unwrap_or_else(|| panic!("refusals not counted: {log}"));
    assert_eq!(
        (
            counted.refused_unsigned,
            counted.refused_forged,
            counted.refused_replayed
        ),
        (2, 2, 2),
        "{log}"
    );
    for word in [
        "unsigned:",
        "forged:",
        "replayed: for session",
        "replayed: sequence",
    ] {
        assert!(log.contains(word), "no {word:?} in the bridge's log: {log}");
    }
    // The unsigned e-stop engage is obeyed; its unsigned release is not, the signed one is.
    bus.publish_unsigned("TMA_ESTOP", &estop(true));
    let holding = |h: &Heartbeat| h.name == "tma-hw-bridge" && h.state.starts_with("holding");
    assert!(bus
        .wait_for::<Heartbeat>("TMA_HEARTBEAT", LONG, holding)
        .is_some());
    bus.publish_unsigned("TMA_ESTOP", &estop(false));
    assert!(bus
        .wait_for::<ArmStatus>(STATUS, LONG, |s| s.refused_unsigned == 3)
        .is_some());
    bus.clear();
    std::thread::sleep(Duration::from_millis(500));
    assert!(
        bus.decoded::<Heartbeat>("TMA_HEARTBEAT")
            .iter()
            .filter(|h| h.name == "tma-hw-bridge")
            .all(holding),
        "an unsigned release released the e-stop"
    );
    bus.publish("TMA_ESTOP", &estop(false));
    assert!(
        bus.wait_heartbeat("tma-hw-bridge", Some("ready"), LONG),
        "the authenticated release did not release: {}",
        p.stderr_of("bridge")
    );

    // Nothing moved, no refused trajectory showed, no gripper moved.
    let statuses = bus.decoded::<ArmStatus>(STATUS);
    assert!(statuses
        .iter()
        .all(|s| ![11, 12, 13, 14].contains(&s.trajectory_id)));
    for s in bus.decoded::<LcmtIiwaStatus>("IIWA_STATUS") {
        assert!(
            (s.joint_position_measured[0] - q0[0]).abs() < 1e-3,
            "the left arm moved: {} vs {}",
            s.joint_position_measured[0],
            q0[0]
        );
    }
    assert!(bus
        .decoded::<GripperStatus>("GRIPPER_STATUS_LEFT")
        .iter()
        .all(|g| g.command_id != 21));
}

#[test]
fn the_sim_bridge_takes_unsigned_commands_and_says_so_but_refuses_forged_ones() {
    let (procs, bus) = sim::bridge("forged_commands_sim", &["--speed", "max"]);
    let st = sim::first_status(&procs, &bus, "left");
    let mut to = st.position.clone();
    to[0] += 0.05;
    let mut forged = hw::segment(31, "left", &st.position, &to, 0.5, 0);
    Signer::new(Key::generate().unwrap(), "x")
        .sign(&mut forged, st.session)
        .unwrap();
    bus.publish_unsigned(TRAJ, &forged);
    assert!(bus
        .wait_for::<ArmStatus>(STATUS, sim::TIMEOUT, |s| s.refused_forged == 1)
        .is_some());
    bus.publish_unsigned(TRAJ, &hw::segment(32, "left", &st.position, &to, 0.5, 0));
    assert!(
        bus.wait_for::<ArmStatus>(STATUS, sim::TIMEOUT, |s| s.trajectory_id == 32
            && s.state != ArmStatus::STATE_REFUSED)
            .is_some(),
        "{}",
        procs.stderr_of("sim")
    );
    let log = procs.stderr_of("sim");
    assert!(log.contains("trajectory: unsigned"), "{log}");
    assert!(log.contains("trajectory refused: forged"), "{log}");
    assert!(bus
        .decoded::<ArmStatus>(STATUS)
        .iter()
        .all(|s| s.trajectory_id != 31));
}
