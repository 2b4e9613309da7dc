//! [`Capsule`]: the one collision primitive of the arm model, in world coordinates.

use nalgebra::Vector3;

/// A segment `a`–`b` inflated by `radius` (a sphere when `a == b`).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Capsule {
    /// One end of the core segment, m.
    pub a: Vector3<f64>,
    /// Other end, m.
    pub b: Vector3<f64>,
    /// Radius, m.
    pub radius: f64,
}

impl Capsule {
    /// Centre and radius of a sphere containing the capsule.
    #[inline]
    pub fn bounding_sphere(&self) -> (Vector3<f64>, f64) {
        let mid = (self.a + self.b) * 0.5;
        (mid, (self.b - self.a).norm() * 0.5 + self.radius)
    }
}
