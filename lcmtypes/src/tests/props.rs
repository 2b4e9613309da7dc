//! Property tests of the Rust codec: round trips for every type, and bytes
//! that are truncated, random or forged give errors, never panics.

use super::harness::all_random;
use crate::drake::LcmtIiwaStatus;
use crate::tma::{Heartbeat, JointTrajectory, Sequence};
use crate::{DecodeError, EncodeError, Message};
use proptest::prelude::*;

proptest! {
    #[test]
    fn every_type_round_trips(seed in any::<u64>()) {
        for t in all_random() {
            let bytes = (t.encode)(seed).map_err(|e| TestCaseError::fail(format!("{}: {e}", t.name)))?;
            prop_assert_eq!((t.decodes_to)(&bytes, seed), Ok(true), "{}", t.name);
            prop_assert_eq!((t.reencode)(&bytes), Ok(bytes.clone()), "{}", t.name);
        }
    }

    #[test]
    fn every_truncation_is_an_error(seed in any::<u64>()) {
        for t in all_random() {
            let bytes = (t.encode)(seed).map_err(|e| TestCaseError::fail(e.to_string()))?;
            for len in 0..bytes.len() {
                prop_assert!((t.decodes_to)(&bytes[..len], seed).is_err(), "{} cut at {len}", t.name);
            }
        }
    }

    #[test]
    fn random_bytes_are_an_error(bytes in proptest::collection::vec(any::<u8>(), 0..256)) {
        for t in crate::TYPES {
            if bytes.len() < 8 || bytes[..8] != t.fingerprint.to_be_bytes() {
                prop_assert!((t.describe)(&bytes).is_err(), "{}", t.name);
            }
        }
    }

    #[test]
    fn random_bytes_after_a_valid_fingerprint_never_panic(tail in proptest::collection::vec(any::<u8>(), 0..256)) {
        for t in crate::TYPES {
            let mut buf = t.fingerprint.to_be_bytes().to_vec();
            buf.extend_from_slice(&tail);
            let _ = (t.describe)(&buf);
        }
    }

    #[test]
    fn corrupted_encodings_never_panic(seed in any::<u64>(), flips in proptest::collection::vec((any::<usize>(), any::<u8>()), 1..8)) {
        for t in all_random() {
            let mut bytes = (t.encode)(seed).map_err(|e| TestCaseError::fail(e.to_string()))?;
            for (at, x) in &flips {
                let n = bytes.len();
                bytes[at % n] ^= x | 1;
            }
            let _ = (t.decodes_to)(&bytes, seed);
            let _ = (t.reencode)(&bytes);
        }
    }

    #[test]
    fn hand_built_trajectories_round_trip(
        points in proptest::collection::vec((-1e3f64..1e3, proptest::collection::vec((-10f64..10.0, -5f64..5.0), 7)), 0..20),
        id in any::<i64>(),
        arm in "[a-z]{0,8}",
    ) {
        let traj = JointTrajectory {
            utime: 1,
            trajectory_id: id,
            arm,
            start_utime: 2,
            num_points: points.len() as i32,
            num_joints: 7,
            time_s: points.iter().map(|p| p.0).collect(),
            position: points.iter().map(|p| p.1.iter().map(|q| q.0).collect()).collect(),
            velocity: points.iter().map(|p| p.1.iter().map(|q| q.1).collect()).collect(),
            ..Default::default()
        };
        let bytes = traj.encode().map_err(|e| TestCaseError::fail(e.to_string()))?;
        prop_assert_eq!(JointTrajectory::decode(&bytes), Ok(traj));
    }

    #[test]
    fn hand_built_iiwa_status_round_trips(q in proptest::collection::vec(any::<f64>().prop_filter("no NaN", |v| !v.is_nan()), 0..15)) {
        let n = q.len();
        let status = LcmtIiwaStatus {
            utime: 5,
            num_joints: n as i32,
            joint_position_measured: q.clone(),
            joint_velocity_estimated: q.iter().map(|v| -v).collect(),
            joint_position_commanded: q.clone(),
            joint_position_ipo: vec![0.0; n],
            joint_torque_measured: q.clone(),
            joint_torque_commanded: vec![1.0; n],
            joint_torque_external: q,
        };
        let bytes = status.encode().map_err(|e| TestCaseError::fail(e.to_string()))?;
        prop_assert_eq!(LcmtIiwaStatus::decode(&bytes), Ok(status));
    }
}

/// Bytes of a JointTrajectory header with the given point and joint counts and nothing after.
fn forged_trajectory(num_points: i32, num_joints: i32) -> Vec<u8> {
    let mut b = JointTrajectory::FINGERPRINT.to_be_bytes().to_vec();
    b.extend_from_slice(&0i64.to_be_bytes()); // utime
    b.extend_from_slice(&0i64.to_be_bytes()); // trajectory_id
    b.extend_from_slice(&1i32.to_be_bytes()); // arm: ""
    b.push(0);
    b.extend_from_slice(&0i64.to_be_bytes()); // start_utime
    b.extend_from_slice(&num_points.to_be_bytes());
    b.extend_from_slice(&num_joints.to_be_bytes());
    b
}

#[test]
fn huge_lengths_are_refused_before_allocating() {
    let err = JointTrajectory::decode(&forged_trajectory(i32::MAX, 7)).unwrap_err();
    assert_eq!(
        err,
        DecodeError::Truncated {
            field: "tma.joint_trajectory_t.time_s"
        }
    );
    let mut b = forged_trajectory(0, i32::MAX);
    // An unsigned auth_t: sender "", session, sequence, 32 zero MAC bytes.
    b.extend_from_slice(&1i32.to_be_bytes());
    b.extend_from_slice(&[0; 1 + 8 + 8 + 32]);
    assert_eq!(
        JointTrajectory::decode(&b).map(|t| t.num_joints),
        Ok(i32::MAX),
        "no points: nothing to read"
    );
}

#[test]
fn many_empty_rows_are_refused() {
    // Every count of the generated types sizes some array of non-empty elements
    // before any array of empty rows, so no forged message reaches this path
    // cheaply; exercise the reader's budget directly.
    let err = crate::wire::Reader::new(&[])
        .reserve(usize::MAX, 0, "x.y")
        .unwrap_err();
    assert_eq!(
        err,
        DecodeError::Invalid {
            field: "x.y",
            reason: "too many empty array elements"
        }
    );
}

#[test]
fn negative_lengths_are_invalid() {
    let err = JointTrajectory::decode(&forged_trajectory(-1, 7)).unwrap_err();
    assert_eq!(
        err,
        DecodeError::Invalid {
            field: "tma.joint_trajectory_t.time_s",
            reason: "negative array length"
        }
    );
}

#[test]
fn wrong_fingerprint_and_trailing_bytes_are_refused() {
    let hb = Heartbeat {
        name: "tp".into(),
        state: "running".into(),
        ..Default::default()
    };
    let mut bytes = hb.encode().unwrap();
    assert_eq!(Heartbeat::decode(&bytes), Ok(hb.clone()));
    assert_eq!(
        JointTrajectory::decode(&bytes),
        Err(DecodeError::Fingerprint {
            expected: JointTrajectory::FINGERPRINT,
            found: Heartbeat::FINGERPRINT
        })
    );
    bytes.push(0);
    assert_eq!(
        Heartbeat::decode(&bytes),
        Err(DecodeError::Trailing { extra: 1 })
    );
    assert_eq!(
        Heartbeat::decode(&[1, 2, 3]),
        Err(DecodeError::Truncated {
            field: "fingerprint"
        })
    );
}

#[test]
fn strings_are_nul_terminated_with_length_counting_the_nul() {
    let hb = Heartbeat {
        utime: 0x0102,
        name: "ab".into(),
        state: String::new(),
        pid: -1,
        uptime_s: 1.5,
        ..Default::default()
    };
    let bytes = hb.encode().unwrap();
    let mut want = Heartbeat::FINGERPRINT.to_be_bytes().to_vec();
    want.extend_from_slice(&0x0102i64.to_be_bytes());
    want.extend_from_slice(&[0, 0, 0, 3, b'a', b'b', 0, 0, 0, 0, 1, 0]);
    want.extend_from_slice(&(-1i32).to_be_bytes());
    want.extend_from_slice(&1.5f64.to_be_bytes());
    want.extend_from_slice(&0i64.to_be_bytes()); // session
    want.extend_from_slice(&0i64.to_be_bytes()); // undecodable
    want.extend_from_slice(&0i64.to_be_bytes()); // refused
    assert_eq!(bytes, want);
}

#[test]
fn encode_refuses_arrays_that_disagree_with_their_size() {
    let mut traj = JointTrajectory {
        num_points: 2,
        num_joints: 1,
        ..Default::default()
    };
    traj.time_s = vec![0.0, 1.0];
    traj.position = vec![vec![0.0], vec![1.0]];
    traj.velocity = vec![vec![0.0], vec![0.0, 2.0]];
    let err = traj.encode().unwrap_err();
    assert_eq!(
        err,
        EncodeError::Length {
            field: "tma.joint_trajectory_t.velocity",
            expected: 1,
            found: 2
        }
    );
    let mut buf = vec![9u8];
    assert!(traj.encode_into(&mut buf).is_err());
    assert_eq!(buf, [9], "a failed encode_into leaves the buffer as it was");
    traj.velocity[1].pop();
    traj.num_points = -2;
    let err = traj.encode().unwrap_err();
    assert_eq!(
        err,
        EncodeError::Length {
            field: "tma.joint_trajectory_t.time_s",
            expected: -2,
            found: 2
        }
    );
}

#[test]
fn encode_refuses_strings_with_nul() {
    let hb = Heartbeat {
        name: "a\0b".into(),
        ..Default::default()
    };
    assert_eq!(
        hb.encode(),
        Err(EncodeError::Invalid {
            field: "tma.heartbeat_t.name",
            reason: "string contains NUL"
        })
    );
}

#[test]
fn nested_types_carry_no_fingerprint_of_their_own() {
    let seq = Sequence {
        num_arms: 1,
        arms: vec![Default::default()],
        ..Default::default()
    };
    let bytes = seq.encode().unwrap();
    let empty = Sequence::default().encode().unwrap();
    // One empty arm_sequence_t: arm "" (4 + 1), num_pieces, home_time_s; no 8-byte fingerprint.
    assert_eq!(bytes.len() - empty.len(), 5 + 4 + 8);
}

#[test]
fn the_registry_identifies_and_describes_messages() {
    let hb = Heartbeat {
        name: "tma-task-planner".into(),
        ..Default::default()
    };
    let bytes = hb.encode().unwrap();
    let t = crate::type_of(&bytes).expect("known type");
    assert_eq!(t.name, "tma.heartbeat_t");
    assert!((t.describe)(&bytes).unwrap().contains("tma-task-planner"));
    assert!(crate::type_of(&[0; 8]).is_none());
    assert!(crate::type_of(&[1]).is_none());
}

#[test]
fn fixture_constants_follow_c_literal_rules() {
    use crate::fixtures::lcmtest::Features;
    assert_eq!(Features::SMALL, -16);
    assert_eq!(Features::OCTAL, 8);
    assert_eq!(Features::HALF, 0.5);
    assert_eq!(Features::BIG, 1e300);
    assert_eq!(Features::LARGE, i64::MAX);
}

#[test]
fn random_values_exercise_non_empty_arrays() {
    let t = all_random()
        .into_iter()
        .find(|t| t.name == "lcmtest.features_t")
        .expect("fixture");
    let mut lens: Vec<usize> = (0..24)
        .map(|s| (t.encode)(s).map(|b| b.len()).unwrap_or(0))
        .collect();
    lens.sort_unstable();
    lens.dedup();
    assert!(lens.len() > 10, "encodings vary in size: {lens:?}");
}
