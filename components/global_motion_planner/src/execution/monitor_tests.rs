//! The monitor's verdicts on bridge statuses.

use super::*;
use tma_cell::JointVector;

fn plan() -> JointTrajectory {
    let a: JointVector = [0.0; 7];
    let mut b = a;
    b[3] = 1.0;
    let s = |t, q| tma_cell::trajectory::TrajectorySample { t, q, qd: [0.0; 7] };
    JointTrajectory::new(vec![s(0.0, a), s(1.0, b)]).expect("a valid trajectory")
}

fn status(arm: &str, t: f64, q3: f64, id: i64, state: i8, progress: f64) -> tma::ArmStatus {
    let mut position = vec![0.0; 7];
    position[3] = q3;
    tma::ArmStatus {
        arm: arm.into(),
        bridge_time_s: t,
        num_joints: 7,
        position,
        trajectory_id: id,
        state,
        progress,
        message: "refused trajectory 5: starts away".into(),
        ..Default::default()
    }
}

fn monitor(now: Instant) -> Monitor {
    let p = plan();
    let arms = vec![
        ("left".to_string(), 5, p.clone()),
        ("right".to_string(), 6, p),
    ];
    Monitor::new(&arms, 10.0, 0.1, Duration::from_secs(2), &[8], &[7, 8], now)
}

#[test]
fn tracking_refusal_silence_and_completion() {
    let now = Instant::now();
    let mut m = monitor(now);
    let exec = tma::ArmStatus::STATE_EXECUTING;
    assert!(m
        .on_status(&status("left", 9.5, 0.0, 1, exec, 0.0), now)
        .is_ok());
    assert!(m
        .on_status(&status("left", 10.5, 0.55, 5, exec, 0.5), now)
        .is_ok());
    match m.on_status(&status("left", 10.5, 0.7, 5, exec, 0.5), now) {
        Err(f @ Failure::Tracking { joint: 3, .. }) => {
            let s = f.to_string();
            assert!(
                s.contains("arm left")
                    && s.contains("joint 3")
                    && s.contains("0.200 rad")
                    && s.contains("0.50 s"),
                "{s}"
            );
        }
        other => panic!("{other:?}"),
    }
    let refused = status("right", 10.0, 0.0, 6, tma::ArmStatus::STATE_REFUSED, 0.0);
    let f = m.on_status(&refused, now).unwrap_err();
    assert!(f.to_string().contains("starts away"), "{f}");
    // A refusal of someone else's trajectory is not ours.
    assert!(m
        .on_status(
            &status("right", 10.0, 0.0, 3, tma::ArmStatus::STATE_REFUSED, 0.0),
            now
        )
        .is_ok());

    let later = now + Duration::from_millis(2500);
    assert!(m
        .on_status(
            &status("left", 11.2, 1.0, 5, tma::ArmStatus::STATE_IDLE, 1.0),
            later
        )
        .is_ok());
    let f = m.check_silence(later).unwrap_err();
    assert_eq!(
        f.to_string(),
        "bridge stopped answering: no ARM_STATUS_RIGHT for 2.0 s"
    );
    assert_eq!(m.finished_s(), None);
    assert!(m
        .on_status(
            &status("right", 11.3, 1.0, 6, tma::ArmStatus::STATE_IDLE, 1.0),
            later
        )
        .is_ok());
    assert!(m.check_silence(later).is_ok());
    assert!((m.finished_s().unwrap() - 1.3).abs() < 1e-9);
    assert_eq!(m.bridge_time(), Some(11.3));
}

#[test]
fn opens_count_when_confirmed_and_faults_of_our_commands_fail() {
    let mut m = monitor(Instant::now());
    let g = |id, state| tma::GripperStatus {
        arm: "left".into(),
        command_id: id,
        state,
        message: "stuck".into(),
        ..Default::default()
    };
    m.on_gripper(&g(8, tma::GripperStatus::STATE_MOVING))
        .unwrap();
    m.on_gripper(&g(7, tma::GripperStatus::STATE_OPEN)).unwrap();
    assert_eq!(m.placed(), 0, "7 is a close");
    m.on_gripper(&g(8, tma::GripperStatus::STATE_OPEN)).unwrap();
    assert_eq!(m.placed(), 1);
    assert!(m
        .on_gripper(&g(99, tma::GripperStatus::STATE_FAULT))
        .is_ok());
    assert!(m
        .on_gripper(&g(7, tma::GripperStatus::STATE_FAULT))
        .unwrap_err()
        .to_string()
        .contains("stuck"));
}
