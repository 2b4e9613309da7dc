//! One arm moving along a window of its trajectory against the other arm
//! standing still — the hybrid strategy's safe-point predicate, where the
//! general pair check ([`Cell::check_trajectory_pair`]) spends most of its
//! steps grazing past a parked arm.
//!
//! Conservative advancement as in the pair check, with the standing arm's
//! capsules placed once and two lower bounds on each capsule pair's distance
//! over a step of length `τ` (the step is the largest `τ` for which every
//! pair's best bound stays above the margin):
//! * first order: `d_ij − V τ` (`V`: point speed bound of the mover over the
//!   window, [`super::bounds`]); far pairs use their bounding spheres;
//! * second order, near pairs: the closest points of the two capsule axes give
//!   a plane with normal `n` that has the standing capsule on one side; the
//!   moving segment stays beyond it by at least
//!   `min_e n·(e − p_j) + (n·ė) τ − A τ²/2` over its endpoints `e` (their
//!   velocities `ė` exact from the Jacobian, `A` the point acceleration bound),
//!   which lets the check pass a parked arm at a small, slowly changing
//!   clearance in few steps where the first-order bound needs thousands.
//!
//! Steps are never shorter than `min_step` (then the guarantee is the
//! first-order bound over the step, as in the pair check) and never cross the
//! start of a carrying interval (the piece appears there and is sampled).

use super::bounds::{point_bounds, PointBounds};
use super::{carrying, ArmMotion, PairCheckOptions, PairEvent};
use crate::arm_model::DOF;
use crate::arm_shapes::{ArmShapes, CarriedPiece};
use crate::cell::{Arm, Cell};
use crate::collision::{arm_arm_distance, PairDistance};
use crate::distance_capsule_capsule::segment_segment_closest;
use crate::fk::ArmFrames;
use crate::JointVector;
use nalgebra::Vector3;

/// Longest step, s (keeps the speed window local).
const MAX_STEP: f64 = 2.0;

/// The arm that stands still, its capsules placed once.
#[derive(Clone, Debug)]
pub struct StillArm<'a> {
    /// The arm.
    pub arm: &'a Arm,
    /// Its capsules at its pose.
    pub shapes: ArmShapes,
}

impl<'a> StillArm<'a> {
    /// `arm` standing at `q`, holding `carried` if given.
    pub fn new(arm: &'a Arm, q: &JointVector, carried: Option<&CarriedPiece>) -> Self {
        Self {
            arm,
            shapes: arm.shapes(q, carried),
        }
    }
}

/// Result of a check against a standing arm.
#[derive(Clone, Debug, PartialEq)]
pub struct StillReport {
    /// The first sampled time (mover's trajectory time) with clearance at or
    /// below the margin: the nearest pair there.
    pub collision: Option<PairEvent>,
    /// States evaluated.
    pub steps: usize,
    /// Between samples the distance stayed above this value, m.
    pub guarantee: f64,
}

impl StillReport {
    /// Whether the window is collision-free.
    pub fn is_clear(&self) -> bool {
        self.collision.is_none()
    }
}

/// The mover at one state: capsules, joint axes and speeds.
struct MoverState {
    shapes: ArmShapes,
    axes: [(Vector3<f64>, Vector3<f64>); DOF],
    qd: JointVector,
}

impl MoverState {
    fn new(arm: &Arm, frames: &ArmFrames, qd: JointVector, piece: Option<&CarriedPiece>) -> Self {
        let shapes = ArmShapes::new(&arm.model, frames, piece);
        let axes = std::array::from_fn(|k| (frames.0[k + 1].z_axis(), frames.0[k + 1].p));
        Self { shapes, axes, qd }
    }

    /// Velocity of point `e` of capsule `i`, exact.
    fn velocity(&self, i: usize, e: &Vector3<f64>) -> Vector3<f64> {
        // Link frame f moves with joints 0..f (the palm and the TCP with all).
        let joints = self.shapes.frames[i].0.min(DOF);
        (0..joints).fold(Vector3::zeros(), |v, k| {
            let (z, o) = &self.axes[k];
            v + z.cross(&(e - o)) * self.qd[k]
        })
    }
}

/// First `τ ≥ 0` with `g + w τ − a τ²/2 = 0`, for `g ≥ 0` (∞ if never).
fn first_root(g: f64, w: f64, a: f64) -> f64 {
    if a <= 0.0 {
        return if w >= 0.0 { f64::INFINITY } else { g / -w };
    }
    (w + (w * w + 2.0 * a * g).sqrt()) / a
}

/// The step from state `m` against `still` within `horizon` (bounds `b`
/// valid over it), with the distance at `m`; `Err(nearest pair)` when the
/// arms are within the margin.
fn step(
    m: &MoverState,
    still: &ArmShapes,
    b: &PointBounds,
    margin: f64,
    horizon: f64,
) -> Result<(f64, f64), PairDistance> {
    let (sa, sb) = (&m.shapes, still);
    // The nearest pair first: it decides a collision, and its step (an upper
    // bound of the answer) lets most other pairs be skipped.
    let near = arm_arm_distance(sa, sb);
    if near.distance <= margin {
        return Err(near);
    }
    let (i0, j0) = (near.capsule_a, near.capsule_b);
    let mut tau = pair_step(m, sb, (i0, j0), b, margin, horizon);
    for i in 0..sa.len {
        for j in 0..sb.len {
            // Bounding spheres farther apart than the margin plus the mover's
            // travel within the current step: skip (a squared comparison).
            let reach = sa.radii[i] + sb.radii[j] + margin + b.speed * tau;
            if (i, j) == (i0, j0) || (sa.centers[i] - sb.centers[j]).norm_squared() > reach * reach
            {
                continue;
            }
            tau = pair_step(m, sb, (i, j), b, margin, tau);
        }
    }
    Ok((tau, near.distance))
}

/// The step (at most `tau`) over which capsule pair `(i, j)` provably stays
/// beyond the margin: the larger of the first- and second-order bounds.
fn pair_step(
    m: &MoverState,
    sb: &ArmShapes,
    (i, j): (usize, usize),
    b: &PointBounds,
    margin: f64,
    tau: f64,
) -> f64 {
    let (ca, cb) = (&m.shapes.capsules[i], &sb.capsules[j]);
    let (pa, pb) = segment_segment_closest(&ca.a, &ca.b, &cb.a, &cb.b);
    let axis_gap = (pa - pb).norm();
    let radii = ca.radius + cb.radius + margin;
    let gap = (axis_gap - radii).max(0.0);
    let first = if b.speed > 0.0 {
        gap / b.speed
    } else {
        f64::INFINITY
    };
    if first >= tau || axis_gap <= 0.0 {
        return tau.min(first);
    }
    let n = (pa - pb) / axis_gap;
    let second = [ca.a, ca.b]
        .iter()
        .map(|e| {
            let g = (n.dot(&(e - pb)) - radii).max(0.0);
            first_root(g, n.dot(&m.velocity(i, e)), b.acceleration)
        })
        .fold(f64::INFINITY, f64::min);
    tau.min(first.max(second))
}

impl Cell {
    /// Checks `mover` along its trajectory on `[from, to]` (its own time)
    /// against `still` standing where it is (see the module docs); stops at
    /// the first collision.
    pub fn check_against_still(
        &self,
        mover: &ArmMotion,
        (from, to): (f64, f64),
        still: &StillArm,
        opts: &PairCheckOptions,
    ) -> StillReport {
        let (arm, traj) = (mover.arm, mover.trajectory);
        let piece_r = mover.piece.local_capsule().1.norm() + mover.piece.local_capsule().2;
        let radii = arm.model.motion_radii(piece_r);
        let to = to.max(from);
        let next_pickup = |t: f64| {
            mover
                .carrying
                .iter()
                .map(|(a, _)| *a)
                .filter(|a| *a > t)
                .fold(to, f64::min)
        };
        let (mut t, mut guess) = (from, opts.min_step.max(0.01));
        let (mut steps, mut guarantee) = (0, f64::INFINITY);
        loop {
            let (q, qd) = traj.sample(t);
            let held = carrying(mover, t);
            let m = MoverState::new(arm, &arm.fk(&q), qd, held.as_ref());
            steps += 1;
            let cap = next_pickup(t) - t;
            let horizon = guess.min(cap).min(MAX_STEP);
            let b = point_bounds(traj, &radii, t, t + horizon.max(0.0));
            let (tau, d) = match step(&m, &still.shapes, &b, opts.margin, horizon) {
                Ok(x) => x,
                Err(d) => {
                    let name =
                        |a: &Arm, s: &ArmShapes, i: usize| s.link_name(&a.model, i).to_string();
                    let collision = Some(PairEvent {
                        time: t,
                        distance: d.distance,
                        arm_a: arm.name.clone(),
                        link_a: name(arm, &m.shapes, d.capsule_a),
                        arm_b: still.arm.name.clone(),
                        link_b: name(still.arm, &still.shapes, d.capsule_b),
                    });
                    return StillReport {
                        collision,
                        steps,
                        guarantee,
                    };
                }
            };
            if t >= to {
                break;
            }
            let dt = if tau >= opts.min_step {
                guarantee = guarantee.min(opts.margin);
                tau
            } else {
                guarantee = guarantee.min(d - b.speed * opts.min_step);
                opts.min_step.min(cap)
            };
            guess = if tau >= horizon {
                2.0 * guess
            } else {
                2.0 * tau
            }
            .max(opts.min_step);
            t = (t + dt).min(to);
        }
        StillReport {
            collision: None,
            steps,
            guarantee,
        }
    }
}

#[cfg(test)]
mod tests;
