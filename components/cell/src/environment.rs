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
        Obstacle {
            name: b.name.clone(),
            shape: Cuboid::new(to_vector(&b.half)),
            pose: to_pose(&b.pose),
            center: b.pose.p,
            radius: b.half.norm(),
        }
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
                let shape = PCapsule::new(to_vector(&c.a), to_vector(&c.b), c.radius);
                let d = parry3d_f64::query::distance(&Pose::IDENTITY, &shape, &o.pose, &o.shape)
                    .map(|d| d.distance)
                    .unwrap_or(0.0);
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
