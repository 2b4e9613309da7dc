//! Benchmarks of the bus: encoding and a full publish → dispatch round trip.

use crate::Lcm;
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
    }
}

/// The bus benchmarks for `tma bench`.
pub fn benches() -> Vec<Bench> {
    let traj = trajectory(200);
    let bytes = traj.encode().unwrap_or_default();
    let mut out = vec![Bench::new(
        "lcm_encode_decode_trajectory",
        "encode + decode a 200-point 7-joint joint_trajectory_t",
        move || {
            let b = traj.encode().unwrap_or_default();
            std::hint::black_box(JointTrajectory::decode(&b).ok());
        },
    )];
    if let Ok(mut lcm) = Lcm::new("memq://") {
        if let Ok((_, inbox)) = lcm.inbox::<JointTrajectory>("BENCH") {
            out.push(Bench::new(
                "lcm_memq_round_trip",
                "publish a 200-point trajectory on memq:// and dispatch it to a typed handler",
                move || {
                    let _ = lcm.publish_raw("BENCH", &bytes);
                    let _ = lcm.handle_timeout(Duration::from_millis(100));
                    std::hint::black_box(inbox.try_recv().ok());
                },
            ));
        }
    }
    out
}
