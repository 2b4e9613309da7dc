//! The exact extremes of a cubic Hermite segment of one joint (position at
//! its stationary points, speed at its inflection, acceleration at its ends):
//! what [`crate::admission`] checks between the samples, so a trajectory that
//! is inside the limits at every sample but overshoots between two is refused.

/// One joint on one segment of length `h`: p(τ) = p0 + v0 τ + c2 τ² + c3 τ³.
#[derive(Clone, Copy, Debug)]
pub struct Cubic {
    h: f64,
    p0: f64,
    v0: f64,
    c2: f64,
    c3: f64,
}

impl Cubic {
    /// The Hermite cubic from (`p0`, `v0`) to (`p1`, `v1`) over `h` s.
    pub fn new(h: f64, p0: f64, v0: f64, p1: f64, v1: f64) -> Cubic {
        let d = (p1 - p0) / h;
        Cubic {
            h,
            p0,
            v0,
            c2: (3.0 * d - 2.0 * v0 - v1) / h,
            c3: (v0 + v1 - 2.0 * d) / (h * h),
        }
    }

    /// Position at τ s into the segment.
    pub fn p(&self, t: f64) -> f64 {
        self.p0 + t * (self.v0 + t * (self.c2 + t * self.c3))
    }

    /// Velocity at τ.
    pub fn v(&self, t: f64) -> f64 {
        self.v0 + t * (2.0 * self.c2 + 3.0 * t * self.c3)
    }

    /// Acceleration at τ.
    pub fn a(&self, t: f64) -> f64 {
        2.0 * self.c2 + 6.0 * self.c3 * t
    }

    /// Interior times where the velocity is 0 (the position's extremes).
    pub fn stationary(&self) -> [Option<f64>; 2] {
        let (a, b, c) = (3.0 * self.c3, 2.0 * self.c2, self.v0);
        let inside = |t: f64| (t > 0.0 && t < self.h).then_some(t);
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
        let s = disc.sqrt();
        [inside((-b - s) / (2.0 * a)), inside((-b + s) / (2.0 * a))]
    }

    /// The interior time where the acceleration is 0 (the speed's extreme).
    pub fn inflection(&self) -> Option<f64> {
        if self.c3.abs() < 1e-300 {
            return None;
        }
        let t = -self.c2 / (3.0 * self.c3);
        (t > 0.0 && t < self.h).then_some(t)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn extremes_match_dense_sampling() {
        let c = Cubic::new(1.0, 0.0, 2.0, 0.1, -1.0);
        let dense = |f: &dyn Fn(f64) -> f64| {
            (0..=100_000)
                .map(|i| f(i as f64 * 1e-5))
                .fold(f64::MIN, f64::max)
        };
        let p_max = c.stationary().into_iter().flatten().map(|t| c.p(t));
        let p_max = p_max.fold(c.p(0.0).max(c.p(1.0)), f64::max);
        assert!((p_max - dense(&|t| c.p(t))).abs() < 1e-8);
        let v_ext = c.inflection().map(|t| c.v(t).abs()).unwrap_or(0.0);
        let v_max = v_ext.max(c.v(0.0).abs()).max(c.v(1.0).abs());
        assert!((v_max - dense(&|t| c.v(t).abs())).abs() < 1e-8);
        assert!((c.p(1.0) - 0.1).abs() < 1e-12 && (c.v(1.0) + 1.0).abs() < 1e-12);
    }
}
