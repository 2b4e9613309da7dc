//! The cubic Hermite segment, the one implementation of the curve between two
//! trajectory samples: [`HermiteBasis`] (the basis at a normalised time,
//! computed once per time for all joints) and [`HermiteSegment`] (one joint
//! from (p0, v0) to (p1, v1) over h seconds: sampling, the coefficients of
//! its velocity, and its extremes).
//!
//! Every user samples and bounds the same curve through it: the shared
//! [`crate::trajectory::JointTrajectory`] and its speed bounds, the
//! trajectory-pair bounds ([`crate::trajectory_pair`]), the sim bridge's
//! `ArmTrajectory` (any joint count, allocation-free) and the bridges'
//! admission check (`tma_wire::admission`: position, speed and acceleration
//! extremes between the samples).

/// The cubic Hermite basis at normalised time s ∈ [0, 1] of a segment, and
/// its first and second derivatives in s. Independent of the joint, so a
/// caller computes it once per time and applies it to every joint's
/// [`HermiteSegment`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct HermiteBasis {
    /// Weights of p0, v0·h, p1, v1·h in the position.
    pub position: [f64; 4],
    /// Their derivatives in s.
    pub velocity: [f64; 4],
    /// Their second derivatives in s.
    pub acceleration: [f64; 4],
}

impl HermiteBasis {
    /// The basis at normalised time `s` (0 at the segment's start, 1 at its end).
    #[inline]
    pub fn at(s: f64) -> HermiteBasis {
        let (s2, s3) = (s * s, s * s * s);
        HermiteBasis {
            position: [
                2.0 * s3 - 3.0 * s2 + 1.0,
                s3 - 2.0 * s2 + s,
                -2.0 * s3 + 3.0 * s2,
                s3 - s2,
            ],
            velocity: [
                6.0 * s2 - 6.0 * s,
                3.0 * s2 - 4.0 * s + 1.0,
                -6.0 * s2 + 6.0 * s,
                3.0 * s2 - 2.0 * s,
            ],
            acceleration: [
                12.0 * s - 6.0,
                6.0 * s - 4.0,
                -12.0 * s + 6.0,
                6.0 * s - 2.0,
            ],
        }
    }
}

/// One joint's cubic Hermite segment: from position `p0` (rad) with velocity
/// `v0` (rad/s) to `p1` with `v1`, over `h` seconds (h > 0). Position and
/// velocity are exact at both ends.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct HermiteSegment {
    /// Duration, s.
    pub h: f64,
    /// Start position, rad.
    pub p0: f64,
    /// Start velocity, rad/s.
    pub v0: f64,
    /// End position, rad.
    pub p1: f64,
    /// End velocity, rad/s.
    pub v1: f64,
}

impl HermiteSegment {
    /// The segment from (`p0`, `v0`) to (`p1`, `v1`) over `h` s.
    #[inline]
    pub fn new(h: f64, p0: f64, v0: f64, p1: f64, v1: f64) -> HermiteSegment {
        HermiteSegment { h, p0, v0, p1, v1 }
    }

    /// Position (rad) at the basis' time.
    #[inline]
    pub fn position(&self, b: &HermiteBasis) -> f64 {
        let w = &b.position;
        w[0] * self.p0 + w[1] * self.h * self.v0 + w[2] * self.p1 + w[3] * self.h * self.v1
    }

    /// Velocity (rad/s) at the basis' time.
    #[inline]
    pub fn velocity(&self, b: &HermiteBasis) -> f64 {
        let w = &b.velocity;
        (w[0] * self.p0 + w[2] * self.p1) / self.h + w[1] * self.v0 + w[3] * self.v1
    }

    /// Acceleration (rad/s²) at the basis' time.
    #[inline]
    pub fn acceleration(&self, b: &HermiteBasis) -> f64 {
        let w = &b.acceleration;
        (w[0] * self.p0 + w[2] * self.p1) / (self.h * self.h)
            + (w[1] * self.v0 + w[3] * self.v1) / self.h
    }

    /// The velocity as a quadratic in s: `[c0, c1, c2]` with
    /// qd(s) = c0 + c1 s + c2 s² (rad/s) on s ∈ [0, 1]; what the extremes
    /// are found from.
    #[inline]
    pub fn velocity_coefficients(&self) -> [f64; 3] {
        let dq = (self.p1 - self.p0) / self.h;
        [
            self.v0,
            6.0 * dq - 4.0 * self.v0 - 2.0 * self.v1,
            -6.0 * dq + 3.0 * self.v0 + 3.0 * self.v1,
        ]
    }

    /// Velocity (rad/s) at `s` from [`Self::velocity_coefficients`].
    #[inline]
    pub fn velocity_at(&self, s: f64) -> f64 {
        let [c0, c1, c2] = self.velocity_coefficients();
        c0 + c1 * s + c2 * s * s
    }

    /// Acceleration (rad/s²) at `s`: linear in s, so its extremes over an
    /// interval are at the interval's ends.
    #[inline]
    pub fn acceleration_at(&self, s: f64) -> f64 {
        let [_, c1, c2] = self.velocity_coefficients();
        (c1 + 2.0 * c2 * s) / self.h
    }

    /// The s where the acceleration is 0 (the velocity's vertex, the speed's
    /// extreme), at any s, or `None` when the velocity is linear in s.
    #[inline]
    pub fn speed_extreme(&self) -> Option<f64> {
        let [_, c1, c2] = self.velocity_coefficients();
        (c2.abs() > 1e-15).then(|| -c1 / (2.0 * c2))
    }

    /// The largest |velocity| over [`s0`, `s1`] ⊆ [0, 1], given the speeds at
    /// its ends (exact: the ends or the vertex).
    #[inline]
    pub fn max_speed(&self, s0: f64, s1: f64, at_ends: f64) -> f64 {
        match self.speed_extreme() {
            Some(s) if (s0..=s1).contains(&s) => {
                let [c0, c1, c2] = self.velocity_coefficients();
                at_ends.max((c0 + c1 * s + c2 * s * s).abs())
            }
            _ => at_ends,
        }
    }

    /// The interior s ∈ (0, 1) where the velocity is 0 (the position's
    /// extremes between the ends).
    #[inline]
    pub fn stationary(&self) -> [Option<f64>; 2] {
        let [c, b, a] = self.velocity_coefficients();
        let inside = |s: f64| (s > 0.0 && s < 1.0).then_some(s);
        if a.abs() < 1e-300 {
            if b.abs() < 1e-300 {
                return [None, None];
            }
            return [inside(-c / b), None];
        }
        let disc = b * b - 4.0 * a * c;
        if disc < 0.0 {
            return [None, None];
        }
        let r = disc.sqrt();
        [inside((-b - r) / (2.0 * a)), inside((-b + r) / (2.0 * a))]
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn dense(f: &dyn Fn(f64) -> f64) -> f64 {
        (0..=100_000)
            .map(|i| f(i as f64 * 1e-5))
            .fold(f64::MIN, f64::max)
    }

    #[test]
    fn ends_are_exact_and_derivatives_agree() {
        let c = HermiteSegment::new(0.7, 0.2, 1.5, -0.3, -0.4);
        let (b0, b1) = (HermiteBasis::at(0.0), HermiteBasis::at(1.0));
        assert!((c.position(&b0) - 0.2).abs() < 1e-15 && (c.position(&b1) + 0.3).abs() < 1e-15);
        assert!((c.velocity(&b0) - 1.5).abs() < 1e-12 && (c.velocity(&b1) + 0.4).abs() < 1e-12);
        for i in 1..100 {
            let s = i as f64 * 0.01;
            let e = 1e-6;
            let b = HermiteBasis::at(s);
            let p = |s: f64| c.position(&HermiteBasis::at(s));
            let v = |s: f64| c.velocity(&HermiteBasis::at(s));
            assert!(((p(s + e) - p(s - e)) / (2.0 * e * c.h) - c.velocity(&b)).abs() < 1e-6);
            assert!(((v(s + e) - v(s - e)) / (2.0 * e * c.h) - c.acceleration(&b)).abs() < 1e-5);
            assert!((c.velocity_at(s) - c.velocity(&b)).abs() < 1e-12);
            assert!((c.acceleration_at(s) - c.acceleration(&b)).abs() < 1e-9);
        }
    }

    #[test]
    fn extremes_match_dense_sampling() {
        let c = HermiteSegment::new(1.0, 0.0, 2.0, 0.1, -1.0);
        let p = |s: f64| c.position(&HermiteBasis::at(s));
        let p_max = c.stationary().into_iter().flatten().map(p);
        let p_max = p_max.fold(p(0.0).max(p(1.0)), f64::max);
        assert!((p_max - dense(&p)).abs() < 1e-8);
        let ends = c.v0.abs().max(c.v1.abs());
        let v_max = c.max_speed(0.0, 1.0, ends);
        assert!((v_max - dense(&|s| c.velocity_at(s).abs())).abs() < 1e-8);
    }
}
