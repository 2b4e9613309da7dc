//! Collision checking of configurations and joint-space paths against the
//! environment (table, fixtures; by the cell's `safety.environment_margin_m`)
//! and the arm itself, and against a motion's [`Scene`]: the pieces lying on
//! the table and the piece the gripper carries.
//!
//! A straight joint segment is certified by *conservative advancement*: a joint
//! step `Δq` moves a point of capsule `c` by at most `Σ_k |Δq_k|·R_kc`, where
//! `R_kc` bounds the distance from joint k's axis to the capsule along the
//! kinematic chain (fixed link offsets plus the capsule's extent), and moves
//! capsule `j` relative to capsule `i` of a self-collision pair only through
//! the joints between their links. At each check the segment advances by the
//! largest step that cannot close any gap (environment distance minus the
//! margin, per capsule; self distance, per pair), down to a floor of 1e-4 of
//! the segment. The per-capsule bounds are computed here because the cell's
//! [`tma_cell::ArmModel::motion_radii`] gives only the per-joint maximum over
//! all capsules, which would make every step as small as the worst capsule's.

use crate::error::{PlanError, Result};
use nalgebra::Vector3;
use tma_cell::arm_shapes::{ArmShapes, CarriedPiece};
use tma_cell::distance_capsule_capsule::capsule_capsule_distance;
use tma_cell::environment::face_bound;
pub use tma_cell::table_pieces::Scene;
use tma_cell::{Arm, ArmModel, Cell, Environment, Frame, JointVector, DOF};

/// Smallest step along a segment, as a fraction of it.
const MIN_STEP: f64 = 1e-4;

/// Chain bounds `R[c][k]`: distance from joint k's axis to capsule c, for every
/// model capsule; 0 for joints that do not move it.
fn capsule_radii(model: &ArmModel) -> Vec<JointVector> {
    let offset = |f: usize| -> f64 {
        match f {
            1..=7 => model.joints[f - 1].origin.p.norm(),
            8 => model.flange.p.norm(),
            9 => model.tool.p.norm(),
            _ => 0.0,
        }
    };
    model
        .capsules
        .iter()
        .map(|c| {
            let f = c.frame.0;
            std::array::from_fn(|j| {
                let k = j + 1; // frame of joint j
                if k > f.min(DOF) {
                    return 0.0;
                }
                (k + 1..=f).map(offset).sum::<f64>() + c.a.norm().max(c.b.norm()) + c.radius
            })
        })
        .collect()
}

/// Chain bounds of the carried piece: distance from joint k's axis to any
/// point of its capsule (it rides on the TCP).
fn carried_radii(model: &ArmModel, piece: &CarriedPiece) -> JointVector {
    let (a, b, r) = piece.local_capsule();
    let chain = model.flange.p.norm() + model.tool.p.norm();
    std::array::from_fn(|j| {
        let links: f64 = (j + 1..DOF).map(|f| model.joints[f].origin.p.norm()).sum();
        links + chain + a.norm().max(b.norm()) + r
    })
}

/// Checks one arm's configurations and segments in one cell.
#[derive(Clone, Debug)]
pub struct Checker<'a> {
    cell: &'a Cell,
    arm: &'a Arm,
    radii: Vec<JointVector>,
    /// Every static box (table first, then fixtures) as (world → box frame,
    /// half extents), for [`face_bound`].
    boxes: Vec<(Frame, Vector3<f64>)>,
    /// The scene's pieces: boxes for [`face_bound`] and shapes for exact distances.
    piece_boxes: Vec<(Frame, Vector3<f64>)>,
    pieces: Environment,
    /// The carried piece, its chain radii, and the fixtures it is checked against.
    carried: Option<(CarriedPiece, JointVector, Environment)>,
    /// Per self pair: the capsules and the joints that move one relative to the other.
    pairs: Vec<(usize, usize, [bool; DOF])>,
}

impl<'a> Checker<'a> {
    /// A checker for `arm` in `cell` (table, fixtures, itself).
    pub fn new(cell: &'a Cell, arm: &'a Arm) -> Self {
        Self::with_scene(cell, arm, &Scene::default())
    }

    /// A checker for `arm` in `cell` that also keeps clear of `scene`.
    pub fn with_scene(cell: &'a Cell, arm: &'a Arm, scene: &Scene) -> Self {
        let caps = &arm.model.capsules;
        let pairs = arm
            .self_pairs
            .iter()
            .filter(|(i, j)| *i < caps.len() && *j < caps.len())
            .map(|&(i, j)| {
                let (a, b) = (caps[i].frame.0.min(DOF), caps[j].frame.0.min(DOF));
                let (lo, hi) = (a.min(b), a.max(b));
                // Joints lo+1 ..= hi (1-based) move the outer link relative to the inner one.
                (i, j, std::array::from_fn(|k| k + 1 > lo && k < hi))
            })
            .collect();
        let boxes = std::iter::once(&cell.config.table)
            .chain(&cell.config.fixtures)
            .map(|b| (b.pose.inverse(), b.half))
            .collect();
        let half = cell.piece_size() * 0.5;
        let piece_boxes = scene
            .pieces
            .iter()
            .map(|t| (t.frame.inverse(), half))
            .collect();
        let carried = scene.carrying.then(|| {
            let piece = cell.carried_piece();
            let fixtures = Environment {
                obstacles: cell.environment.obstacles.iter().skip(1).cloned().collect(),
            };
            (piece, carried_radii(&arm.model, &piece), fixtures)
        });
        Checker {
            cell,
            arm,
            radii: capsule_radii(&arm.model),
            boxes,
            piece_boxes,
            pieces: cell.pieces_environment(&scene.pieces),
            carried,
            pairs,
        }
    }

    /// Clearance of `q`, m: the smallest of the environment distances minus the
    /// environment margin and the self-collision distances. `Err` when that is
    /// not positive.
    pub fn clearance(&self, q: &JointVector) -> Result<f64> {
        self.safe_step(q, &[0.0; DOF]).map(|(clear, _)| clear)
    }

    /// Clearance at `q` and the largest fraction of the joint step `delta` that
    /// cannot make contact.
    fn safe_step(&self, q: &JointVector, delta: &JointVector) -> Result<(f64, f64)> {
        let s = self.arm.shapes(q, self.carried.as_ref().map(|c| &c.0));
        let mut clear = f64::INFINITY;
        let mut step = f64::INFINITY;
        let rate = |r: &JointVector, mask: &[bool; DOF]| -> f64 {
            (0..DOF)
                .filter(|&k| mask[k])
                .map(|k| delta[k].abs() * r[k])
                .sum()
        };
        let margin = self.cell.config.environment_margin;
        let piece_margin = self.cell.piece_margin();
        for c in 0..s.len {
            let carried = match &self.carried {
                Some(k) if s.carrying && c + 1 == s.len => Some(k),
                _ => None,
            };
            if carried.is_none() && (c >= self.radii.len() || s.frames[c].0 == 0) {
                continue; // the base sits on the table
            }
            // The carried piece is lowered onto the table: fixtures and pieces only.
            let statics = if carried.is_some() {
                &self.boxes[1..]
            } else {
                &self.boxes[..]
            };
            // Per kind of obstacle, with its own margin.
            let one = std::slice::from_ref(&s.capsules[c]);
            let kinds = [
                (
                    statics,
                    margin,
                    carried.map_or(&self.cell.environment, |k| &k.2),
                ),
                (&self.piece_boxes[..], piece_margin, &self.pieces),
            ];
            let mut gap = f64::INFINITY;
            for (k, (boxes, margin, exact)) in kinds.into_iter().enumerate() {
                // A cheap lower bound first (for the carried piece its capsule's,
                // which holds the box); the exact (parry) distance only when it is
                // not enough. The carried piece against pieces as its box: its
                // capsule covers the corners and reaches 3.5 cm below it.
                let bound = boxes
                    .iter()
                    .map(|(inv, half)| face_bound(inv, half, &s.capsules[c]))
                    .fold(f64::INFINITY, f64::min);
                if bound > margin {
                    gap = gap.min(bound - margin);
                    continue;
                }
                let d = if k == 1 && carried.is_some() {
                    exact.box_distance(&self.arm.fk_tcp(q), &(self.cell.piece_size() * 0.5))
                } else {
                    exact.distance(one)
                };
                let Some(d) = d else {
                    continue;
                };
                if d.distance <= margin {
                    return Err(PlanError::Collision {
                        link_a: s.link_name(&self.arm.model, c).to_string(),
                        link_b: d.obstacle,
                        distance_m: d.distance,
                    });
                }
                gap = gap.min(d.distance - margin);
            }
            if !gap.is_finite() {
                continue;
            }
            clear = clear.min(gap);
            let radii = match carried {
                Some(k) => &k.1,
                None => &self.radii[c],
            };
            let v = rate(radii, &[true; DOF]);
            if v > 0.0 {
                step = step.min(gap / v);
            }
        }
        for (i, j, mask) in &self.pairs {
            let d = capsule_capsule_distance(&s.capsules[*i], &s.capsules[*j]);
            if d <= 0.0 {
                return Err(self_contact(&s, self.arm, *i, *j, d));
            }
            clear = clear.min(d);
            let outer = if self.arm.model.capsules[*i].frame > self.arm.model.capsules[*j].frame {
                *i
            } else {
                *j
            };
            let v = rate(&self.radii[outer], mask);
            if v > 0.0 {
                step = step.min(d / v);
            }
        }
        Ok((clear, step))
    }

    /// Whether the straight joint segment `a → b` is clear everywhere.
    pub fn segment(&self, a: &JointVector, b: &JointVector) -> Result<()> {
        let delta: JointVector = std::array::from_fn(|k| b[k] - a[k]);
        let mut s = 0.0;
        loop {
            let q: JointVector = std::array::from_fn(|k| a[k] + s * delta[k]);
            let (_, step) = self.safe_step(&q, &delta)?;
            if s >= 1.0 {
                return Ok(());
            }
            s = (s + step.max(MIN_STEP)).min(1.0);
        }
    }

    /// Whether the polyline through `path` is clear.
    pub fn polyline(&self, path: &[JointVector]) -> Result<()> {
        if let [only] = path {
            self.clearance(only)?;
        }
        path.windows(2).try_for_each(|w| self.segment(&w[0], &w[1]))
    }
}

fn self_contact(s: &ArmShapes, arm: &Arm, i: usize, j: usize, d: f64) -> PlanError {
    PlanError::Collision {
        link_a: s.link_name(&arm.model, i).to_string(),
        link_b: s.link_name(&arm.model, j).to_string(),
        distance_m: d,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::test_cell::{cell, cell_with_post, sweep};

    #[test]
    fn home_is_clear_and_a_sweep_through_the_table_is_not() {
        let c = cell();
        let arm = &c.arms[0];
        let k = Checker::new(c, arm);
        let home_clear = k.clearance(&arm.home).map_err(|e| e.to_string());
        // At home the palm is 5 mm from link 5 (joint 6 at 90°): the smallest gap.
        assert!(
            matches!(home_clear, Ok(d) if d > 0.002 && d < 0.01),
            "{home_clear:?}"
        );
        // Shoulder pitched far forward and the elbow straight: the arm lies in the table.
        let down = [0.0, 1.9, 0.0, -0.2, 0.0, 0.5, 0.0];
        let e = k.segment(&arm.home, &down);
        assert!(
            matches!(&e, Err(PlanError::Collision { link_b, .. }) if link_b == "table"),
            "{e:?}"
        );
        assert!(k.segment(&arm.home, &arm.home).is_ok());
    }

    #[test]
    fn advancement_finds_a_contact_between_clear_ends() {
        let c = cell_with_post();
        let arm = &c.arms[0];
        let k = Checker::new(c, arm);
        // Joint 1 sweeps the arm across the 6 cm post: both ends clear, the middle not.
        let (a, b) = sweep(|q| k.clearance(q).is_ok());
        let e = k.segment(&a, &b);
        assert!(
            matches!(&e, Err(PlanError::Collision { link_b, .. }) if link_b == "post"),
            "{e:?}"
        );
        assert!(
            Checker::new(cell(), &cell().arms[0])
                .segment(&a, &b)
                .is_ok(),
            "no post, no contact"
        );
    }

    #[test]
    fn face_bound_is_a_lower_bound_exact_above_the_table() {
        let c = cell_with_post();
        let boxes: Vec<(Frame, Vector3<f64>)> = std::iter::once(&c.config.table)
            .chain(&c.config.fixtures)
            .map(|b| (b.pose.inverse(), b.half))
            .collect();
        let cap = |a: [f64; 3], b: [f64; 3]| tma_cell::Capsule {
            a: Vector3::from(a),
            b: Vector3::from(b),
            radius: 0.03,
        };
        let above = cap([0.3, 0.2, 0.3], [0.4, 0.1, 0.5]);
        let table = face_bound(&boxes[0].0, &boxes[0].1, &above);
        assert!((table - 0.27).abs() < 1e-12, "{table}");
        for k in 0..200 {
            let t = k as f64 * 0.05;
            let cp = cap(
                [
                    0.8 * t.sin(),
                    0.5 * (1.3 * t).cos(),
                    0.05 + 0.3 * t.cos().abs(),
                ],
                [0.1, -0.2 * t.sin(), 0.6],
            );
            let exact = c
                .environment
                .distance(std::slice::from_ref(&cp))
                .map_or(f64::INFINITY, |d| d.distance);
            let bound = boxes
                .iter()
                .map(|(i, h)| face_bound(i, h, &cp))
                .fold(f64::INFINITY, f64::min);
            assert!(
                bound <= exact + 1e-9,
                "sample {k}: bound {bound} > exact {exact}"
            );
        }
    }
}
