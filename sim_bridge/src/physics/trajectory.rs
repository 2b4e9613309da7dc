//! [`ArmTrajectory`]: a time-parameterised joint trajectory of one arm, sampled at the physics rate.
//!
//! The same curve as `tma_cell::trajectory::JointTrajectory` (which is fixed
//! at the iiwa's 7 joints, and converts with `ArmTrajectory::from(&t)`):
//! samples of time, positions and velocities; between samples the cubic
//! Hermite segment of `tma_cell::hermite` (the one implementation both
//! sample), so position and velocity are continuous and the planner's
//! samples are reproduced exactly; before the first sample it holds the
//! first position, after the last the last position at rest. This type
//! keeps its own flat storage because it takes any joint count (the physics
//! is tested on small arms too) and samples into a caller's buffer without
//! allocating.

use super::error::PhysicsError;
use tma_cell::hermite::{HermiteBasis, HermiteSegment};

/// A joint trajectory (see the module doc). Times are seconds from the trajectory's own origin.
#[derive(Debug, Clone, PartialEq)]
pub struct ArmTrajectory {
    dof: usize,
    times: Vec<f64>,
    /// Row-major, `times.len() x dof`, radians.
    positions: Vec<f64>,
    /// Row-major, `times.len() x dof`, rad/s.
    velocities: Vec<f64>,
}

/// One evaluation of a trajectory.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct Setpoint {
    /// Position, rad.
    pub q: f64,
    /// Velocity, rad/s.
    pub qd: f64,
    /// Acceleration, rad/s² (of the spline; 0 outside the trajectory).
    pub qdd: f64,
}

impl ArmTrajectory {
    /// Builds from parallel rows; fails with [`PhysicsError::Malformed`] when
    /// empty, ragged, not finite, or times not strictly increasing.
    pub fn new(
        times: Vec<f64>,
        positions: Vec<Vec<f64>>,
        velocities: Vec<Vec<f64>>,
    ) -> Result<Self, PhysicsError> {
        let bad = |reason: String| PhysicsError::Malformed { reason };
        if times.is_empty() {
            return Err(bad("a trajectory needs at least one sample".into()));
        }
        if positions.len() != times.len() || velocities.len() != times.len() {
            return Err(bad(format!(
                "{} times, {} position rows, {} velocity rows",
                times.len(),
                positions.len(),
                velocities.len()
            )));
        }
        let dof = positions[0].len();
        if dof == 0 {
            return Err(bad("a trajectory needs at least one joint".into()));
        }
        for (i, (p, v)) in positions.iter().zip(&velocities).enumerate() {
            if p.len() != dof || v.len() != dof {
                return Err(bad(format!(
                    "sample {i} has {} positions and {} velocities, expected {dof}",
                    p.len(),
                    v.len()
                )));
            }
            if !times[i].is_finite() || p.iter().chain(v).any(|x| !x.is_finite()) {
                return Err(bad(format!("sample {i} is not finite")));
            }
            if i > 0 && times[i] <= times[i - 1] {
                return Err(bad(format!(
                    "sample {i}: time {} is not after {}",
                    times[i],
                    times[i - 1]
                )));
            }
        }
        Ok(ArmTrajectory {
            dof,
            times,
            positions: positions.concat(),
            velocities: velocities.concat(),
        })
    }

    /// A straight move from `from` to `to` in `duration` seconds with a smooth
    /// (cubic, zero end velocity) profile, as `samples` samples.
    pub fn smooth_move(
        from: &[f64],
        to: &[f64],
        duration: f64,
        samples: usize,
    ) -> Result<Self, PhysicsError> {
        if from.len() != to.len() || samples < 2 || !duration.is_finite() || duration <= 0.0 {
            return Err(PhysicsError::Malformed {
                reason: "smooth_move needs equal lengths, 2+ samples, duration > 0".into(),
            });
        }
        let mut times = Vec::with_capacity(samples);
        let mut pos = Vec::with_capacity(samples);
        let mut vel = Vec::with_capacity(samples);
        for i in 0..samples {
            let s = i as f64 / (samples - 1) as f64;
            let (h, dh) = (
                3.0 * s * s - 2.0 * s.powi(3),
                (6.0 * s - 6.0 * s * s) / duration,
            );
            times.push(s * duration);
            pos.push(from.iter().zip(to).map(|(a, b)| a + (b - a) * h).collect());
            vel.push(from.iter().zip(to).map(|(a, b)| (b - a) * dh).collect());
        }
        Self::new(times, pos, vel)
    }

    /// Number of joints.
    pub fn dof(&self) -> usize {
        self.dof
    }
    /// Number of samples.
    pub fn len(&self) -> usize {
        self.times.len()
    }
    /// Never true: a trajectory has at least one sample.
    pub fn is_empty(&self) -> bool {
        self.times.is_empty()
    }
    /// Sample times, s.
    pub fn times(&self) -> &[f64] {
        &self.times
    }
    /// Positions of sample `i`.
    pub fn position_row(&self, i: usize) -> &[f64] {
        &self.positions[i * self.dof..(i + 1) * self.dof]
    }
    /// Time of the first sample, s.
    pub fn start_time(&self) -> f64 {
        self.times[0]
    }
    /// Time of the last sample, s.
    pub fn end_time(&self) -> f64 {
        self.times[self.times.len() - 1]
    }
    /// Duration from the first to the last sample, s.
    pub fn duration(&self) -> f64 {
        self.end_time() - self.start_time()
    }

    /// Evaluates every joint at time `t` into `out` (`out.len()` must be `dof`;
    /// extra entries are left alone). Allocates nothing.
    pub fn sample_into(&self, t: f64, out: &mut [Setpoint]) {
        let n = self.times.len();
        let last = n - 1;
        let hold = |row: usize, out: &mut [Setpoint]| {
            for (j, o) in out.iter_mut().enumerate().take(self.dof) {
                *o = Setpoint {
                    q: self.positions[row * self.dof + j],
                    qd: 0.0,
                    qdd: 0.0,
                };
            }
        };
        if n == 1 || t <= self.times[0] {
            return hold(0, out);
        }
        if t >= self.times[last] {
            return hold(last, out);
        }
        // First index whose time is > t; the segment is [k-1, k].
        let k = self.times.partition_point(|&x| x <= t).clamp(1, last);
        let (t0, t1) = (self.times[k - 1], self.times[k]);
        let h = t1 - t0;
        let basis = HermiteBasis::at((t - t0) / h);
        for (j, o) in out.iter_mut().enumerate().take(self.dof) {
            let (a, b) = ((k - 1) * self.dof + j, k * self.dof + j);
            let segment = HermiteSegment::new(
                h,
                self.positions[a],
                self.velocities[a],
                self.positions[b],
                self.velocities[b],
            );
            o.q = segment.position(&basis);
            o.qd = segment.velocity(&basis);
            o.qdd = segment.acceleration(&basis);
        }
    }
}

impl From<&tma_cell::trajectory::JointTrajectory> for ArmTrajectory {
    /// The same samples; `tma_cell` has already checked them (finite, times increasing).
    fn from(t: &tma_cell::trajectory::JointTrajectory) -> Self {
        let s = t.samples();
        ArmTrajectory {
            dof: tma_cell::DOF,
            times: s.iter().map(|x| x.t).collect(),
            positions: s.iter().flat_map(|x| x.q).collect(),
            velocities: s.iter().flat_map(|x| x.qd).collect(),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn traj() -> ArmTrajectory {
        ArmTrajectory::new(
            vec![0.0, 1.0, 3.0],
            vec![vec![0.0, 1.0], vec![1.0, 1.0], vec![2.0, -1.0]],
            vec![vec![0.0, 0.0], vec![0.5, 0.0], vec![0.0, 0.0]],
        )
        .expect("valid")
    }

    #[test]
    fn reproduces_samples_and_holds_outside() {
        let t = traj();
        let mut out = [Setpoint::default(); 2];
        for (i, &time) in t.times().iter().enumerate() {
            t.sample_into(time, &mut out);
            assert!((out[0].q - t.position_row(i)[0]).abs() < 1e-12);
            assert!((out[1].q - t.position_row(i)[1]).abs() < 1e-12);
        }
        t.sample_into(1.0 - 1e-9, &mut out);
        assert!(
            (out[0].qd - 0.5).abs() < 1e-6,
            "velocity matches the sample's"
        );
        t.sample_into(-5.0, &mut out);
        assert_eq!(
            out[0],
            Setpoint {
                q: 0.0,
                qd: 0.0,
                qdd: 0.0
            }
        );
        t.sample_into(10.0, &mut out);
        assert_eq!(
            out[1],
            Setpoint {
                q: -1.0,
                qd: 0.0,
                qdd: 0.0
            }
        );
        assert_eq!(t.duration(), 3.0);
    }

    #[test]
    fn velocity_is_the_derivative_of_position() {
        let t = traj();
        let (mut a, mut b, mut c) = (
            [Setpoint::default(); 2],
            [Setpoint::default(); 2],
            [Setpoint::default(); 2],
        );
        for &time in &[0.3, 1.7, 2.9] {
            let e = 1e-6;
            t.sample_into(time - e, &mut a);
            t.sample_into(time, &mut b);
            t.sample_into(time + e, &mut c);
            for j in 0..2 {
                assert!(((c[j].q - a[j].q) / (2.0 * e) - b[j].qd).abs() < 1e-5);
                assert!(((c[j].qd - a[j].qd) / (2.0 * e) - b[j].qdd).abs() < 1e-4);
            }
        }
    }

    #[test]
    fn malformed_input_is_refused_with_a_reason() {
        let e = ArmTrajectory::new(
            vec![0.0, 0.0],
            vec![vec![0.0], vec![1.0]],
            vec![vec![0.0], vec![0.0]],
        );
        assert!(matches!(e, Err(PhysicsError::Malformed { .. })));
        let e = ArmTrajectory::new(
            vec![0.0, 1.0],
            vec![vec![0.0], vec![1.0, 2.0]],
            vec![vec![0.0], vec![0.0]],
        );
        assert!(matches!(e, Err(PhysicsError::Malformed { .. })));
        let e = ArmTrajectory::new(vec![0.0], vec![vec![f64::NAN]], vec![vec![0.0]]);
        assert!(matches!(e, Err(PhysicsError::Malformed { .. })));
        assert!(ArmTrajectory::new(vec![], vec![], vec![]).is_err());
    }

    #[test]
    fn a_tma_cell_trajectory_converts_and_samples_identically() {
        let q0 = [0.1, -0.2, 0.3, -1.0, 0.5, 1.0, -0.4];
        let q1 = [0.4, 0.2, -0.3, -1.4, 0.1, 0.7, 0.4];
        let qd = [0.2, 0.0, -0.1, 0.0, 0.3, 0.0, 0.1];
        let cell = tma_cell::trajectory::JointTrajectory::from_arrays(
            &[0.0, 0.8, 2.0],
            &[q0, q1, q0],
            &[[0.0; 7], qd, [0.0; 7]],
        )
        .expect("valid");
        let ours = ArmTrajectory::from(&cell);
        assert_eq!(ours.dof(), 7);
        let mut out = [Setpoint::default(); 7];
        for t in [-1.0, 0.0, 0.3, 0.8, 1.1, 1.99, 2.0, 3.0] {
            ours.sample_into(t, &mut out);
            let (q, v) = cell.sample(t);
            // One Hermite segment (`tma_cell::hermite`) samples both: bit for bit.
            for j in 0..7 {
                assert!(out[j].q == q[j] && out[j].qd == v[j], "t {t} joint {j}");
            }
        }
    }

    #[test]
    fn smooth_move_starts_and_ends_at_rest() {
        let t = ArmTrajectory::smooth_move(&[0.0, 1.0], &[1.0, 0.0], 2.0, 21).expect("valid");
        let mut out = [Setpoint::default(); 2];
        t.sample_into(2.0, &mut out);
        assert!((out[0].q - 1.0).abs() < 1e-12 && out[0].qd == 0.0);
        t.sample_into(1.0, &mut out);
        assert!((out[0].q - 0.5).abs() < 1e-9 && (out[0].qd - 0.75).abs() < 1e-9);
    }
}
