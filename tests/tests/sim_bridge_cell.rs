//! `tma-sim-bridge` as a process on a udpm URL of its own per test: a
//! pick-and-place and an arm–arm collision seen in `CELL_STATE`, and the
//! drake-iiwa-driver emulation (`IIWA_STATUS` timing, the start-up guard,
//! commands followed).

use std::time::{Duration, Instant};
use tma_cell::scenario::Scenario;
use tma_cell::simple_round::PlanarPose;
use tma_cell::Cell;
use tma_cli::cell_judge::{is_placed, targets, yaw_error, yaw_of};
use tma_integration_tests::cell_tasks::MODELS;
use tma_integration_tests::moves::{cubic, max_abs_diff};
use tma_integration_tests::sim::{bridge, first_status, TIMEOUT};
use tma_integration_tests::{log_dir, Recorder};
use tma_lcmtypes::channels;
use tma_lcmtypes::drake::{LcmtIiwaCommand, LcmtIiwaStatus};
use tma_lcmtypes::tma::{ArmStatus, CellState, Contact, GripperCommand, GripperStatus};
use tma_wire::convert::trajectory_to_msg;

fn cell() -> Cell {
    Cell::load(MODELS).expect("models")
}

/// Sends `t` as trajectory `id` of `arm` and waits until its status says
/// finished (progress 1, idle); a refusal fails the test with its reason.
fn run(bus: &Recorder, arm: &str, id: i64, t: &tma_cell::trajectory::JointTrajectory) -> ArmStatus {
    let msg = tma_lcmtypes::tma::JointTrajectory {
        trajectory_id: id,
        ..trajectory_to_msg(t, arm)
    };
    bus.publish(&channels::arm_trajectory(arm), &msg);
    bus.wait_for::<ArmStatus>(&channels::arm_status(arm), TIMEOUT, |s| {
        assert!(
            s.trajectory_id != id || s.state != ArmStatus::STATE_REFUSED,
            "{}",
            s.message
        );
        s.trajectory_id == id && s.state == ArmStatus::STATE_IDLE && s.progress >= 1.0
    })
    .unwrap_or_else(|| panic!("trajectory {id} did not finish"))
}

/// Sends gripper command `id` (`action`) to the left gripper and waits for
/// its status in state `want`, from a three-finger gripper.
fn grip(bus: &Recorder, id: i64, action: i8, want: i8) {
    let cmd = GripperCommand {
        utime: 0,
        command_id: id,
        arm: "left".into(),
        action,
        position: 0.0,
        speed: 1.0,
        force: 1.0,
        ..Default::default()
    };
    bus.publish(&channels::gripper_command("left"), &cmd);
    let s = bus
        .wait_for::<GripperStatus>(&channels::gripper_status("left"), TIMEOUT, |s| {
            s.command_id == id && s.state == want
        })
        .unwrap_or_else(|| panic!("gripper command {id} not answered with state {want}"));
    assert_eq!(s.num_fingers, 3);
}

/// The first `CELL_STATE` satisfying `pred`.
fn cell_state(bus: &Recorder, pred: impl Fn(&CellState) -> bool) -> Option<CellState> {
    bus.wait_for::<CellState>(channels::CELL_STATE, TIMEOUT, pred)
}

/// An arm's home with joint 2 at ±1.2 rad and joint 4 straight, the sign that
/// moves its TCP towards x = 0: the arm leans towards the other one. (The
/// sim bridge's in-process collision test leans the arms the same way.)
fn lean_towards_the_middle(arm: &tma_cell::Arm) -> [f64; 7] {
    let lean = |sign: f64| {
        let mut q = arm.home;
        q[1] = sign * 1.2;
        q[3] = 0.0;
        q
    };
    if arm.fk_tcp(&lean(1.0)).p.x.abs() < arm.fk_tcp(&lean(-1.0)).p.x.abs() {
        lean(1.0)
    } else {
        lean(-1.0)
    }
}

/// The piece ends placed as `tma run` judges it (`cell_judge::is_placed`),
/// and within 1 cm and 5° of its slot, tighter than the judge (the yaw modulo
/// the piece's symmetry, as the judge takes it: `cell_judge::yaw_error`).
#[test]
fn a_pick_and_place_over_the_bus_puts_the_piece_in_its_slot() {
    let cell = cell();
    let (pick, slot) = (
        PlanarPose {
            x: -0.12,
            y: 0.08,
            yaw: 0.4,
        },
        PlanarPose {
            x: -0.1,
            y: 0.4,
            yaw: 0.0,
        },
    );
    let file = log_dir("sim_pick_place").join("red.json");
    std::fs::write(&file, format!(r#"{{"pieces":[{{"id":"red","pick":{{"x":{},"y":{},"yaw":{}}},"place":{{"x":{},"y":{},"yaw":{}}}}}]}}"#, pick.x, pick.y, pick.yaw, slot.x, slot.y, slot.yaw)).expect("scenario");
    let scenario = file.to_str().expect("utf-8");
    let (procs, bus) = bridge(
        "sim_pick_place",
        &["--speed", "max", "--scenario", scenario],
    );
    let first = cell_state(&bus, |_| true)
        .unwrap_or_else(|| panic!("no CELL_STATE: {}", procs.stderr_of("sim")));
    let red = first
        .pieces
        .iter()
        .find(|p| p.id == 1)
        .expect("piece 1 (red)");
    assert!(
        (red.pose.position[0] - pick.x).abs() < 1e-3
            && (red.pose.position[1] - pick.y).abs() < 1e-3
    );
    assert_eq!(
        first.pieces.len(),
        1,
        "the model holds the task's one piece and nothing else"
    );
    let arm = cell.arm("left").expect("left");
    let s0 = first_status(&procs, &bus, "left");
    assert!(
        max_abs_diff(&s0.position, &arm.home) < 1e-3,
        "starts at home"
    );
    let ik = |pose, seed: &[f64; 7]| arm.solve(&cell, &pose, seed).expect("reachable");
    let above_pick = ik(cell.approach_pose(pick.x, pick.y, pick.yaw), &arm.home);
    let at_pick = ik(cell.grasp_pose(pick.x, pick.y, pick.yaw), &above_pick);
    let above_slot = ik(cell.approach_pose(slot.x, slot.y, slot.yaw), &above_pick);
    let at_slot = ik(cell.grasp_pose(slot.x, slot.y, slot.yaw), &above_slot);
    let p2p = |a: &[f64; 7], b: &[f64; 7]| arm.point_to_point(a, b, 0.3, 0.3);
    run(
        &bus,
        "left",
        1,
        &p2p(&arm.home, &above_pick).then(&p2p(&above_pick, &at_pick)),
    );
    grip(
        &bus,
        1,
        GripperCommand::ACTION_CLOSE,
        GripperStatus::STATE_HOLDING,
    );
    cell_state(&bus, |c| {
        c.pieces.iter().any(|p| p.id == 1 && p.held_by == "left")
    })
    .expect("CELL_STATE says the left arm holds the piece");
    run(
        &bus,
        "left",
        2,
        &p2p(&at_pick, &above_pick)
            .then(&p2p(&above_pick, &above_slot))
            .then(&p2p(&above_slot, &at_slot)),
    );
    grip(
        &bus,
        2,
        GripperCommand::ACTION_OPEN,
        GripperStatus::STATE_OPEN,
    );
    let end = run(&bus, "left", 3, &p2p(&at_slot, &above_slot));
    let settled = cell_state(&bus, |c| c.sim_time_s > end.bridge_time_s + 1.0).expect("CELL_STATE");
    let p = settled.pieces.iter().find(|p| p.id == 1).expect("red");
    let (pos, q) = (p.pose.position, p.pose.quaternion);
    let err = (pos[0] - slot.x).hypot(pos[1] - slot.y);
    let dyaw = yaw_error(yaw_of(&q), slot.yaw, cell.piece_symmetry()).to_degrees();
    println!("bus pick and place: {err:.4} m, {dyaw:.2} deg from the slot");
    assert!(err < 0.01 && dyaw < 5.0, "{err} m, {dyaw} deg");
    let scenario = Scenario::load(&file).expect("scenario");
    let target = &targets(&cell, &scenario)[0];
    assert!(
        is_placed(target, p),
        "not placed by the judge: {p:?}, {target:?}"
    );
    assert_eq!(p.held_by, "");
}

#[test]
fn arms_driven_into_each_other_show_an_arm_arm_contact_naming_both_links() {
    let cell = cell();
    let (procs, bus) = bridge("sim_arm_arm", &["--speed", "max"]);
    first_status(&procs, &bus, "right");
    let first = cell_state(&bus, |_| true).expect("CELL_STATE");
    assert!(first
        .contacts
        .iter()
        .all(|c| c.kind != Contact::KIND_ARM_ARM));
    for name in ["left", "right"] {
        let arm = cell.arm(name).expect("arm");
        let toward = lean_towards_the_middle(arm);
        bus.publish(
            &channels::arm_trajectory(name),
            &cubic(7, name, &arm.home, &toward, 3.0, 31, 0),
        );
    }
    let hit = cell_state(&bus, |c| {
        c.contacts.iter().any(|c| c.kind == Contact::KIND_ARM_ARM)
    })
    .unwrap_or_else(|| panic!("an arm-arm contact: {}", procs.stderr_of("sim")));
    let c = hit
        .contacts
        .iter()
        .find(|c| c.kind == Contact::KIND_ARM_ARM)
        .expect("contact");
    let mut names = [c.body_a.clone(), c.body_b.clone()];
    names.sort();
    println!(
        "bus arm-arm contact at {:.3} s: {names:?}, depth {:.4} m",
        hit.sim_time_s, c.depth_m
    );
    assert!(
        names[0].starts_with("left_") && names[1].starts_with("right_"),
        "{names:?}"
    );
}

/// `--iiwa-driver`: 14 joints every ~5 ms of the bridge clock; a command within
/// 0.25 s of the first status is refused (the arm stays, the log says why);
/// later ones move the arms.
#[test]
fn the_iiwa_driver_emulation_publishes_status_and_follows_commands() {
    let (procs, bus) = bridge("sim_iiwa_driver", &["--speed", "1.0", "--iiwa-driver"]);
    let status = |pred: &dyn Fn(&LcmtIiwaStatus) -> bool| {
        bus.wait_for::<LcmtIiwaStatus>(channels::IIWA_STATUS, TIMEOUT, pred)
    };
    let first =
        status(&|_| true).unwrap_or_else(|| panic!("no IIWA_STATUS: {}", procs.stderr_of("sim")));
    assert_eq!(first.num_joints, 14);
    assert!(first.utime > 0);
    let q0 = first.joint_position_measured.clone();
    let mut target = q0.clone();
    target[0] += 0.2;
    target[10] -= 0.2;
    let cmd = LcmtIiwaCommand {
        utime: 0,
        num_joints: 14,
        joint_position: target.clone(),
        num_torques: 0,
        joint_torque: vec![],
    };
    bus.publish(channels::IIWA_COMMAND, &cmd);
    let wall0 = Instant::now();
    let early = status(&|s| s.utime > first.utime + 200_000).expect("statuses");
    let wall = wall0.elapsed().as_secs_f64();
    assert!(
        wall > 0.15,
        "--speed 1.0: 0.2 s of bridge time in {wall} s of wall time"
    );
    assert!(
        max_abs_diff(&early.joint_position_measured, &q0) < 1e-3,
        "an early command moved the arms"
    );
    let log = procs.stderr_of("sim");
    assert!(
        log.contains("start guard"),
        "the early command not logged: {log}"
    );
    let stamps: Vec<i64> = bus
        .decoded::<LcmtIiwaStatus>(channels::IIWA_STATUS)
        .iter()
        .map(|s| s.utime)
        .filter(|&u| u >= first.utime && u <= early.utime)
        .collect();
    let gaps: Vec<i64> = stamps.windows(2).map(|w| w[1] - w[0]).collect();
    let mean = (stamps[stamps.len() - 1] - stamps[0]) as f64 / gaps.len() as f64;
    println!(
        "IIWA_STATUS: {} gaps, mean {mean:.0} µs, min {:?}, max {:?}",
        gaps.len(),
        gaps.iter().min(),
        gaps.iter().max()
    );
    assert!((mean - 5000.0).abs() < 250.0, "mean spacing {mean} µs");
    assert!(gaps.iter().all(|&g| (3000..=7000).contains(&g)), "{gaps:?}");
    status(&|s| s.utime > first.utime + 300_000).expect("past the guard");
    // Latest command wins: keep sending it, as a driver client does every cycle.
    bus.publish_until(
        channels::IIWA_COMMAND,
        &cmd,
        Duration::from_millis(10),
        channels::IIWA_STATUS,
        TIMEOUT,
        |s: &LcmtIiwaStatus| max_abs_diff(&s.joint_position_measured, &target) < 0.01,
    )
    .expect("the arms reach the commanded setpoints");
    let st = bus
        .wait_for::<ArmStatus>(
            &channels::arm_status("left"),
            Duration::from_secs(30),
            |s| s.state == ArmStatus::STATE_HOLDING,
        )
        .expect("ARM_STATUS");
    assert!(st.message.contains("IIWA_COMMAND"), "{}", st.message);
}
