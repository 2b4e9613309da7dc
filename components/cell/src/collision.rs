//! Collision queries on [`ArmShapes`]: arm–arm minimum distance, arm–arm
//! clearance test, self-collision, arm–environment.
//!
//! Arm–arm distance is a branch and bound over capsule pairs: a pair whose
//! bounding spheres are farther apart than the best exact distance so far is
//! skipped, so only a few exact segment–segment distances are computed per state.

use crate::arm_model::{FrameId, JointVector};
use crate::arm_shapes::{ArmShapes, CarriedPiece};
use crate::cell::{Arm, Cell};
use crate::distance_capsule_capsule::{capsule_capsule_distance, segment_segment_distance_sq};

/// Nearest capsule pair between two arms.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PairDistance {
    /// Separation, m; negative when the capsules overlap.
    pub distance: f64,
    /// Capsule index in the first arm's shapes.
    pub capsule_a: usize,
    /// Capsule index in the second arm's shapes.
    pub capsule_b: usize,
}

/// Minimum distance between two arms' shapes, with the capsules that realise it.
///
/// Starts from the two palms (the usual nearest pair when arms share a work
/// area), then visits every pair, skipping those whose bounding spheres are
/// farther apart than the best distance so far (a squared comparison, no root).
pub fn arm_arm_distance(a: &ArmShapes, b: &ArmShapes) -> PairDistance {
    if a.len == 0 || b.len == 0 {
        return PairDistance {
            distance: f64::INFINITY,
            capsule_a: 0,
            capsule_b: 0,
        };
    }
    let palm = |s: &ArmShapes| {
        s.frames[..s.len]
            .iter()
            .position(|f| *f == FrameId::PALM)
            .unwrap_or(0)
    };
    let (pa, pb) = (palm(a), palm(b));
    let mut best = PairDistance {
        distance: capsule_capsule_distance(&a.capsules[pa], &b.capsules[pb]),
        capsule_a: pa,
        capsule_b: pb,
    };
    for i in 0..a.len {
        for j in 0..b.len {
            let gap = best.distance + a.radii[i] + b.radii[j];
            if gap > 0.0 && (a.centers[i] - b.centers[j]).norm_squared() >= gap * gap {
                continue;
            }
            let (ca, cb) = (&a.capsules[i], &b.capsules[j]);
            let reach = best.distance + ca.radius + cb.radius;
            if reach <= 0.0 {
                continue;
            }
            let d2 = segment_segment_distance_sq(&ca.a, &ca.b, &cb.a, &cb.b);
            if d2 < reach * reach {
                best = PairDistance {
                    distance: d2.sqrt() - ca.radius - cb.radius,
                    capsule_a: i,
                    capsule_b: j,
                };
            }
        }
    }
    best
}

/// Whether every capsule pair is more than `margin` apart (stops at the first
/// pair that is not). Cheaper than [`arm_arm_distance`] when the answer is "clear".
pub fn arm_arm_clear(a: &ArmShapes, b: &ArmShapes, margin: f64) -> bool {
    for i in 0..a.len {
        for j in 0..b.len {
            let gap = margin + a.radii[i] + b.radii[j];
            if (a.centers[i] - b.centers[j]).norm_squared() > gap * gap {
                continue;
            }
            let (ca, cb) = (&a.capsules[i], &b.capsules[j]);
            let reach = margin + ca.radius + cb.radius;
            if segment_segment_distance_sq(&ca.a, &ca.b, &cb.a, &cb.b) <= reach * reach {
                return false;
            }
        }
    }
    true
}

/// Nearest self-collision pair of one arm among `pairs`
/// (from [`crate::ArmModel::self_collision_pairs`]); the carried piece is
/// checked against every capsule at least two frames away from the TCP.
pub fn self_distance(s: &ArmShapes, pairs: &[(usize, usize)]) -> Option<PairDistance> {
    let mut best: Option<PairDistance> = None;
    let mut consider = |i: usize, j: usize| {
        let d = capsule_capsule_distance(&s.capsules[i], &s.capsules[j]);
        if best.is_none_or(|b| d < b.distance) {
            best = Some(PairDistance {
                distance: d,
                capsule_a: i,
                capsule_b: j,
            });
        }
    };
    for &(i, j) in pairs {
        if i < s.len && j < s.len {
            consider(i, j);
        }
    }
    if s.carrying {
        let p = s.len - 1;
        for i in 0..p {
            if s.frames[p].0.abs_diff(s.frames[i].0) >= 2 {
                consider(i, p);
            }
        }
    }
    best
}

/// A collision or near miss, named for people: which arm links, how far.
#[derive(Clone, Debug, PartialEq)]
pub struct Contact {
    /// First link (URDF name, or `carried_piece`).
    pub link_a: String,
    /// Second link, or obstacle name for environment contacts.
    pub link_b: String,
    /// Separation, m (negative: overlap depth of the capsules).
    pub distance: f64,
}

impl Cell {
    /// Minimum distance between arm `a` at `qa` and arm `b` at `qb`, each
    /// optionally carrying a piece, with the links involved.
    pub fn arm_arm_distance(
        &self,
        a: &Arm,
        qa: &JointVector,
        carried_a: Option<&CarriedPiece>,
        b: &Arm,
        qb: &JointVector,
        carried_b: Option<&CarriedPiece>,
    ) -> Contact {
        let sa = a.shapes(qa, carried_a);
        let sb = b.shapes(qb, carried_b);
        let d = arm_arm_distance(&sa, &sb);
        Contact {
            link_a: sa.link_name(&a.model, d.capsule_a).to_string(),
            link_b: sb.link_name(&b.model, d.capsule_b).to_string(),
            distance: d.distance,
        }
    }

    /// The carried piece of this cell's piece size.
    pub fn carried_piece(&self) -> CarriedPiece {
        CarriedPiece {
            size: self.piece_size(),
        }
    }

    /// Nearest obstacle to arm `arm` at `q` (the base `link0` sits on the table
    /// and is not checked; a carried piece is not checked either, since it
    /// touches the table when placed). `None`: no obstacles.
    pub fn environment_distance(&self, arm: &Arm, q: &JointVector) -> Option<Contact> {
        let s = arm.shapes(q, None);
        let first = s.frames[..s.len]
            .iter()
            .position(|f| f.0 > 0)
            .unwrap_or(s.len);
        let d = self.environment.distance(&s.capsules[first..s.len])?;
        Some(Contact {
            link_a: s.link_name(&arm.model, first + d.capsule).to_string(),
            link_b: d.obstacle,
            distance: d.distance,
        })
    }

    /// Nearest self-collision pair of `arm` at `q`.
    pub fn self_distance(
        &self,
        arm: &Arm,
        q: &JointVector,
        carried: Option<&CarriedPiece>,
    ) -> Option<Contact> {
        let s = arm.shapes(q, carried);
        let d = self_distance(&s, &arm.self_pairs)?;
        Some(Contact {
            link_a: s.link_name(&arm.model, d.capsule_a).to_string(),
            link_b: s.link_name(&arm.model, d.capsule_b).to_string(),
            distance: d.distance,
        })
    }

    /// Whether `arm` at `q` is clear of the environment (by the environment
    /// margin) and of itself. `Err` carries the offending contact.
    pub fn check_static(
        &self,
        arm: &Arm,
        q: &JointVector,
        carried: Option<&CarriedPiece>,
    ) -> Result<(), Contact> {
        if let Some(c) = self.environment_distance(arm, q) {
            if c.distance <= self.config.environment_margin {
                return Err(c);
            }
        }
        if let Some(c) = self.self_distance(arm, q, carried) {
            if c.distance <= 0.0 {
                return Err(c);
            }
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests;
