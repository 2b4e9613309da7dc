//! The distance tests of [`super`]: points, segments and static shapes.

use nalgebra::Vector3;
use tma_cell::distance_capsule_capsule::segment_segment_distance_sq;

/// A static geom's shape, for the exact distance test.
#[derive(Clone, Copy)]
pub(super) enum Shape {
    Plane,
    Sphere(f64),
    /// Radius and half length.
    Capsule(f64, f64),
    /// Half sizes.
    Box([f64; 3]),
    /// Anything else: its bounding sphere.
    Bound(f64),
}

/// Distance from point `p` to a static geom of `shape` centred at `c` with
/// rotation `r` (row-major; its exact shape, or its bounding sphere; ≤ 0 inside).
#[inline]
pub(super) fn static_distance(shape: Shape, c: [f64; 3], r: &[f64], p: [f64; 3]) -> f64 {
    let d = sub(p, c);
    let z = [r[2], r[5], r[8]];
    match shape {
        Shape::Plane => dot(d, z),
        Shape::Sphere(radius) => dot(d, d).sqrt() - radius,
        Shape::Capsule(radius, half) => {
            let (a, b) = segment(c, z, half);
            point_segment(p, a, b) - radius
        }
        Shape::Box(half) => {
            let mut out = 0.0;
            for k in 0..3 {
                // Local coordinate k: column k of the row-major rotation.
                let local = r[k] * d[0] + r[3 + k] * d[1] + r[6 + k] * d[2];
                let beyond = local.abs() - half[k];
                if beyond > 0.0 {
                    out += beyond * beyond;
                }
            }
            out.sqrt()
        }
        Shape::Bound(rbound) => dot(d, d).sqrt() - rbound,
    }
}

#[inline]
pub(super) fn at(xpos: &[f64], g: usize) -> [f64; 3] {
    [xpos[3 * g], xpos[3 * g + 1], xpos[3 * g + 2]]
}

/// A geom's local z axis in the world (a capsule's axis, a plane's normal).
#[inline]
pub(super) fn axis(xmat: &[f64], g: usize) -> [f64; 3] {
    [xmat[9 * g + 2], xmat[9 * g + 5], xmat[9 * g + 8]]
}

#[inline]
pub(super) fn sub(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
}

#[inline]
pub(super) fn dot(a: [f64; 3], b: [f64; 3]) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}

#[inline]
pub(super) fn dist(a: [f64; 3], b: [f64; 3]) -> f64 {
    let d = sub(a, b);
    dot(d, d).sqrt()
}

#[inline]
pub(super) fn segment(c: [f64; 3], u: [f64; 3], half: f64) -> ([f64; 3], [f64; 3]) {
    let e = [u[0] * half, u[1] * half, u[2] * half];
    (
        [c[0] - e[0], c[1] - e[1], c[2] - e[2]],
        [c[0] + e[0], c[1] + e[1], c[2] + e[2]],
    )
}

/// Distance of point `p` to the segment `a`–`b`.
#[inline]
pub(super) fn point_segment(p: [f64; 3], a: [f64; 3], b: [f64; 3]) -> f64 {
    let (ab, ap) = (sub(b, a), sub(p, a));
    let len2 = dot(ab, ab);
    let t = if len2 > 0.0 {
        (dot(ap, ab) / len2).clamp(0.0, 1.0)
    } else {
        0.0
    };
    dist(p, [a[0] + t * ab[0], a[1] + t * ab[1], a[2] + t * ab[2]])
}

/// Distance between the segments `p0`–`p1` and `q0`–`q1`: the cell's
/// closed form ([`segment_segment_distance_sq`]), on MuJoCo's arrays.
#[inline]
pub fn segment_distance(p0: [f64; 3], p1: [f64; 3], q0: [f64; 3], q1: [f64; 3]) -> f64 {
    let v = Vector3::from;
    segment_segment_distance_sq(&v(p0), &v(p1), &v(q0), &v(q1)).sqrt()
}
