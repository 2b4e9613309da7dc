//! [`ArmShapes`]: an arm's collision capsules placed in the world at one
//! configuration, with an optional carried piece — the input of every
//! collision query.
//!
//! Fixed-size storage: computing shapes allocates nothing, so collision checks
//! can run in tight loops (trajectory checks evaluate thousands of states).

use crate::arm_model::{ArmModel, FrameId, JointVector, DOF};
use crate::cell::Arm;
use crate::fk::ArmFrames;
use crate::geometry::Capsule;
use nalgebra::Vector3;

/// Most capsules an arm can have (links, gripper, carried piece).
pub const MAX_CAPSULES: usize = 16;

/// Name reported for the carried piece's capsule.
pub const CARRIED_PIECE: &str = "carried_piece";

/// A piece held by the gripper: a box centred at the TCP, aligned with it.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CarriedPiece {
    /// Box size, m.
    pub size: Vector3<f64>,
}

impl CarriedPiece {
    /// The conservative capsule of the box in TCP coordinates: the segment along
    /// the box's longest axis, shortened so the end caps still cover the corners.
    pub fn local_capsule(&self) -> (Vector3<f64>, Vector3<f64>, f64) {
        let h = self.size * 0.5;
        // Axis = largest half extent; radius covers the cross-section diagonal.
        let (axis, len) = if h.z >= h.x && h.z >= h.y {
            (Vector3::z(), h.z)
        } else if h.x >= h.y {
            (Vector3::x(), h.x)
        } else {
            (Vector3::y(), h.y)
        };
        let cross = (h.norm_squared() - len * len).sqrt();
        (-axis * len, axis * len, cross)
    }
}

/// One arm's capsules in the world, with bounding spheres.
#[derive(Clone, Copy, Debug)]
pub struct ArmShapes {
    /// Capsules; the first `len` are valid. Model capsules first (same order as
    /// [`ArmModel::capsules`]), then the carried piece if any.
    pub capsules: [Capsule; MAX_CAPSULES],
    /// Frame of each capsule (the carried piece rides on [`FrameId::TCP`]).
    pub frames: [FrameId; MAX_CAPSULES],
    /// Bounding sphere centre of each capsule.
    pub centers: [Vector3<f64>; MAX_CAPSULES],
    /// Bounding sphere radius of each capsule.
    pub radii: [f64; MAX_CAPSULES],
    /// Number of valid capsules.
    pub len: usize,
    /// Whether the last capsule is a carried piece.
    pub carrying: bool,
}

impl ArmShapes {
    /// Places `model`'s capsules at `frames` (from FK) and adds `carried`.
    pub fn new(model: &ArmModel, frames: &ArmFrames, carried: Option<&CarriedPiece>) -> ArmShapes {
        let zero = Capsule {
            a: Vector3::zeros(),
            b: Vector3::zeros(),
            radius: 0.0,
        };
        let mut s = ArmShapes {
            capsules: [zero; MAX_CAPSULES],
            frames: [FrameId(0); MAX_CAPSULES],
            centers: [Vector3::zeros(); MAX_CAPSULES],
            radii: [0.0; MAX_CAPSULES],
            len: 0,
            carrying: false,
        };
        for c in model.capsules.iter().take(MAX_CAPSULES - 1) {
            let f = frames.get(c.frame);
            s.push(
                Capsule {
                    a: f.point(&c.a),
                    b: f.point(&c.b),
                    radius: c.radius,
                },
                c.frame,
            );
        }
        if let Some(p) = carried {
            let (a, b, r) = p.local_capsule();
            let f = frames.tcp();
            s.push(
                Capsule {
                    a: f.point(&a),
                    b: f.point(&b),
                    radius: r,
                },
                FrameId::TCP,
            );
            s.carrying = true;
        }
        s
    }

    fn push(&mut self, c: Capsule, frame: FrameId) {
        let (m, r) = c.bounding_sphere();
        self.capsules[self.len] = c;
        self.frames[self.len] = frame;
        self.centers[self.len] = m;
        self.radii[self.len] = r;
        self.len += 1;
    }

    /// The valid capsules.
    pub fn capsules(&self) -> &[Capsule] {
        &self.capsules[..self.len]
    }

    /// The link name of capsule `i` (the URDF link, or [`CARRIED_PIECE`]).
    pub fn link_name<'m>(&self, model: &'m ArmModel, i: usize) -> &'m str {
        if self.carrying && i + 1 == self.len {
            CARRIED_PIECE
        } else {
            model.capsules.get(i).map_or("?", |c| c.link.as_str())
        }
    }
}

impl Arm {
    /// World capsules at `q`, holding `carried` if given.
    pub fn shapes(&self, q: &JointVector, carried: Option<&CarriedPiece>) -> ArmShapes {
        ArmShapes::new(&self.model, &self.fk(q), carried)
    }
}

impl ArmModel {
    /// For each joint j, a bound on the distance from joint j's axis to any point
    /// of the capsules it moves (and of a carried piece up to `piece_radius` from
    /// the TCP). A point then moves at most `Σ_j |q̇_j|·R_j` metres per second.
    pub fn motion_radii(&self, piece_radius: f64) -> JointVector {
        // Distance along the chain from frame k's origin to frame f's origin, bounded
        // by the sum of the fixed offsets in between.
        let offset = |f: usize| -> f64 {
            match f {
                1..=7 => self.joints[f - 1].origin.p.norm(),
                8 => self.flange.p.norm(),
                9 => self.tool.p.norm(),
                _ => 0.0,
            }
        };
        std::array::from_fn(|j| {
            let k = j + 1; // frame of joint j
            let chain = |f: usize| -> f64 { (k + 1..=f).map(offset).sum() };
            let caps = self
                .capsules
                .iter()
                .filter(|c| c.frame.0 >= k)
                .map(|c| chain(c.frame.0) + c.a.norm().max(c.b.norm()) + c.radius);
            let piece = chain(FrameId::TCP.0) + piece_radius;
            caps.fold(piece, f64::max)
        })
    }

    /// Capsule pairs checked for self-collision: attached to frames at least two
    /// apart in the chain, and not already touching at the zero configuration
    /// (the usual "adjacent or always in contact" exclusions).
    pub fn self_collision_pairs(&self) -> Vec<(usize, usize)> {
        let frames = self.fk(&crate::frame::Frame::IDENTITY, &[0.0; DOF]);
        let shapes = ArmShapes::new(self, &frames, None);
        let mut out = Vec::new();
        for i in 0..shapes.len {
            for j in i + 1..shapes.len {
                let (fi, fj) = (shapes.frames[i].0, shapes.frames[j].0);
                if fi.abs_diff(fj) < 2 {
                    continue;
                }
                let d = crate::distance_capsule_capsule::capsule_capsule_distance(
                    &shapes.capsules[i],
                    &shapes.capsules[j],
                );
                if d > 0.0 {
                    out.push((i, j));
                }
            }
        }
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::cell::tests::cell;

    #[test]
    fn carried_box_corners_are_inside_its_capsule() {
        let p = CarriedPiece {
            size: Vector3::new(0.05, 0.05, 0.06),
        };
        let (a, b, r) = p.local_capsule();
        for sx in [-1.0, 1.0] {
            for sy in [-1.0, 1.0] {
                for sz in [-1.0, 1.0] {
                    let c = Vector3::new(0.025 * sx, 0.025 * sy, 0.03 * sz);
                    let seg = Capsule { a, b, radius: 0.0 };
                    let d = crate::distance_capsule_capsule::capsule_capsule_distance(
                        &seg,
                        &Capsule {
                            a: c,
                            b: c,
                            radius: 0.0,
                        },
                    );
                    assert!(d <= r + 1e-12, "corner {c:?} at {d} > {r}");
                }
            }
        }
    }

    #[test]
    fn motion_radii_bound_real_point_speeds() {
        let arm = &cell().arms[0];
        let radii = arm.model.motion_radii(0.05);
        // Joint 1's bound must cover the TCP's distance from the base axis when stretched.
        let q = [0.0, 1.5, 0.0, 0.0, 0.0, 0.0, 0.0];
        let tcp = arm.model.fk_tcp(&crate::frame::Frame::IDENTITY, &q).p;
        assert!(radii[0] >= tcp.xy().norm());
        assert!(radii.windows(2).all(|w| w[0] >= w[1] - 1e-12), "{radii:?}");
    }

    #[test]
    fn self_collision_pairs_skip_neighbours_and_keep_far_links() {
        let pairs = cell().model().self_collision_pairs();
        let m = cell().model();
        assert!(!pairs.is_empty());
        for (i, j) in &pairs {
            assert!(m.capsules[*i].frame.0.abs_diff(m.capsules[*j].frame.0) >= 2);
        }
        let has = |a: &str, b: &str| {
            pairs
                .iter()
                .any(|(i, j)| m.capsules[*i].link == a && m.capsules[*j].link == b)
        };
        assert!(has("link1", "finger_a") && has("link2", "link5"));
    }
}
