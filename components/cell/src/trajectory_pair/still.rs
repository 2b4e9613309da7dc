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
use crate::arm_model::JointVector;
use crate::arm_model::{FrameId, DOF};
use crate::arm_shapes::{ArmShapes, CarriedPiece, MAX_CAPSULES};
use crate::cell::{Arm, Cell};
use crate::collision::arm_arm_distance;
use crate::distance_capsule_capsule::segment_segment_closest;
use crate::fk::ArmFrames;
use nalgebra::Vector3;

/// Longest step, s (keeps the speed window local).
const MAX_STEP: f64 = 1.0;

/// The arm that stands still, its capsules placed once, with a sphere
/// around all of them (a mover capsule far from it skips every pair).
#[derive(Clone, Debug)]
pub struct StillArm<'a> {
    /// The arm.
    pub arm: &'a Arm,
    /// Its capsules at its pose.
    pub shapes: ArmShapes,
    /// Centre and radius of a sphere containing every capsule.
    pub bound: (Vector3<f64>, f64),
}

impl<'a> StillArm<'a> {
    /// `arm` standing at `q`, holding `carried` if given.
    pub fn new(arm: &'a Arm, q: &JointVector, carried: Option<&CarriedPiece>) -> Self {
        let shapes = arm.shapes(q, carried);
        let centers = &shapes.centers[..shapes.len];
        let (lo, hi) = centers.iter().fold(
            (
                Vector3::repeat(f64::INFINITY),
                Vector3::repeat(f64::NEG_INFINITY),
            ),
            |(lo, hi), c| (lo.inf(c), hi.sup(c)),
        );
        let mid = (lo + hi) * 0.5;
        let radius = (0..shapes.len)
            .map(|j| (shapes.centers[j] - mid).norm() + shapes.radii[j])
            .fold(0.0, f64::max);
        Self {
            arm,
            shapes,
            bound: (mid, radius),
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

/// The mover at one state: capsules and the exact velocities of their ends.
struct MoverState {
    shapes: ArmShapes,
    /// Velocity of each capsule's `a` and `b` end, m/s.
    ends: [[Vector3<f64>; 2]; MAX_CAPSULES],
}

impl MoverState {
    fn new(arm: &Arm, frames: &ArmFrames, qd: &JointVector, piece: Option<&CarriedPiece>) -> Self {
        let shapes = ArmShapes::new(&arm.model, frames, piece);
        // Angular velocity and origin velocity of every frame, down the chain:
        // frame k + 1 turns about its z by joint k; its origin is fixed in frame k;
        // the palm and the TCP are fixed in the last link.
        let mut w = [Vector3::zeros(); FrameId::COUNT];
        let mut v = [Vector3::zeros(); FrameId::COUNT];
        for f in 1..FrameId::COUNT {
            let (prev, here) = (&frames.0[f - 1], &frames.0[f]);
            v[f] = v[f - 1] + w[f - 1].cross(&(here.p - prev.p));
            w[f] = w[f - 1];
            if f <= DOF {
                w[f] += here.z_axis() * qd[f - 1];
            }
        }
        let mut ends = [[Vector3::zeros(); 2]; MAX_CAPSULES];
        for (i, e) in ends.iter_mut().enumerate().take(shapes.len) {
            let f = shapes.frames[i].0;
            let o = frames.0[f].p;
            let c = &shapes.capsules[i];
            *e = [c.a, c.b].map(|x| v[f] + w[f].cross(&(x - o)));
        }
        Self { shapes, ends }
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
/// valid over it) and the pair that limits it; `Err` when a capsule pair is
/// within the margin. The pair that limited the last step (`hint`) goes
/// first: its step bounds the answer, so most other pairs are skipped.
fn step(
    m: &MoverState,
    still: &StillArm,
    b: &PointBounds,
    margin: f64,
    horizon: f64,
    hint: (usize, usize),
) -> Result<(f64, (usize, usize)), ()> {
    let (sa, sb) = (&m.shapes, &still.shapes);
    let (centre, radius) = still.bound;
    let mut limit = hint;
    let mut tau = if hint.0 < sa.len && hint.1 < sb.len {
        pair_step(m, sb, hint, b, margin, horizon)?
    } else {
        horizon
    };
    for i in 0..sa.len {
        let whole = sa.radii[i] + radius + margin + b.speed * tau;
        if (sa.centers[i] - centre).norm_squared() > whole * whole && i != hint.0 {
            continue;
        }
        for j in 0..sb.len {
            // Bounding spheres farther apart than the margin plus the mover's
            // travel within the current step: skip (a squared comparison).
            // Pairs whose spheres are within the margin are always checked.
            let reach = sa.radii[i] + sb.radii[j] + margin;
            let apart = sa.centers[i] - sb.centers[j];
            let d2 = apart.norm_squared();
            if d2 > (reach + b.speed * tau).powi(2) || (i, j) == hint {
                continue;
            }
            // The spheres' second-order bound (concave in τ: checking τ suffices).
            if d2 > reach * reach {
                let d = d2.sqrt();
                let vc = (m.ends[i][0] + m.ends[i][1]) * 0.5;
                let lb = d - reach + apart.dot(&vc) / d * tau - 0.5 * b.acceleration * tau * tau;
                if lb > 0.0 {
                    continue;
                }
            }
            let t = pair_step(m, sb, (i, j), b, margin, tau)?;
            if t < tau {
                (tau, limit) = (t, (i, j));
            }
        }
    }
    Ok((tau, limit))
}

/// The step (at most `tau`) over which capsule pair `(i, j)` provably stays
/// beyond the margin: the larger of the first- and second-order bounds;
/// `Err` when it is within the margin.
fn pair_step(
    m: &MoverState,
    sb: &ArmShapes,
    (i, j): (usize, usize),
    b: &PointBounds,
    margin: f64,
    tau: f64,
) -> Result<f64, ()> {
    let (ca, cb) = (&m.shapes.capsules[i], &sb.capsules[j]);
    let (pa, pb) = segment_segment_closest(&ca.a, &ca.b, &cb.a, &cb.b);
    let axis_gap = (pa - pb).norm();
    let radii = ca.radius + cb.radius + margin;
    if axis_gap <= radii {
        return Err(());
    }
    let gap = (axis_gap - radii).max(0.0);
    let first = if b.speed > 0.0 {
        gap / b.speed
    } else {
        f64::INFINITY
    };
    if first >= tau {
        return Ok(tau);
    }
    let n = (pa - pb) / axis_gap;
    let second = [ca.a, ca.b]
        .iter()
        .zip(&m.ends[i])
        .map(|(e, ve)| {
            let g = (n.dot(&(e - pb)) - radii).max(0.0);
            first_root(g, n.dot(ve), b.acceleration)
        })
        .fold(f64::INFINITY, f64::min);
    Ok(tau.min(first.max(second)))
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
        // The first step may be long: bounds over a long window are only
        // somewhat looser, and a short first guess costs a ramp of steps.
        let (mut t, mut guess, mut hint) = (from, MAX_STEP.max(opts.min_step), (0, 0));
        let (mut steps, mut guarantee) = (0, f64::INFINITY);
        loop {
            let (q, qd) = traj.sample(t);
            let held = carrying(mover, t);
            let m = MoverState::new(arm, &arm.fk(&q), &qd, held.as_ref());
            steps += 1;
            let cap = next_pickup(t) - t;
            let horizon = guess.min(cap).min(MAX_STEP);
            let b = point_bounds(traj, &radii, t, t + horizon.max(0.0));
            let Ok((tau, limit)) = step(&m, still, &b, opts.margin, horizon, hint) else {
                let d = arm_arm_distance(&m.shapes, &still.shapes);
                let name = |a: &Arm, s: &ArmShapes, i: usize| s.link_name(&a.model, i).to_string();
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
            };
            hint = limit;
            if t >= to {
                break;
            }
            let dt = if tau >= opts.min_step {
                guarantee = guarantee.min(opts.margin);
                tau
            } else {
                let d = arm_arm_distance(&m.shapes, &still.shapes).distance;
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
