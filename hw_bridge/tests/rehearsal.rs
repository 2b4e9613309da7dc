//! A scripted pick-and-place on both arms through the bridge, against the
//! emulated driver and two emulated grippers — what the global motion
//! planner will do, step by step: move both arms to their picks, close on
//! the pieces, move to the places, open, go home. Commands never jump,
//! every step finishes, the emulators never abort.

mod common;

use common::{bus, Procs, Recorder};
use std::time::{Duration, Instant};
use tma_lcmtypes::drake::LcmtIiwaCommand;
use tma_lcmtypes::tma::{ArmStatus, GripperCommand, GripperStatus, JointTrajectory};

const BRIDGE: &str = env!("CARGO_BIN_EXE_tma-hw-bridge");
const DRIVER: &str = env!("CARGO_BIN_EXE_tma-iiwa-driver-emu");
const LONG: Duration = Duration::from_secs(30);
const ARMS: [&str; 2] = ["left", "right"];

/// A rest-to-rest move from `from` to `to` in `dur` s (three samples).
fn segment(id: i64, arm: &str, from: &[f64], to: &[f64], dur: f64) -> JointTrajectory {
    let mid: Vec<f64> = from.iter().zip(to).map(|(a, b)| 0.5 * (a + b)).collect();
    let vmid: Vec<f64> = from
        .iter()
        .zip(to)
        .map(|(a, b)| 1.5 * (b - a) / dur)
        .collect();
    JointTrajectory {
        utime: tma_bus::runtime::now_utime(),
        trajectory_id: id,
        arm: arm.into(),
        start_utime: 0,
        num_points: 3,
        num_joints: 7,
        time_s: vec![0.0, dur / 2.0, dur],
        position: vec![from.to_vec(), mid, to.to_vec()],
        velocity: vec![vec![0.0; 7], vmid, vec![0.0; 7]],
    }
}

fn last_status(rec: &Recorder, arm: &str) -> ArmStatus {
    let ch = format!("ARM_STATUS_{}", arm.to_uppercase());
    rec.wait::<ArmStatus>(&ch, LONG, |s| s.num_joints == 7)
        .expect("arm status");
    rec.all::<ArmStatus>(&ch).pop().expect("arm status")
}

/// Both arms move by `delta` (per arm) and the step waits for both to finish.
fn move_both(p: &Procs, rec: &Recorder, id: i64, delta: [[f64; 7]; 2]) {
    let lcm = bus(&p.url);
    for (k, arm) in ARMS.iter().enumerate() {
        let from = last_status(rec, arm).commanded;
        let to: Vec<f64> = from.iter().zip(&delta[k]).map(|(a, d)| a + d).collect();
        let ch = format!("ARM_TRAJECTORY_{}", arm.to_uppercase());
        lcm.publish(&ch, &segment(id + k as i64, arm, &from, &to, 1.0))
            .unwrap();
    }
    for (k, arm) in ARMS.iter().enumerate() {
        let ch = format!("ARM_STATUS_{}", arm.to_uppercase());
        let done = rec.wait::<ArmStatus>(&ch, LONG, |s| {
            s.trajectory_id == id + k as i64
                && s.state == ArmStatus::STATE_IDLE
                && s.progress == 1.0
        });
        let last = rec.all::<ArmStatus>(&ch).pop();
        assert!(
            done.is_some(),
            "{arm} step {id} did not finish: {:?}",
            last.map(|s| s.message)
        );
    }
}

/// Both grippers do `action` and the step waits for `state`.
fn grip_both(p: &Procs, rec: &Recorder, id: i64, action: i8, state: i8) {
    let lcm = bus(&p.url);
    for arm in ARMS {
        let cmd = GripperCommand {
            utime: tma_bus::runtime::now_utime(),
            command_id: id,
            arm: arm.into(),
            action,
            position: 0.0,
            speed: 1.0,
            force: 0.5,
        };
        let ch = format!("GRIPPER_STATUS_{}", arm.to_uppercase());
        let end = Instant::now() + LONG;
        let mut ok = false;
        while !ok && Instant::now() < end {
            lcm.publish(&format!("GRIPPER_COMMAND_{}", arm.to_uppercase()), &cmd)
                .unwrap();
            ok = rec
                .wait::<GripperStatus>(&ch, Duration::from_secs(2), |s| {
                    s.command_id == id && s.state == state
                })
                .is_some();
        }
        assert!(ok, "{arm} gripper step {id} did not reach state {state}");
    }
}

#[test]
fn a_scripted_pick_and_place_runs_on_both_arms() {
    let mut p = Procs::new("rehearsal");
    let rec = Recorder::start(&p.url);
    let args = ["--activation-s", "0.2", "--object-at", "140"];
    let gl = common::spawn_gripper_emu(&mut p, "gripper-left", &args);
    let gr = common::spawn_gripper_emu(&mut p, "gripper-right", &args);
    p.spawn("driver", DRIVER, &[], true);
    let (gl, gr) = (format!("left={gl}"), format!("right={gr}"));
    p.spawn(
        "bridge",
        BRIDGE,
        &["--stale-after-s", "0.5", "--gripper", &gl, "--gripper", &gr],
        true,
    );
    rec.wait::<LcmtIiwaCommand>("IIWA_COMMAND", LONG, |_| true)
        .expect("bridge commanding");
    let home = [
        last_status(&rec, "left").commanded,
        last_status(&rec, "right").commanded,
    ];
    grip_both(
        &p,
        &rec,
        1,
        GripperCommand::ACTION_OPEN,
        GripperStatus::STATE_OPEN,
    );
    let to_pick = [
        [0.3, 0.2, 0.0, -0.3, 0.0, 0.2, 0.0],
        [-0.3, 0.2, 0.0, -0.3, 0.0, 0.2, 0.0],
    ];
    let to_place = [
        [-0.5, -0.1, 0.1, 0.2, 0.0, 0.0, 0.3],
        [0.5, -0.1, -0.1, 0.2, 0.0, 0.0, -0.3],
    ];
    move_both(&p, &rec, 10, to_pick);
    grip_both(
        &p,
        &rec,
        2,
        GripperCommand::ACTION_CLOSE,
        GripperStatus::STATE_HOLDING,
    );
    move_both(&p, &rec, 20, to_place);
    grip_both(
        &p,
        &rec,
        3,
        GripperCommand::ACTION_OPEN,
        GripperStatus::STATE_OPEN,
    );
    // Home: undo both moves.
    let back = std::array::from_fn(|k| std::array::from_fn(|j| -(to_pick[k][j] + to_place[k][j])));
    move_both(&p, &rec, 30, back);
    for (k, arm) in ARMS.iter().enumerate() {
        let s = last_status(&rec, arm);
        for (j, (q, h)) in s.position.iter().zip(&home[k]).enumerate() {
            assert!((q - h).abs() < 1e-6, "{arm} joint {j} not home");
        }
    }
    common::assert_no_jumps(&rec.all::<LcmtIiwaCommand>("IIWA_COMMAND"));
    for label in ["driver", "bridge", "gripper-left", "gripper-right"] {
        assert!(p.running(label), "{label} exited: {}", p.stderr(label));
    }
}
