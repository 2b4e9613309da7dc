//! Collision checking of configurations and joint-space paths against the
//! environment (table, fixtures; by the cell's `safety.environment_margin_m`)
//! and the arm itself.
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
use tma_cell::arm_shapes::ArmShapes;
use tma_cell::distance_capsule_capsule::capsule_capsule_distance;
use tma_cell::{Arm, ArmModel, Cell, JointVector, DOF};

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

/// Checks one arm's configurations and segments in one cell.
#[derive(Clone, Debug)]
pub struct Checker<'a> {
    cell: &'a Cell,
    arm: &'a Arm,
    radii: Vec<JointVector>,
    /// Per self pair: the capsules and the joints that move one relative to the other.
    pairs: Vec<(usize, usize, [bool; DOF])>,
}

impl<'a> Checker<'a> {
    /// A checker for `arm` in `cell`.
    pub fn new(cell: &'a Cell, arm: &'a Arm) -> Self {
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
        Checker {
            cell,
            arm,
            radii: capsule_radii(&arm.model),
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
        let s = self.arm.shapes(q, None);
        let mut clear = f64::INFINITY;
        let mut step = f64::INFINITY;
        let rate = |r: &JointVector, mask: &[bool; DOF]| -> f64 {
            (0..DOF)
                .filter(|&k| mask[k])
                .map(|k| delta[k].abs() * r[k])
                .sum()
        };
        for c in 0..s.len.min(self.radii.len()) {
            if s.frames[c].0 == 0 {
                continue; // the base sits on the table
            }
            let Some(d) = self
                .cell
                .environment
                .distance(std::slice::from_ref(&s.capsules[c]))
            else {
                continue;
            };
            let gap = d.distance - self.cell.config.environment_margin;
            if gap <= 0.0 {
                return Err(PlanError::Collision {
                    link_a: s.link_name(&self.arm.model, c).to_string(),
                    link_b: d.obstacle,
                    distance_m: d.distance,
                });
            }
            clear = clear.min(gap);
            let v = rate(&self.radii[c], &[true; DOF]);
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
        let (a, b) = sweep(&k);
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
}
