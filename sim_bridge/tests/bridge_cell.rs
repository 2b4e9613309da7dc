//! `tma-sim-bridge` as a process: a pick-and-place and an arm–arm collision seen in `CELL_STATE`,
//! and the drake-iiwa-driver emulation.

mod bus;
mod common;

use std::sync::mpsc::Receiver;
use std::time::Duration;

use bus::*;
use tma_bus::{Lcm, Received};
use tma_cell::simple_round::PlanarPose;
use tma_cell::Cell;
use tma_lcmtypes::channels;
use tma_lcmtypes::drake::{LcmtIiwaCommand, LcmtIiwaStatus};
use tma_lcmtypes::tma::{ArmStatus, CellState, Contact, GripperCommand, GripperStatus};

fn cell() -> Cell {
    Cell::load(models()).expect("models")
}

/// Sends a trajectory and waits until its status says finished (progress 1, idle).
fn run(
    lcm: &mut Lcm,
    rx: &Receiver<Received<ArmStatus>>,
    arm: &str,
    id: i64,
    t: &tma_cell::trajectory::JointTrajectory,
) -> ArmStatus {
    send(lcm, &channels::arm_trajectory(arm), &from_cell(arm, id, t));
    wait_for(lcm, rx, TIMEOUT, |s| {
        assert!(
            s.trajectory_id != id || s.state != ArmStatus::STATE_REFUSED,
            "{}",
            s.message
        );
        s.trajectory_id == id && s.state == ArmStatus::STATE_IDLE && s.progress >= 1.0
    })
    .unwrap_or_else(|| panic!("trajectory {id} did not finish"))
}

fn grip(lcm: &mut Lcm, rx: &Receiver<Received<GripperStatus>>, id: i64, action: i8, want: i8) {
    let cmd = GripperCommand {
        utime: 0,
        command_id: id,
        arm: "left".into(),
        action,
        position: 0.0,
        speed: 1.0,
        force: 1.0,
    };
    send(lcm, &channels::gripper_command("left"), &cmd);
    let s = wait_for(lcm, rx, TIMEOUT, |s| s.command_id == id && s.state == want)
        .unwrap_or_else(|| panic!("gripper command {id} not answered with state {want}"));
    assert_eq!(s.num_fingers, 3);
}

/// Tolerance: the piece rests within 1 cm and 5° (modulo the box's quarter-turn symmetry) of its slot.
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
    let dir = std::env::temp_dir().join(format!("tma-sim-bridge-pnp-{}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("dir");
    let file = dir.join("red.json");
    std::fs::write(&file, format!(r#"{{"pieces":[{{"id":"red","pick":{{"x":{},"y":{},"yaw":{}}},"place":{{"x":{},"y":{},"yaw":{}}}}}]}}"#, pick.x, pick.y, pick.yaw, slot.x, slot.y, slot.yaw)).expect("scenario");
    let url = unique_url();
    let _bridge = BridgeProcess::spawn(
        &url,
        &[
            "--speed",
            "max",
            "--scenario",
            file.to_str().expect("utf-8"),
        ],
    );
    let mut lcm = Lcm::new(&url).expect("lcm");
    let (_, arm_rx) = lcm
        .inbox::<ArmStatus>(&channels::arm_status("left"))
        .expect("inbox");
    let (_, grip_rx) = lcm
        .inbox::<GripperStatus>(&channels::gripper_status("left"))
        .expect("inbox");
    let (_, cell_rx) = lcm.inbox::<CellState>(channels::CELL_STATE).expect("inbox");
    let first = wait_for(&mut lcm, &cell_rx, TIMEOUT, |_| true).expect("CELL_STATE");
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
        first.pieces.iter().filter(|p| p.id == -1).count(),
        3,
        "the unused pieces"
    );
    let arm = cell.arm("left").expect("left");
    let s0 = wait_for(&mut lcm, &arm_rx, TIMEOUT, |s| s.num_joints == 7).expect("status");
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
        &mut lcm,
        &arm_rx,
        "left",
        1,
        &p2p(&arm.home, &above_pick).then(&p2p(&above_pick, &at_pick)),
    );
    grip(
        &mut lcm,
        &grip_rx,
        1,
        GripperCommand::ACTION_CLOSE,
        GripperStatus::STATE_HOLDING,
    );
    wait_for(&mut lcm, &cell_rx, TIMEOUT, |c| {
        c.pieces.iter().any(|p| p.id == 1 && p.held_by == "left")
    })
    .expect("CELL_STATE says the left arm holds the piece");
    run(
        &mut lcm,
        &arm_rx,
        "left",
        2,
        &p2p(&at_pick, &above_pick)
            .then(&p2p(&above_pick, &above_slot))
            .then(&p2p(&above_slot, &at_slot)),
    );
    grip(
        &mut lcm,
        &grip_rx,
        2,
        GripperCommand::ACTION_OPEN,
        GripperStatus::STATE_OPEN,
    );
    let end = run(&mut lcm, &arm_rx, "left", 3, &p2p(&at_slot, &above_slot));
    let settled = wait_for(&mut lcm, &cell_rx, TIMEOUT, |c| {
        c.sim_time_s > end.bridge_time_s + 1.0
    })
    .expect("CELL_STATE");
    let p = settled.pieces.iter().find(|p| p.id == 1).expect("red");
    let (pos, q) = (p.pose.position, p.pose.quaternion);
    let err = (pos[0] - slot.x).hypot(pos[1] - slot.y);
    let yaw = 2.0 * q[3].atan2(q[0]);
    let d = (yaw - slot.yaw).rem_euclid(std::f64::consts::FRAC_PI_2);
    let dyaw = d.min(std::f64::consts::FRAC_PI_2 - d).to_degrees();
    println!("bus pick and place: {err:.4} m, {dyaw:.2} deg from the slot");
    assert!(err < 0.01 && dyaw < 5.0, "{err} m, {dyaw} deg");
    assert_eq!(p.held_by, "");
}

#[test]
fn arms_driven_into_each_other_show_an_arm_arm_contact_naming_both_links() {
    let cell = cell();
    let url = unique_url();
    let _bridge = BridgeProcess::spawn(&url, &["--speed", "max"]);
    let mut lcm = Lcm::new(&url).expect("lcm");
    let (_, cell_rx) = lcm.inbox::<CellState>(channels::CELL_STATE).expect("inbox");
    let (_, arm_rx) = lcm
        .inbox::<ArmStatus>(&channels::arm_status("right"))
        .expect("inbox");
    wait_for(&mut lcm, &arm_rx, TIMEOUT, |s| s.num_joints == 7).expect("status");
    let first = wait_for(&mut lcm, &cell_rx, TIMEOUT, |_| true).expect("CELL_STATE");
    assert!(first
        .contacts
        .iter()
        .all(|c| c.kind != Contact::KIND_ARM_ARM));
    for name in ["left", "right"] {
        let arm = cell.arm(name).expect("arm");
        let toward = common::lean_towards_the_middle(arm);
        send(
            &lcm,
            &channels::arm_trajectory(name),
            &smooth(name, 7, &arm.home, &toward, 3.0, 31),
        );
    }
    let hit = wait_for(&mut lcm, &cell_rx, TIMEOUT, |c| {
        c.contacts.iter().any(|c| c.kind == Contact::KIND_ARM_ARM)
    })
    .expect("an arm-arm contact");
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
/// 0.25 s of the first status is refused (the arm stays); later ones move the arms.
#[test]
fn the_iiwa_driver_emulation_publishes_status_and_follows_commands() {
    let url = unique_url();
    let _bridge = BridgeProcess::spawn(&url, &["--speed", "1.0", "--iiwa-driver"]);
    let mut lcm = Lcm::new(&url).expect("lcm");
    let (_, rx) = lcm
        .inbox::<LcmtIiwaStatus>(channels::IIWA_STATUS)
        .expect("inbox");
    let (_, arm_rx) = lcm
        .inbox::<ArmStatus>(&channels::arm_status("left"))
        .expect("inbox");
    let first = wait_for(&mut lcm, &rx, TIMEOUT, |_| true).expect("IIWA_STATUS");
    assert_eq!(first.num_joints, 14);
    assert!(first.utime > 0);
    let q0 = first.joint_position_measured.clone();
    let mut target = q0.clone();
    target[0] += 0.2;
    target[10] -= 0.2;
    let cmd = |q: &[f64]| LcmtIiwaCommand {
        utime: 0,
        num_joints: 14,
        joint_position: q.to_vec(),
        num_torques: 0,
        joint_torque: vec![],
    };
    send(&lcm, channels::IIWA_COMMAND, &cmd(&target));
    let wall0 = std::time::Instant::now();
    let mut stamps = vec![first.utime];
    let early = wait_for(&mut lcm, &rx, TIMEOUT, |s| {
        stamps.push(s.utime);
        s.utime > first.utime + 200_000
    })
    .expect("statuses");
    let wall = wall0.elapsed().as_secs_f64();
    assert!(
        wall > 0.15,
        "--speed 1.0: 0.2 s of bridge time in {wall} s of wall time"
    );
    assert!(
        max_abs_diff(&early.joint_position_measured, &q0) < 1e-3,
        "an early command moved the arms"
    );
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
    wait_for(&mut lcm, &rx, TIMEOUT, |s| s.utime > first.utime + 300_000).expect("past the guard");
    let publisher = lcm.publisher();
    let moved = wait_for(&mut lcm, &rx, TIMEOUT, |s| {
        // Latest command wins: keep sending it, as a driver client does every cycle.
        publisher
            .publish(channels::IIWA_COMMAND, &cmd(&target))
            .expect("publish");
        max_abs_diff(&s.joint_position_measured, &target) < 0.01
    });
    let _ = moved.expect("the arms reach the commanded setpoints");
    let st = wait_for(&mut lcm, &arm_rx, Duration::from_secs(30), |s| {
        s.state == ArmStatus::STATE_HOLDING
    })
    .expect("ARM_STATUS");
    assert!(st.message.contains("IIWA_COMMAND"), "{}", st.message);
}
