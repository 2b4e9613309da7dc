//! Joint-space moves the process tests send and compare: a smooth
//! rest-to-rest trajectory message, and the largest joint difference.

use tma_lcmtypes::tma::JointTrajectory;

/// A rest-to-rest cubic move of `arm` from `from` to `to` in `dur` s, sampled
/// at `n` ≥ 2 evenly spaced times (positions and velocities of the cubic), to
/// start at `start_utime` (0: at once).
pub fn cubic(
    id: i64,
    arm: &str,
    from: &[f64],
    to: &[f64],
    dur: f64,
    n: usize,
    start_utime: i64,
) -> JointTrajectory {
    assert!(
        n >= 2,
        "a move needs at least its two ends, not {n} samples"
    );
    let (mut time_s, mut position, mut velocity) = (vec![], vec![], vec![]);
    for i in 0..n {
        let s = i as f64 / (n - 1) as f64;
        let h = 3.0 * s * s - 2.0 * s.powi(3);
        let dh = (6.0 * s - 6.0 * s * s) / dur;
        time_s.push(s * dur);
        position.push(from.iter().zip(to).map(|(a, b)| a + (b - a) * h).collect());
        velocity.push(from.iter().zip(to).map(|(a, b)| (b - a) * dh).collect());
    }
    JointTrajectory {
        utime: tma_bus::runtime::now_utime(),
        trajectory_id: id,
        arm: arm.into(),
        start_utime,
        num_points: n as i32,
        num_joints: from.len() as i32,
        time_s,
        position,
        velocity,
        ..Default::default()
    }
}

/// The largest absolute difference of two equally long joint vectors.
pub fn max_abs_diff(a: &[f64], b: &[f64]) -> f64 {
    a.iter()
        .zip(b)
        .map(|(x, y)| (x - y).abs())
        .fold(0.0, f64::max)
}
