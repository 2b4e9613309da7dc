//! [`JointTrajectory`]: the time-parameterised joint trajectory shared by the
//! whole project — motion planners produce it, the global motion planner checks
//! pairs of them ([`crate::trajectory_pair`]), the bridges execute it.
//!
//! A trajectory is a list of samples (time, positions, velocities) of one arm's
//! seven joints. Between samples it is the cubic Hermite spline through the
//! positions with the given velocities ([`crate::hermite`], the one
//! implementation of the segment), so positions *and* velocities are
//! continuous, and a planner's samples are reproduced exactly. Before the first
//! sample it holds the first position, after the last it holds the last (zero
//! velocity): a finished arm stays where it ended.
//!
//! Times are seconds relative to the trajectory's own origin; a bridge adds its
//! start time.

use crate::arm_model::{JointVector, DOF};
use crate::error::{CellError, Result};
use crate::hermite::{HermiteBasis, HermiteSegment};

/// One sample of a trajectory.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TrajectorySample {
    /// Time, s.
    pub t: f64,
    /// Joint positions, rad.
    pub q: JointVector,
    /// Joint velocities, rad/s.
    pub qd: JointVector,
}

/// A time-parameterised trajectory of one arm (see the module docs).
#[derive(Clone, Debug, PartialEq)]
pub struct JointTrajectory {
    samples: Vec<TrajectorySample>,
}

impl JointTrajectory {
    /// A trajectory through `samples`. Times must be finite and strictly
    /// increasing; there must be at least one sample.
    pub fn new(samples: Vec<TrajectorySample>) -> Result<JointTrajectory> {
        let bad = |message: String| CellError::InvalidTrajectory { message };
        if samples.is_empty() {
            return Err(bad("a trajectory needs at least one sample".into()));
        }
        for (i, s) in samples.iter().enumerate() {
            if !s.t.is_finite() || s.q.iter().chain(&s.qd).any(|x| !x.is_finite()) {
                return Err(bad(format!("sample {i} is not finite")));
            }
            if i > 0 && s.t <= samples[i - 1].t {
                return Err(bad(format!(
                    "sample {i}: time {} is not after {}",
                    s.t,
                    samples[i - 1].t
                )));
            }
        }
        Ok(JointTrajectory { samples })
    }

    /// Builds from parallel arrays of times, positions and velocities.
    pub fn from_arrays(
        times: &[f64],
        positions: &[JointVector],
        velocities: &[JointVector],
    ) -> Result<Self> {
        if times.len() != positions.len() || times.len() != velocities.len() {
            return Err(CellError::InvalidTrajectory {
                message: format!(
                    "{} times, {} positions, {} velocities",
                    times.len(),
                    positions.len(),
                    velocities.len()
                ),
            });
        }
        Self::new(
            times
                .iter()
                .zip(positions)
                .zip(velocities)
                .map(|((&t, &q), &qd)| TrajectorySample { t, q, qd })
                .collect(),
        )
    }

    /// Standing still at `q` for `duration` seconds from t = 0.
    pub fn hold(q: JointVector, duration: f64) -> JointTrajectory {
        let mut samples = vec![TrajectorySample {
            t: 0.0,
            q,
            qd: [0.0; DOF],
        }];
        if duration > 0.0 {
            samples.push(TrajectorySample {
                t: duration,
                q,
                qd: [0.0; DOF],
            });
        }
        JointTrajectory { samples }
    }

    /// The samples.
    pub fn samples(&self) -> &[TrajectorySample] {
        &self.samples
    }

    /// Time of the first sample, s.
    pub fn start_time(&self) -> f64 {
        self.samples[0].t
    }

    /// Time of the last sample, s.
    pub fn end_time(&self) -> f64 {
        self.samples[self.samples.len() - 1].t
    }

    /// `end_time − start_time`, s.
    pub fn duration(&self) -> f64 {
        self.end_time() - self.start_time()
    }

    /// First position.
    pub fn start(&self) -> JointVector {
        self.samples[0].q
    }

    /// Last position.
    pub fn end(&self) -> JointVector {
        self.samples[self.samples.len() - 1].q
    }

    /// Index `i` of the segment `[t_i, t_{i+1}]` containing `t` (clamped).
    fn segment(&self, t: f64) -> usize {
        let n = self.samples.len();
        if n < 2 || t <= self.samples[0].t {
            return 0;
        }
        match self.samples.binary_search_by(|s| s.t.total_cmp(&t)) {
            Ok(i) => i.min(n - 2),
            Err(i) => (i - 1).min(n - 2),
        }
    }

    /// Position and velocity at time `t` (held outside the sampled interval).
    pub fn sample(&self, t: f64) -> (JointVector, JointVector) {
        let n = self.samples.len();
        if n == 1 || t <= self.samples[0].t {
            let s = &self.samples[0];
            return (s.q, if n == 1 || t < s.t { [0.0; DOF] } else { s.qd });
        }
        if t >= self.samples[n - 1].t {
            let s = &self.samples[n - 1];
            return (s.q, if t > s.t { [0.0; DOF] } else { s.qd });
        }
        let i = self.segment(t);
        let (a, b) = (&self.samples[i], &self.samples[i + 1]);
        let h = b.t - a.t;
        let basis = HermiteBasis::at((t - a.t) / h);
        let mut q = [0.0; DOF];
        let mut qd = [0.0; DOF];
        for k in 0..DOF {
            let segment = HermiteSegment::new(h, a.q[k], a.qd[k], b.q[k], b.qd[k]);
            q[k] = segment.position(&basis);
            qd[k] = segment.velocity(&basis);
        }
        (q, qd)
    }

    /// Position at time `t`.
    pub fn position(&self, t: f64) -> JointVector {
        self.sample(t).0
    }

    /// The largest |velocity| of each joint over each segment, exact for the
    /// cubic Hermite interpolation (the derivative is a quadratic: its extremes
    /// are at the ends or at the vertex). One entry per segment; a single-sample
    /// trajectory has none.
    pub fn segment_speed_bounds(&self) -> Vec<JointVector> {
        self.samples
            .windows(2)
            .map(|w| {
                let (a, b) = (&w[0], &w[1]);
                let h = b.t - a.t;
                std::array::from_fn(|k| {
                    let segment = HermiteSegment::new(h, a.q[k], a.qd[k], b.q[k], b.qd[k]);
                    segment.max_speed(0.0, 1.0, a.qd[k].abs().max(b.qd[k].abs()))
                })
            })
            .collect()
    }

    /// The same trajectory shifted by `dt` seconds.
    pub fn shifted(&self, dt: f64) -> JointTrajectory {
        JointTrajectory {
            samples: self
                .samples
                .iter()
                .map(|s| TrajectorySample { t: s.t + dt, ..*s })
                .collect(),
        }
    }

    /// The same motion played backwards: at time `x` it is where this one is
    /// at `end − x` (times `end − t`, velocities negated, from 0 to the
    /// duration). A lift is its descend reversed, and a reversed trajectory
    /// has bit-identical sample times. Should reversing merge two samples
    /// closer than the times' resolution, the result is a hold where the
    /// reversed motion starts.
    pub fn reversed(&self) -> JointTrajectory {
        let end = self.end_time();
        let samples: Vec<TrajectorySample> = self
            .samples
            .iter()
            .rev()
            .map(|s| TrajectorySample {
                t: end - s.t,
                q: s.q,
                qd: s.qd.map(|v| -v),
            })
            .collect();
        JointTrajectory::new(samples).unwrap_or_else(|_| JointTrajectory::hold(self.end(), 0.0))
    }

    /// This trajectory followed by `next` (shifted to start where this one ends).
    /// `next` should start at this one's end position; the join sample is shared.
    pub fn then(&self, next: &JointTrajectory) -> JointTrajectory {
        let shift = self.end_time() - next.start_time();
        let mut samples = self.samples.clone();
        samples.extend(next.samples.iter().skip(1).map(|s| TrajectorySample {
            t: s.t + shift,
            ..*s
        }));
        JointTrajectory { samples }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn traj() -> JointTrajectory {
        let s = |t: f64, q: f64, qd: f64| TrajectorySample {
            t,
            q: [q; DOF],
            qd: [qd; DOF],
        };
        JointTrajectory::new(vec![s(0.0, 0.0, 0.0), s(1.0, 1.0, 1.5), s(3.0, 2.0, 0.0)])
            .unwrap_or_else(|_| JointTrajectory::hold([0.0; DOF], 0.0))
    }

    #[test]
    fn reproduces_samples_and_holds_outside() {
        let t = traj();
        assert_eq!(t.duration(), 3.0);
        for s in t.samples() {
            let (q, qd) = t.sample(s.t);
            assert!((q[0] - s.q[0]).abs() < 1e-15 && (qd[0] - s.qd[0]).abs() < 1e-12);
        }
        assert_eq!(t.sample(-1.0), ([0.0; DOF], [0.0; DOF]));
        assert_eq!(t.sample(5.0), ([2.0; DOF], [0.0; DOF]));
    }

    #[test]
    fn velocity_is_the_derivative_of_position() {
        let t = traj();
        for i in 1..299 {
            let x = i as f64 * 0.01;
            let h = 1e-6;
            let num = (t.position(x + h)[3] - t.position(x - h)[3]) / (2.0 * h);
            assert!((num - t.sample(x).1[3]).abs() < 1e-6, "at {x}");
        }
    }

    #[test]
    fn speed_bounds_cover_dense_samples() {
        let t = traj();
        let bounds = t.segment_speed_bounds();
        for i in 0..=3000 {
            let x = i as f64 * 1e-3;
            let seg = if x < 1.0 { 0 } else { 1 };
            assert!(t.sample(x).1[0].abs() <= bounds[seg][0] + 1e-12, "at {x}");
        }
    }

    #[test]
    fn rejects_unordered_times() {
        let s = TrajectorySample {
            t: 0.0,
            q: [0.0; DOF],
            qd: [0.0; DOF],
        };
        assert!(JointTrajectory::new(vec![s, s]).is_err());
        assert!(JointTrajectory::new(vec![]).is_err());
        assert!(JointTrajectory::from_arrays(&[0.0], &[], &[]).is_err());
    }

    #[test]
    fn reversed_runs_backwards_with_the_same_duration_and_swapped_ends() {
        let t = traj().shifted(2.0);
        let r = t.reversed();
        assert_eq!((r.start_time(), r.duration()), (0.0, t.duration()));
        assert_eq!((r.start(), r.end()), (t.end(), t.start()));
        for i in 0..=30 {
            let x = i as f64 * 0.1;
            let (qa, va) = t.sample(t.end_time() - x);
            let (qb, vb) = r.sample(x);
            assert!(
                (qa[0] - qb[0]).abs() < 1e-12 && (va[0] + vb[0]).abs() < 1e-12,
                "at {x}"
            );
        }
        assert_eq!(r.reversed().samples(), traj().samples());
    }

    #[test]
    fn then_concatenates_in_time() {
        let a = traj();
        let b = JointTrajectory::hold([2.0; DOF], 1.0);
        let c = a.then(&b);
        assert_eq!(c.end_time(), 4.0);
        assert_eq!(c.position(3.5), [2.0; DOF]);
    }
}
