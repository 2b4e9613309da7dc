//! Simultaneous hybrid strategy (paper §3.4.2): rounds together; when a round
//! would collide, both arms move together to the **safe point**, then the arm
//! nearer its target finishes its round while the other waits, then the other.
//!
//! The safe point is a time `s` of the round's planned trajectories (both are
//! cut at the same `s`, so they stay time-aligned) with:
//! 1. both moving together on `[0, s]` collision-free: `s` before the first
//!    collision `t_c` (the candidates are `0, h, 2h, … < t_c`);
//! 2. the first arm's rest of the round clear of the second arm standing at
//!    its pose at `s` — one pair check per candidate;
//! 3. the second arm's rest of the round clear of the first arm standing at
//!    its round end — independent of `s` up to a threshold: one check of the
//!    second arm's trajectory *reversed* against the first arm's end pose
//!    gives the last contact time `τ`, and (3) holds exactly for `s > τ`.
//!
//! The search ([`crate::strategy::safe_point`]) walks the candidates from the end
//! (latest) back to the start. "Nearer its target" is the arm with less of
//! its round left at `t_c`; if no candidate is safe in that order the other
//! order is tried. Stopping at `s` and starting again re-times both
//! trajectories ([`crate::strategy::retime`]); the final plan is verified as a whole.

use crate::error::Result;
use crate::plan::rounds::{RoundMotion, RoundPlan};
use crate::plan::timeline::ArmTimeline;
use crate::plan::{ExecutionPlan, Resolution};
use crate::planner::ArmPlanner;
use crate::strategy::retime::{start_from, stop_together};
use crate::strategy::safe_point::{search, SafePointSearch};
use crate::strategy::simultaneous::{nearer_first, run_rounds};
use crate::strategy::Strategy;
use crate::verify::PredictedCollision;
use tma_cell::trajectory_pair::still::StillArm;
use tma_cell::trajectory_pair::ArmMotion;
use tma_cell::Cell;

/// Options of the safe-point search.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SafePointOptions {
    /// Which search.
    pub search: SafePointSearch,
    /// Spacing of the candidate times, s.
    pub resolution_s: f64,
}

impl Default for SafePointOptions {
    fn default() -> Self {
        Self {
            search: SafePointSearch::Binary,
            resolution_s: 0.1,
        }
    }
}

/// A safe point found for one round.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SafePoint {
    /// Which arm of the pair (0 or 1) finishes first.
    pub first: usize,
    /// Time into the round's trajectories, s.
    pub at_s: f64,
    /// Predicate evaluations made, over both orders when the preferred one
    /// had no safe candidate (geometric checks, not counting the reversed
    /// check of each order).
    pub evaluations: usize,
}

/// The safe-point predicate of one arm order (conditions 2 and 3 of the
/// module docs; condition 1 is the candidate range), with its
/// `s`-independent part precomputed. Both conditions are checks of one arm
/// moving against the other standing still
/// ([`tma_cell::Cell::check_against_still`]: the standing arm's capsules
/// placed once, the mover followed on a window of its own trajectory, so no
/// candidate builds a trajectory).
pub struct SafePointPredicate<'a> {
    cell: &'a Cell,
    first: &'a RoundMotion,
    second: &'a RoundMotion,
    /// Condition 3 holds for `s > last_contact`.
    last_contact: f64,
}

impl<'a> SafePointPredicate<'a> {
    /// The predicate for `first` finishing first, then `second`.
    pub fn new(cell: &'a Cell, first: &'a RoundMotion, second: &'a RoundMotion) -> Self {
        let end = first.trajectory.end_time();
        let piece = cell.carried_piece();
        let parked = StillArm::new(
            &cell.arms[first.arm],
            &first.trajectory.end(),
            first.is_carrying(end).then_some(&piece),
        );
        let rev = second.trajectory.reversed();
        let t2 = second.trajectory.end_time();
        let rev_carry: Vec<(f64, f64)> = second
            .carrying
            .iter()
            .map(|(a, b)| (t2 - b, t2 - a))
            .collect();
        let b = ArmMotion {
            arm: &cell.arms[second.arm],
            trajectory: &rev,
            carrying: &rev_carry,
            piece,
        };
        let last_contact = cell
            .check_against_still(&b, (0.0, t2), &parked, &cell.pair_check_options())
            .collision
            .map_or(f64::NEG_INFINITY, |c| t2 - c.time);
        Self {
            cell,
            first,
            second,
            last_contact,
        }
    }

    /// Whether stopping both at `s` lets them finish one after the other.
    pub fn safe(&self, s: f64) -> bool {
        if s <= self.last_contact {
            return false;
        }
        let piece = self.cell.carried_piece();
        let parked = StillArm::new(
            &self.cell.arms[self.second.arm],
            &self.second.trajectory.position(s),
            self.second.is_carrying(s).then_some(&piece),
        );
        let window = (s, self.first.trajectory.end_time());
        let opts = self.cell.pair_check_options();
        self.cell
            .check_against_still(&self.first.view(self.cell), window, &parked, &opts)
            .is_clear()
    }
}

/// Candidate spacing and count for a collision at `collision_s`: `0, h, …, (n−1)·h < t_c`.
pub fn candidates(collision_s: f64, opts: &SafePointOptions) -> (f64, usize) {
    let h = opts.resolution_s.max(1e-3);
    (h, ((collision_s / h).ceil() as usize).max(1))
}

/// What one safe-point search of a round did: its answer and the predicate
/// evaluations it made, found or not (the safe-point study reports both).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SafePointAttempt {
    /// The safe point; `None` when no candidate is safe in either order.
    pub found: Option<SafePoint>,
    /// Predicate evaluations over both orders tried (as [`SafePoint::evaluations`]).
    pub evaluations: usize,
    /// Candidates per order (`0, h, …, (n−1)·h`, [`candidates`]).
    pub candidates: usize,
}

/// [`find_safe_point`] with what the search cost, also when it finds nothing.
pub fn attempt_safe_point(
    cell: &Cell,
    pair: &[RoundMotion; 2],
    collision_s: f64,
    opts: &SafePointOptions,
) -> SafePointAttempt {
    let (h, n) = candidates(collision_s, opts);
    let preferred = nearer_first(pair, collision_s);
    let mut evaluations = 0;
    for first in [preferred, 1 - preferred] {
        let p = SafePointPredicate::new(cell, &pair[first], &pair[1 - first]);
        let found = search(opts.search, n, |i| {
            evaluations += 1;
            p.safe(i as f64 * h)
        });
        if let Some(f) = found {
            let sp = SafePoint {
                first,
                at_s: f.index as f64 * h,
                evaluations,
            };
            return SafePointAttempt {
                found: Some(sp),
                evaluations,
                candidates: n,
            };
        }
    }
    SafePointAttempt {
        found: None,
        evaluations,
        candidates: n,
    }
}

/// The safe point of a round whose first collision is at `collision_s`
/// (see the module docs); `None` when no candidate is safe in either order.
pub fn find_safe_point(
    cell: &Cell,
    pair: &[RoundMotion; 2],
    collision_s: f64,
    opts: &SafePointOptions,
) -> Option<SafePoint> {
    attempt_safe_point(cell, pair, collision_s, opts).found
}

/// Appends one round to the timelines at the safe point `sp`.
fn push_at_safe_point(
    cell: &Cell,
    arms: &mut [ArmTimeline; 2],
    r: usize,
    pair: &[RoundMotion; 2],
    sp: &SafePoint,
) {
    let s = sp.at_s;
    let views: Vec<_> = pair
        .iter()
        .map(|m| (&cell.arms[m.arm], &m.trajectory))
        .collect();
    let (together, warp) = stop_together(cell, &views, s);
    for (k, t) in together.into_iter().enumerate() {
        arms[k].push_part(&pair[k], r, (-1.0, s), t, |x| warp.inverse(x));
    }
    let (f, g) = (sp.first, 1 - sp.first);
    for (k, other) in [(f, g), (g, f)] {
        let m = &pair[k];
        let (t, w) = start_from(cell, &cell.arms[m.arm], &m.trajectory, s);
        arms[k].push_part(m, r, (s, m.duration()), t, |x| w.inverse(x));
        let end = arms[k].end_s();
        arms[other].wait_until(end, "the other arm finishes its round alone");
    }
}

/// The hybrid plan of `rounds`. A round with no safe point in either order
/// (the waiting arm blocks the other at every candidate, `s = 0` included)
/// runs one arm after the other, the waiting one parked if it blocks
/// ([`crate::strategy::solo`]).
pub fn hybrid(
    cell: &Cell,
    planner: &dyn ArmPlanner,
    rounds: &RoundPlan,
    opts: &SafePointOptions,
) -> Result<ExecutionPlan> {
    hybrid_with(cell, planner, rounds, &mut |_, pair, c| {
        find_safe_point(cell, pair, c.time_s, opts)
    })
}

/// Where [`hybrid_with`] gets the safe point of a colliding round: from the
/// round index, the round's pair and its first collision (`None`: no safe point).
pub type SafePointFinder<'f> =
    dyn FnMut(usize, &[RoundMotion; 2], &PredictedCollision) -> Option<SafePoint> + 'f;

/// [`hybrid`] with the safe point of each colliding round given by `find`
/// (round index, the round's pair as the hybrid runs it, its first
/// collision): the safe-point study times every search on exactly the
/// rounds the hybrid resolves, and continues with one of them.
pub fn hybrid_with(
    cell: &Cell,
    planner: &dyn ArmPlanner,
    rounds: &RoundPlan,
    find: &mut SafePointFinder,
) -> Result<ExecutionPlan> {
    let mut resolve =
        |arms: &mut [ArmTimeline; 2], r: usize, pair: &[RoundMotion; 2], c: &PredictedCollision| {
            let sp = find(r, pair, c)?;
            push_at_safe_point(cell, arms, r, pair, &sp);
            Some(Resolution::SafePoint {
                at_s: sp.at_s,
                first: arms[sp.first].arm.clone(),
                evaluations: sp.evaluations,
            })
        };
    run_rounds(cell, planner, rounds, Strategy::Hybrid, &mut resolve)
}
