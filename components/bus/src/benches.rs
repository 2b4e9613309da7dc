//! Benchmarks of the bus: encoding and a full publish → dispatch round trip.

use crate::{BusError, Lcm};
use std::time::Duration;
use tma_bench::Bench;
use tma_lcmtypes::tma::JointTrajectory;
use tma_lcmtypes::Message;

/// A 7-joint trajectory of `n` points, the size of one planned motion.
fn trajectory(n: usize) -> JointTrajectory {
    JointTrajectory {
        utime: 1,
        trajectory_id: 2,
        arm: "left".into(),
        start_utime: 3,
        num_points: n as i32,
        num_joints: 7,
        time_s: (0..n).map(|i| i as f64 * 0.01).collect(),
        position: (0..n).map(|i| vec![i as f64 * 1e-3; 7]).collect(),
        velocity: (0..n).map(|_| vec![0.1; 7]).collect(),
        ..Default::default()
    }
}

/// The bus benchmarks for `tma bench`. A benchmark whose set-up fails (the
/// message does not encode, `memq://` does not open) stays listed under its
/// name with the error ([`Bench::from_setup`]), so `tma bench` reports it
/// instead of leaving it out.
pub fn benches() -> Vec<Bench> {
    let traj = trajectory(200);
    let bytes = traj.encode();
    let encode_decode = bytes.clone().map(|_| {
        move || {
            let b = traj.encode().unwrap_or_default();
            std::hint::black_box(JointTrajectory::decode(&b).ok());
        }
    });
    vec![
        Bench::from_setup(
            "lcm_encode_decode_trajectory",
            "encode + decode a 200-point 7-joint joint_trajectory_t",
            encode_decode,
        ),
        Bench::from_setup(
            "lcm_memq_round_trip",
            "publish a 200-point trajectory on memq:// and dispatch it to a typed handler",
            bytes
                .map_err(|source| BusError::Encode {
                    channel: "BENCH".into(),
                    type_name: JointTrajectory::TYPE_NAME,
                    source,
                })
                .and_then(round_trip),
        ),
    ]
}

/// One publish of `bytes` on `memq://` and its dispatch to a typed inbox.
fn round_trip(bytes: Vec<u8>) -> Result<impl FnMut() + Send + 'static, BusError> {
    let mut lcm = Lcm::new("memq://")?;
    let (_, inbox) = lcm.inbox::<JointTrajectory>("BENCH")?;
    Ok(move || {
        let _ = lcm.publish_raw("BENCH", &bytes);
        let _ = lcm.handle_timeout(Duration::from_millis(100));
        std::hint::black_box(inbox.try_recv().ok());
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn both_benchmarks_are_set_up() {
        let benches = benches();
        let names: Vec<_> = benches.iter().map(|b| b.name).collect();
        assert_eq!(
            names,
            ["lcm_encode_decode_trajectory", "lcm_memq_round_trip"]
        );
        for b in &benches {
            assert_eq!(b.check(), Ok(()), "{}", b.name);
        }
    }
}
