//! [`Trajectory`]: an admitted `ARM_TRAJECTORY_<ARM>` message
//! ([`tma_wire::Admission::admit`], the check both bridges share) as
//! `tma-cell`'s [`Curve`] (cubic Hermite through the samples, the first
//! position held before the first sample and the last after the last), so the
//! bridge executes exactly the curve the planners checked.

use crate::limits::DOF;
pub use tma_wire::admission::Curve;
use tma_wire::Admitted;

/// A trajectory that passed admission.
#[derive(Clone, Debug, PartialEq)]
pub struct Trajectory {
    /// The message's `trajectory_id`.
    pub id: i64,
    /// Driver time (µs, the bridge clock) of its t = 0; `None`: the next cycle's.
    pub start_us: Option<i64>,
    curve: Curve,
}

impl From<Admitted> for Trajectory {
    fn from(a: Admitted) -> Trajectory {
        Trajectory {
            id: a.id,
            start_us: a.start_us,
            curve: a.curve,
        }
    }
}

impl Trajectory {
    /// Time of the last sample, s (0 for a single point).
    pub fn duration_s(&self) -> f64 {
        self.curve.end_time()
    }

    /// The first sample's positions, rad.
    pub fn start(&self) -> [f64; DOF] {
        self.curve.start()
    }

    /// The curve, as the planners see it.
    pub fn curve(&self) -> &Curve {
        &self.curve
    }

    /// Positions and velocities at trajectory time `t` (s) into `q`, `qd`;
    /// holds the first sample before it and the last after it (NaN: the
    /// first). Allocates nothing.
    pub fn sample(&self, t: f64, q: &mut [f64; DOF], qd: &mut [f64; DOF]) {
        let t = if t.is_nan() { f64::NEG_INFINITY } else { t };
        (*q, *qd) = self.curve.sample(t);
    }
}

#[cfg(test)]
#[path = "trajectory_tests.rs"]
mod tests;
