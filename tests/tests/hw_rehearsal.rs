//! A scripted pick-and-place on both arms through the hardware bridge,
//! against the emulated driver and two emulated grippers on a udpm URL of
//! their own — what the global motion planner will do, step by step: move
//! both arms to their picks, close on the pieces, move to the places, open,
//! go home. Commands never jump, every step finishes, the emulators never
//! abort.

use std::time::Duration;
use tma_integration_tests::{hw, unique_url, Processes, Recorder};
use tma_lcmtypes::drake::LcmtIiwaCommand;
use tma_lcmtypes::tma::{ArmStatus, GripperCommand, GripperStatus};

const BRIDGE: &str = "tma-hw-bridge";
const DRIVER: &str = "tma-iiwa-driver-emu";
const LONG: Duration = Duration::from_secs(30);
const ARMS: [&str; 2] = ["left", "right"];

fn last_status(rec: &Recorder, arm: &str) -> ArmStatus {
    let ch = format!("ARM_STATUS_{}", arm.to_uppercase());
    rec.wait_for::<ArmStatus>(&ch, LONG, |s| s.num_joints == 7)
        .expect("arm status");
    rec.decoded::<ArmStatus>(&ch).pop().expect("arm status")
}

/// Both arms move by `delta` (per arm) and the step waits for both to finish.
fn move_both(rec: &Recorder, id: i64, delta: [[f64; 7]; 2]) {
    for (k, arm) in ARMS.iter().enumerate() {
        let from = last_status(rec, arm).commanded;
        let to: Vec<f64> = from.iter().zip(&delta[k]).map(|(a, d)| a + d).collect();
        let ch = format!("ARM_TRAJECTORY_{}", arm.to_uppercase());
        rec.publish(&ch, &hw::segment(id + k as i64, arm, &from, &to, 1.0, 0));
    }
    for (k, arm) in ARMS.iter().enumerate() {
        let ch = format!("ARM_STATUS_{}", arm.to_uppercase());
        let done = rec.wait_for::<ArmStatus>(&ch, LONG, |s| {
            s.trajectory_id == id + k as i64
                && s.state == ArmStatus::STATE_IDLE
                && s.progress == 1.0
        });
        let last = rec.decoded::<ArmStatus>(&ch).pop();
        assert!(
            done.is_some(),
            "{arm} step {id} did not finish: {:?}",
            last.map(|s| s.message)
        );
    }
}

/// Both grippers do `action` (the command again every 2 s) and the step
/// waits for `state`.
fn grip_both(rec: &Recorder, id: i64, action: i8, state: i8) {
    for arm in ARMS {
        let cmd = hw::gripper_command(id, arm, action);
        let arm_ch = arm.to_uppercase();
        let ok = rec
            .publish_until(
                &format!("GRIPPER_COMMAND_{arm_ch}"),
                &cmd,
                Duration::from_secs(2),
                &format!("GRIPPER_STATUS_{arm_ch}"),
                LONG,
                |s: &GripperStatus| s.command_id == id && s.state == state,
            )
            .is_some();
        assert!(ok, "{arm} gripper step {id} did not reach state {state}");
    }
}

#[test]
fn a_scripted_pick_and_place_runs_on_both_arms() {
    let url = unique_url();
    let mut p = Processes::new("rehearsal", &url);
    let rec = Recorder::start(&url);
    let args = ["--activation-s", "0.2", "--object-at", "140"];
    let gl = hw::spawn_gripper_emu(&mut p, "gripper-left", &args);
    let gr = hw::spawn_gripper_emu(&mut p, "gripper-right", &args);
    p.spawn("driver", DRIVER, &[]);
    let (gl, gr) = (format!("left={gl}"), format!("right={gr}"));
    p.spawn(
        "bridge",
        BRIDGE,
        &["--stale-after-s", "0.5", "--gripper", &gl, "--gripper", &gr],
    );
    rec.wait_for::<LcmtIiwaCommand>("IIWA_COMMAND", LONG, |_| true)
        .expect("bridge commanding");
    let home = [
        last_status(&rec, "left").commanded,
        last_status(&rec, "right").commanded,
    ];
    grip_both(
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
    move_both(&rec, 10, to_pick);
    grip_both(
        &rec,
        2,
        GripperCommand::ACTION_CLOSE,
        GripperStatus::STATE_HOLDING,
    );
    move_both(&rec, 20, to_place);
    grip_both(
        &rec,
        3,
        GripperCommand::ACTION_OPEN,
        GripperStatus::STATE_OPEN,
    );
    // Home: undo both moves.
    let back = std::array::from_fn(|k| std::array::from_fn(|j| -(to_pick[k][j] + to_place[k][j])));
    move_both(&rec, 30, back);
    // The status that says a move finished measures the driver one cycle
    // earlier: look at the newest status until the joints are home (2 s).
    for (k, arm) in ARMS.iter().enumerate() {
        let end = std::time::Instant::now() + Duration::from_secs(2);
        loop {
            let s = last_status(&rec, arm);
            let off = s.position.iter().zip(&home[k]).map(|(q, h)| (q - h).abs());
            let worst = off.fold(0.0, f64::max);
            if worst < 1e-6 {
                break;
            }
            assert!(
                std::time::Instant::now() < end,
                "{arm} not home: {worst} rad off"
            );
            std::thread::sleep(Duration::from_millis(20));
        }
    }
    hw::assert_no_jumps(&rec.decoded::<LcmtIiwaCommand>("IIWA_COMMAND"));
    for label in ["driver", "bridge", "gripper-left", "gripper-right"] {
        assert!(
            p.is_running(label),
            "{label} exited: {}",
            p.stderr_of(label)
        );
    }
}
