//! Checking two arms' time-aligned trajectories for arm–arm collision, with a
//! guarantee that no collision slips between samples.
//!
//! Conservative advancement: at time t the exact minimum distance `d` between the
//! arms is computed; no point of either arm moves faster than
//! `V = Σ_j |q̇_j|max · R_j` (per arm, [`crate::ArmModel::motion_radii`], with
//! exact per-segment speed bounds of the Hermite interpolation), so the distance
//! cannot fall below the margin before `t + (d − margin) / (V_a + V_b)`. The check
//! jumps there. Steps are never shorter than `min_step`, so the distance between
//! samples is guaranteed to stay above `margin − (V_a + V_b)·min_step` (a few
//! micrometres with the defaults) — this is stated in [`PairReport::guarantee`].
//!
//! Both trajectories share t = 0; each holds its last position after it ends.
//!
//! [`still`] is the same check specialised for one arm moving against the other
//! standing still (the hybrid strategy's safe point), with a second-order bound
//! that passes a parked arm at a small clearance in few steps; [`bounds`] holds
//! the kinematic bounds both need.

use crate::arm_model::DOF;
use crate::arm_shapes::{ArmShapes, CarriedPiece};
use crate::cell::{Arm, Cell};
use crate::collision::{arm_arm_distance, PairDistance};
use crate::trajectory::JointTrajectory;

pub mod bounds;
pub mod still;

/// One arm's side of a trajectory pair.
#[derive(Clone, Copy, Debug)]
pub struct ArmMotion<'a> {
    /// The arm.
    pub arm: &'a Arm,
    /// Its trajectory.
    pub trajectory: &'a JointTrajectory,
    /// Time intervals `[from, to]` (s) during which it carries a piece.
    pub carrying: &'a [(f64, f64)],
    /// The piece it carries in those intervals.
    pub piece: CarriedPiece,
}

/// Options of the check.
#[derive(Clone, Copy, Debug)]
pub struct PairCheckOptions {
    /// Required clearance, m (the cell's `safety.margin_m` by default).
    pub margin: f64,
    /// Shortest step, s.
    pub min_step: f64,
    /// Stop at the first collision (`true`) or scan the whole pair (`false`, to
    /// report the overall minimum distance).
    pub stop_at_first: bool,
}

/// Where the arms came closest or collided.
#[derive(Clone, Debug, PartialEq)]
pub struct PairEvent {
    /// Time, s.
    pub time: f64,
    /// Distance, m (negative: capsules overlap).
    pub distance: f64,
    /// Arm names and links of the nearest pair.
    pub arm_a: String,
    /// Link of arm a (URDF name or `carried_piece`).
    pub link_a: String,
    /// Name of arm b.
    pub arm_b: String,
    /// Link of arm b.
    pub link_b: String,
}

/// Result of checking a trajectory pair.
#[derive(Clone, Debug, PartialEq)]
pub struct PairReport {
    /// The first time the clearance fell to or below the margin, if it did.
    pub collision: Option<PairEvent>,
    /// The smallest distance seen at any sample (up to the collision when stopping at it).
    pub closest: PairEvent,
    /// Number of states evaluated.
    pub steps: usize,
    /// Between samples the distance stayed above this value, m.
    pub guarantee: f64,
}

impl PairReport {
    /// Whether the pair is collision-free.
    pub fn is_clear(&self) -> bool {
        self.collision.is_none()
    }
}

/// Upper bound on point speeds (m/s) of one arm, per time bucket of width `bucket`.
/// The longest step from `t` that cannot close `gap` (m) at the point speed
/// bound `speed(t0, t1)` over the step: `gap / V`, with `V` re-evaluated
/// over the longer window a few times (to `end − t` when nothing moves).
pub(crate) fn safe_step(
    gap: f64,
    t: f64,
    end: f64,
    min_step: f64,
    speed: &impl Fn(f64, f64) -> f64,
) -> f64 {
    let mut v = speed(t, t + min_step);
    let mut dt = if v > 0.0 { gap / v } else { end - t };
    for _ in 0..4 {
        let v2 = speed(t, t + dt);
        if v2 <= v {
            break;
        }
        v = v2;
        dt = gap / v;
    }
    dt
}

pub(crate) fn speed_buckets(m: &ArmMotion, bucket: f64, buckets: usize) -> Vec<f64> {
    let piece_r = m.piece.local_capsule().1.norm() + m.piece.local_capsule().2;
    let radii = m.arm.model.motion_radii(piece_r);
    let bounds = m.trajectory.segment_speed_bounds();
    let samples = m.trajectory.samples();
    let mut out = vec![0.0f64; buckets];
    for (i, b) in bounds.iter().enumerate() {
        let v: f64 = (0..DOF).map(|k| b[k] * radii[k]).sum();
        let (t0, t1) = (samples[i].t, samples[i + 1].t);
        let first = ((t0 / bucket).floor().max(0.0) as usize).min(buckets - 1);
        let last = ((t1 / bucket).floor().max(0.0) as usize).min(buckets - 1);
        for o in &mut out[first..=last] {
            *o = o.max(v);
        }
    }
    out
}

fn carrying(m: &ArmMotion, t: f64) -> Option<CarriedPiece> {
    m.carrying
        .iter()
        .any(|(a, b)| (*a..=*b).contains(&t))
        .then_some(m.piece)
}

impl Cell {
    /// Default options: the cell's margin, 0.1 ms minimum step, stop at first collision.
    pub fn pair_check_options(&self) -> PairCheckOptions {
        PairCheckOptions {
            margin: self.margin(),
            min_step: 1e-4,
            stop_at_first: true,
        }
    }

    /// Checks two arms moving together along their trajectories from t = 0 to
    /// the later end (see the module docs for the guarantee).
    pub fn check_trajectory_pair(
        &self,
        a: &ArmMotion,
        b: &ArmMotion,
        opts: &PairCheckOptions,
    ) -> PairReport {
        let end = a
            .trajectory
            .end_time()
            .max(b.trajectory.end_time())
            .max(0.0);
        const BUCKET: f64 = 0.05;
        let buckets = ((end / BUCKET).ceil() as usize).max(1) + 1;
        let va = speed_buckets(a, BUCKET, buckets);
        let vb = speed_buckets(b, BUCKET, buckets);
        let speed = |t0: f64, t1: f64| {
            let i0 = ((t0 / BUCKET).floor().max(0.0) as usize).min(buckets - 1);
            let i1 = ((t1 / BUCKET).floor().max(0.0) as usize).min(buckets - 1);
            (i0..=i1).map(|i| va[i] + vb[i]).fold(0.0, f64::max)
        };
        let event = |t: f64| {
            let (qa, qb) = (a.trajectory.position(t), b.trajectory.position(t));
            let (pa, pb) = (carrying(a, t), carrying(b, t));
            let sa = a.arm.shapes(&qa, pa.as_ref());
            let sb = b.arm.shapes(&qb, pb.as_ref());
            let d = arm_arm_distance(&sa, &sb);
            (d, sa, sb)
        };
        let name = |arm: &Arm, s: &ArmShapes, i: usize| s.link_name(&arm.model, i).to_string();
        let make = |t: f64, d: &PairDistance, sa: &ArmShapes, sb: &ArmShapes| PairEvent {
            time: t,
            distance: d.distance,
            arm_a: a.arm.name.clone(),
            link_a: name(a.arm, sa, d.capsule_a),
            arm_b: b.arm.name.clone(),
            link_b: name(b.arm, sb, d.capsule_b),
        };
        let mut t = 0.0;
        let mut steps = 0;
        let mut closest: Option<PairEvent> = None;
        let mut collision = None;
        let mut guarantee = f64::INFINITY;
        loop {
            let (d, sa, sb) = event(t);
            steps += 1;
            if closest.as_ref().is_none_or(|c| d.distance < c.distance) {
                closest = Some(make(t, &d, &sa, &sb));
            }
            if d.distance <= opts.margin && collision.is_none() {
                collision = Some(make(t, &d, &sa, &sb));
                if opts.stop_at_first {
                    break;
                }
            }
            if t >= end {
                break;
            }
            // Step length from the clearance, with speeds over the window it spans.
            // Below the margin the same bound says how long the arms must stay in
            // collision, so a full scan also jumps through colliding stretches.
            let gap = (d.distance - opts.margin).abs();
            let mut dt = safe_step(gap, t, end, opts.min_step, &speed);
            if dt < opts.min_step {
                dt = opts.min_step;
                guarantee = guarantee.min(d.distance - speed(t, t + dt) * dt);
            } else if d.distance > opts.margin {
                guarantee = guarantee.min(opts.margin);
            } else {
                guarantee = guarantee.min(d.distance - speed(t, t + dt) * dt);
            }
            t = (t + dt).min(end);
        }
        let closest = closest.unwrap_or(PairEvent {
            time: 0.0,
            distance: f64::INFINITY,
            arm_a: a.arm.name.clone(),
            link_a: String::new(),
            arm_b: b.arm.name.clone(),
            link_b: String::new(),
        });
        PairReport {
            collision,
            closest,
            steps,
            guarantee,
        }
    }
}

#[cfg(test)]
mod tests;
