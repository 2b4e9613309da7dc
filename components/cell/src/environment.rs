//! [`Environment`]: the static obstacles (table, fixtures) as parry3d shapes, and
//! the distance from an arm's capsules to them.
//!
//! parry is used here because obstacles are boxes; arm–arm distances are
//! capsule–capsule and use this crate's own segment code (see
//! [`crate::distance_capsule_capsule`]).

use crate::config::{BoxObstacle, CellConfig};
use crate::frame::Frame;
use crate::geometry::Capsule;
use nalgebra::Vector3;
use parry3d_f64::math::{Pose, Rotation, Vector};
use parry3d_f64::shape::{Capsule as PCapsule, Cuboid};

/// A box obstacle prepared for parry.
#[derive(Clone, Debug)]
pub struct Obstacle {
    /// Name from the cell file (`table`, fixture names).
    pub name: String,
    /// The box.
    pub shape: Cuboid,
    /// Its pose.
    pub pose: Pose,
    /// Centre and bounding radius, for pruning.
    pub center: Vector3<f64>,
    /// Radius of the bounding sphere, m.
    pub radius: f64,
}

/// A lower bound on the distance from `capsule` to a box (given by the world →
/// box transform and its half extents): the largest, over the six face planes,
/// of the capsule's smallest signed distance to the plane. Exact for a capsule
/// above a table top, inside its outline — the common case.
pub fn face_bound(inv: &Frame, half: &Vector3<f64>, capsule: &Capsule) -> f64 {
    let (a, b) = (inv.point(&capsule.a), inv.point(&capsule.b));
    let mut best = f64::NEG_INFINITY;
    for i in 0..3 {
        best = best.max((a[i] - half[i]).min(b[i] - half[i]));
        best = best.max((-a[i] - half[i]).min(-b[i] - half[i]));
    }
    best - capsule.radius
}

/// Exact distance from a capsule to an obstacle (parry), m; 0 when they overlap.
pub fn capsule_box_distance(c: &Capsule, o: &Obstacle) -> f64 {
    let shape = PCapsule::new(to_vector(&c.a), to_vector(&c.b), c.radius);
    parry3d_f64::query::distance(&Pose::IDENTITY, &shape, &o.pose, &o.shape)
        .map(|d| d.distance)
        .unwrap_or(0.0)
}

/// Exact distance from a box (centre `pose`, half extents `half`) to an
/// obstacle (parry), m; 0 when they overlap.
pub fn box_box_distance(pose: &Frame, half: &Vector3<f64>, o: &Obstacle) -> f64 {
    parry3d_f64::query::distance(
        &to_pose(pose),
        &Cuboid::new(to_vector(half)),
        &o.pose,
        &o.shape,
    )
    .map(|d| d.distance)
    .unwrap_or(0.0)
}

impl Obstacle {
    /// A box named `name` at `pose` (its centre) with half extents `half`.
    pub fn new(name: &str, pose: &Frame, half: &Vector3<f64>) -> Obstacle {
        Obstacle {
            name: name.to_string(),
            shape: Cuboid::new(to_vector(half)),
            pose: to_pose(pose),
            center: pose.p,
            radius: half.norm(),
        }
    }
}

/// The nearest obstacle to a set of capsules.
#[derive(Clone, Debug, PartialEq)]
pub struct EnvironmentDistance {
    /// Separation, m; 0 when touching or overlapping.
    pub distance: f64,
    /// Index of the capsule (in the slice given).
    pub capsule: usize,
    /// Name of the obstacle.
    pub obstacle: String,
}

/// All static obstacles of the cell.
#[derive(Clone, Debug, Default)]
pub struct Environment {
    /// Table first, then fixtures.
    pub obstacles: Vec<Obstacle>,
}

/// nalgebra frame → parry pose.
pub fn to_pose(f: &Frame) -> Pose {
    let q = f.to_isometry().rotation;
    Pose::from_parts(
        Vector::new(f.p.x, f.p.y, f.p.z),
        Rotation::from_xyzw(q.i, q.j, q.k, q.w),
    )
}

/// nalgebra vector → parry vector.
pub fn to_vector(v: &Vector3<f64>) -> Vector {
    Vector::new(v.x, v.y, v.z)
}

impl Environment {
    /// The table and fixtures of a cell file.
    pub fn new(config: &CellConfig) -> Environment {
        let mut obstacles = vec![Self::obstacle(&config.table)];
        obstacles.extend(config.fixtures.iter().map(Self::obstacle));
        Environment { obstacles }
    }

    fn obstacle(b: &BoxObstacle) -> Obstacle {
        Obstacle::new(&b.name, &b.pose, &b.half)
    }

    /// Smallest distance from any of `capsules` to any obstacle, or `None` when
    /// there is nothing to measure. Distances are exact (parry), with bounding
    /// spheres pruning obstacles that cannot beat the best so far.
    pub fn distance(&self, capsules: &[Capsule]) -> Option<EnvironmentDistance> {
        let mut best: Option<EnvironmentDistance> = None;
        for (ci, c) in capsules.iter().enumerate() {
            for o in &self.obstacles {
                let (mid, reach) = c.bounding_sphere();
                let lower = (mid - o.center).norm() - reach - o.radius;
                if best.as_ref().is_some_and(|b| lower >= b.distance) {
                    continue;
                }
                let d = capsule_box_distance(c, o);
                if best.as_ref().is_none_or(|b| d < b.distance) {
                    best = Some(EnvironmentDistance {
                        distance: d,
                        capsule: ci,
                        obstacle: o.name.clone(),
                    });
                }
            }
        }
        best
    }

    /// Smallest distance from a box (centre `pose`, half extents `half`) to
    /// any obstacle, exact (parry), or `None` when there is nothing to measure.
    /// The carried piece is measured as its box against other pieces.
    pub fn box_distance(&self, pose: &Frame, half: &Vector3<f64>) -> Option<EnvironmentDistance> {
        let reach = half.norm();
        let mut best: Option<EnvironmentDistance> = None;
        for o in &self.obstacles {
            let lower = (pose.p - o.center).norm() - reach - o.radius;
            if best.as_ref().is_some_and(|b| lower >= b.distance) {
                continue;
            }
            let d = box_box_distance(pose, half, o);
            if best.as_ref().is_none_or(|b| d < b.distance) {
                best = Some(EnvironmentDistance {
                    distance: d,
                    capsule: 0,
                    obstacle: o.name.clone(),
                });
            }
        }
        best
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::path::Path;

    /// The committed cell's environment, built from its file alone.
    fn environment() -> Environment {
        let file = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../models/cell.toml");
        match CellConfig::load(&file) {
            Ok(config) => Environment::new(&config),
            Err(e) => panic!("committed cell file does not load: {e}"),
        }
    }

    #[test]
    fn capsule_above_the_table_is_at_its_height() {
        let env = &environment();
        let c = Capsule {
            a: Vector3::new(0.0, 0.0, 0.3),
            b: Vector3::new(0.2, 0.0, 0.5),
            radius: 0.05,
        };
        let d = env.distance(&[c]).map(|d| d.distance).unwrap_or(-1.0);
        assert!((d - 0.25).abs() < 1e-6, "{d}");
        let low = Capsule {
            a: Vector3::new(0.0, 0.0, 0.02),
            b: Vector3::new(0.2, 0.0, 0.5),
            radius: 0.05,
        };
        let hit = env.distance(&[c, low]);
        assert_eq!(
            hit.as_ref()
                .map(|h| (h.capsule, h.distance, h.obstacle.as_str())),
            Some((1, 0.0, "table"))
        );
    }
}
