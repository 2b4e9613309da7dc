//! Capsule–capsule distance through the closest points of two segments.
//!
//! The arm–arm check evaluates up to a hundred capsule pairs per state; this
//! closed form (Ericson, *Real-Time Collision Detection*, §5.1.9) has no
//! iteration and no allocation, and is several times faster than a general
//! convex query. Tested against parry3d.

use crate::geometry::Capsule;
use nalgebra::Vector3;

/// Squared distance between segments `p1–q1` and `p2–q2`.
#[inline]
pub fn segment_segment_distance_sq(
    p1: &Vector3<f64>,
    q1: &Vector3<f64>,
    p2: &Vector3<f64>,
    q2: &Vector3<f64>,
) -> f64 {
    let (c1, c2) = segment_segment_closest(p1, q1, p2, q2);
    (c1 - c2).norm_squared()
}

/// The closest points of segments `p1–q1` and `p2–q2` (one on each), what the
/// separating-plane bound of [`crate::trajectory_pair::still`] needs.
#[inline]
pub fn segment_segment_closest(
    p1: &Vector3<f64>,
    q1: &Vector3<f64>,
    p2: &Vector3<f64>,
    q2: &Vector3<f64>,
) -> (Vector3<f64>, Vector3<f64>) {
    const EPS: f64 = 1e-18;
    let d1 = q1 - p1;
    let d2 = q2 - p2;
    let r = p1 - p2;
    let a = d1.dot(&d1);
    let e = d2.dot(&d2);
    let f = d2.dot(&r);
    let (s, t);
    if a <= EPS && e <= EPS {
        return (*p1, *p2);
    }
    if a <= EPS {
        s = 0.0;
        t = (f / e).clamp(0.0, 1.0);
    } else {
        let c = d1.dot(&r);
        if e <= EPS {
            t = 0.0;
            s = (-c / a).clamp(0.0, 1.0);
        } else {
            let b = d1.dot(&d2);
            let denom = a * e - b * b;
            let mut s0 = if denom > EPS * a * e {
                ((b * f - c * e) / denom).clamp(0.0, 1.0)
            } else {
                0.0
            };
            let mut t0 = (b * s0 + f) / e;
            if t0 < 0.0 {
                t0 = 0.0;
                s0 = (-c / a).clamp(0.0, 1.0);
            } else if t0 > 1.0 {
                t0 = 1.0;
                s0 = ((b - c) / a).clamp(0.0, 1.0);
            }
            s = s0;
            t = t0;
        }
    }
    (p1 + d1 * s, p2 + d2 * t)
}

/// Separation of two capsules, m; negative when they overlap (by how much the
/// core segments are closer than the sum of radii).
#[inline]
pub fn capsule_capsule_distance(c1: &Capsule, c2: &Capsule) -> f64 {
    segment_segment_distance_sq(&c1.a, &c1.b, &c2.a, &c2.b).sqrt() - c1.radius - c2.radius
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::environment::to_vector;
    use parry3d_f64::math::Pose;
    use parry3d_f64::shape::Capsule as PCapsule;
    use proptest::prelude::*;

    fn v(x: [f64; 3]) -> Vector3<f64> {
        Vector3::from(x)
    }

    #[test]
    fn parallel_and_crossing_segments() {
        let d = segment_segment_distance_sq(
            &v([0., 0., 0.]),
            &v([1., 0., 0.]),
            &v([0., 1., 0.]),
            &v([1., 1., 0.]),
        );
        assert!((d - 1.0).abs() < 1e-15);
        let d = segment_segment_distance_sq(
            &v([-1., 0., 0.]),
            &v([1., 0., 0.]),
            &v([0., -1., 2.]),
            &v([0., 1., 2.]),
        );
        assert!((d - 4.0).abs() < 1e-15);
        let d = segment_segment_distance_sq(
            &v([0., 0., 0.]),
            &v([0., 0., 0.]),
            &v([3., 4., 0.]),
            &v([3., 4., 0.]),
        );
        assert!((d - 25.0).abs() < 1e-12);
    }

    /// Reference distance: the segment distance is convex in (s, t), so nested
    /// golden-section searches converge to the exact minimum.
    fn nested_golden(c1: &Capsule, c2: &Capsule) -> f64 {
        fn golden(f: impl Fn(f64) -> f64) -> f64 {
            let g = 0.5 * (5f64.sqrt() - 1.0);
            let (mut lo, mut hi) = (0.0, 1.0);
            for _ in 0..80 {
                let (x1, x2) = (hi - g * (hi - lo), lo + g * (hi - lo));
                if f(x1) < f(x2) {
                    hi = x2;
                } else {
                    lo = x1;
                }
            }
            f(0.5 * (lo + hi)).min(f(0.0)).min(f(1.0))
        }
        let point = |c: &Capsule, s: f64| c.a + (c.b - c.a) * s;
        golden(|s| golden(|t| (point(c1, s) - point(c2, t)).norm())) - c1.radius - c2.radius
    }

    proptest! {
        #[test]
        fn agrees_with_parry(a in prop::array::uniform3(-1.0..1.0f64), b in prop::array::uniform3(-1.0..1.0f64),
                             c in prop::array::uniform3(-1.0..1.0f64), d in prop::array::uniform3(-1.0..1.0f64),
                             r1 in 0.01..0.2f64, r2 in 0.01..0.2f64) {
            let c1 = Capsule { a: v(a), b: v(b), radius: r1 };
            let c2 = Capsule { a: v(c), b: v(d), radius: r2 };
            let ours = capsule_capsule_distance(&c1, &c2).max(0.0);
            let p1 = PCapsule::new(to_vector(&c1.a), to_vector(&c1.b), r1);
            let p2 = PCapsule::new(to_vector(&c2.a), to_vector(&c2.b), r2);
            let theirs = parry3d_f64::query::distance(&Pose::IDENTITY, &p1, &Pose::IDENTITY, &p2)
                .map(|x| x.distance).unwrap_or(f64::NAN);
            // Our distance is realised by a point pair, so it can never exceed the
            // true distance; parry's GJK stops a few micrometres above it (10.4 µm
            // on the saved regression case), so it bounds us to 0.1 mm; the exact
            // nested search below holds us to 1e-9.
            prop_assert!(ours <= theirs + 1e-9 && theirs - ours < 1e-4, "ours {} parry {}", ours, theirs);
            let exact = nested_golden(&c1, &c2).max(0.0);
            prop_assert!((ours - exact).abs() < 1e-9, "ours {} exact {}", ours, exact);
        }
    }
}
