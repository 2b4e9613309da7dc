//! What the hardware bridge's process tests (`tests/tests/hw_*.rs`) share:
//! the emulated gripper started on a free port, the trajectories and gripper
//! commands they send, and the check that commands never jump.

use crate::binaries::bin;
use crate::{moves, Processes};
use std::time::{Duration, Instant};
use tma_hw_bridge::limits::JointLimits;
use tma_lcmtypes::drake::LcmtIiwaCommand;
use tma_lcmtypes::tma::{GripperCommand, JointTrajectory};

/// Starts `tma-robotiq-emu --bind 127.0.0.1:0 args…` as `label` (a Modbus
/// TCP server, no bus process) and returns the address it printed.
pub fn spawn_gripper_emu(p: &mut Processes, label: &str, args: &[&str]) -> String {
    let mut a = vec!["--bind", "127.0.0.1:0"];
    a.extend_from_slice(args);
    p.spawn_program(label, &bin("tma-robotiq-emu").to_string_lossy(), &a);
    let end = Instant::now() + Duration::from_secs(30);
    loop {
        let out = p.stdout_of(label);
        if let Some(addr) = out.lines().find_map(|l| l.strip_prefix("listening on ")) {
            return addr.to_string();
        }
        assert!(
            Instant::now() < end,
            "{label} did not start: {}",
            p.stderr_of(label)
        );
        std::thread::sleep(Duration::from_millis(20));
    }
}

/// A rest-to-rest move of `arm` from `from` to `to` in `dur` s (three
/// samples of [`moves::cubic`]: the ends at rest, the mid-point at 1.5 × the
/// mean velocity), to start at `start_utime` (0: at once).
pub fn segment(
    id: i64,
    arm: &str,
    from: &[f64],
    to: &[f64],
    dur: f64,
    start_utime: i64,
) -> JointTrajectory {
    moves::cubic(id, arm, from, to, dur, 3, start_utime)
}

/// Gripper command `id` for `arm`: `action` at full speed and half force.
pub fn gripper_command(id: i64, arm: &str, action: i8) -> GripperCommand {
    GripperCommand {
        utime: tma_bus::runtime::now_utime(),
        command_id: id,
        arm: arm.into(),
        action,
        position: 0.0,
        speed: 1.0,
        force: 0.5,
        ..Default::default()
    }
}

/// Asserts that no two consecutive commands move a joint more than the
/// bridge's default per-cycle bound (velocity limit × 7.5 ms), and that
/// their driver times increase.
pub fn assert_no_jumps(cmds: &[LcmtIiwaCommand]) {
    let step = JointLimits::iiwa14().velocity.map(|v| v * 0.0075);
    for w in cmds.windows(2) {
        for (j, (a, b)) in w[0]
            .joint_position
            .iter()
            .zip(&w[1].joint_position)
            .enumerate()
        {
            let d = (b - a).abs();
            assert!(
                d <= step[j % 7] + 1e-12,
                "joint {j} jumped {d} rad between commands"
            );
        }
        assert!(
            w[1].utime > w[0].utime,
            "one command per status, in driver time"
        );
    }
}

/// The hardware cell without hardware on `procs`' URL: the emulated
/// drake-iiwa-driver at the cell's homes on a controller clock far from the
/// host's (0 at its start, 50 ppm fast), two emulated Robotiq grippers and
/// `tma-hw-bridge` with both (and `bridge_args`); returns once the bridge's
/// heartbeat says `ready`.
pub fn emulated_cell(p: &mut Processes, bus: &crate::Recorder, bridge_args: &[&str]) {
    let args = ["--activation-s", "0.2", "--object-at", "140"];
    let gl = spawn_gripper_emu(p, "gripper-left", &args);
    let gr = spawn_gripper_emu(p, "gripper-right", &args);
    p.spawn(
        "driver",
        "tma-iiwa-driver-emu",
        &[
            "--models",
            crate::cell_tasks::MODELS,
            "--clock-drift-ppm",
            "50",
            "--lag-s",
            "0.005",
            "--max-step-rad",
            "0.018",
        ],
    );
    let (gl, gr) = (format!("left={gl}"), format!("right={gr}"));
    // Stale after 250 ms, as in launch/cell-rehearsal.toml: the emulator runs
    // on a shared host, not on a real-time PC.
    let mut a = vec![
        "--gripper",
        gl.as_str(),
        "--gripper",
        gr.as_str(),
        "--stale-after-s",
        "0.25",
    ];
    a.extend_from_slice(bridge_args);
    p.spawn("bridge", "tma-hw-bridge", &a);
    assert!(
        bus.wait_heartbeat("tma-hw-bridge", Some("ready"), Duration::from_secs(30)),
        "hw bridge not ready: {}\ndriver: {}",
        p.stderr_of("bridge"),
        p.stderr_of("driver")
    );
}
