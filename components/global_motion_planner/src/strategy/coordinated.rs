//! Coordinated strategy (ours): keep both planned paths and resolve a round's
//! collision by delaying one arm — the smallest delay, at the best pause
//! point, for the arm whose delay costs least.
//!
//! On the coordination diagram of a round (arm A's time on one axis, arm B's
//! on the other) executing together is the diagonal; the collision is a
//! region it crosses. Pausing arm B for `δ` at time `p` of its trajectory
//! moves the rest of its diagonal by `δ`. Candidates: each arm as the delayed
//! one; pause points `p` where that arm is at rest in its plan (the start of
//! the round, and every waypoint where the planned trajectory stops), before
//! the collision; delays scanned on a coarse grid until the pair check is
//! clear, then refined on a fine grid below that (the first clear fine delay).
//! The candidate with the earliest round end `max(T_A, T_B + δ)` wins; a scan
//! stops as soon as it cannot beat the best so far. Pausing only at rest
//! points keeps the delayed trajectory exactly the planned one, stopped where
//! it stopped anyway.

use crate::error::Result;
use crate::plan::motion::Motion;
use crate::plan::rounds::{RoundMotion, RoundPlan};
use crate::plan::timeline::ArmTimeline;
use crate::plan::{ExecutionPlan, Resolution};
use crate::planner::ArmPlanner;
use crate::strategy::retime::{prefix, suffix, Warp};
use crate::strategy::simultaneous::run_rounds;
use crate::strategy::Strategy;
use crate::verify::{check_pair, PredictedCollision};
use tma_cell::trajectory::JointTrajectory;
use tma_cell::trajectory_pair::ArmMotion;
use tma_cell::trajectory_pair::PairReport;
use tma_cell::Cell;

/// Delay grids.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CoordinationOptions {
    /// Coarse delay step, s.
    pub coarse_s: f64,
    /// Fine delay step, s (the delay's resolution).
    pub fine_s: f64,
}

impl Default for CoordinationOptions {
    fn default() -> Self {
        Self {
            coarse_s: 0.5,
            fine_s: 0.05,
        }
    }
}

/// A delay that clears a round.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Delay {
    /// Which arm of the pair (0 or 1) is delayed.
    pub arm: usize,
    /// Pause point, s into its round trajectory.
    pub at_s: f64,
    /// Pause length, s.
    pub delay_s: f64,
    /// The round's duration with the delay, s.
    pub round_s: f64,
}

/// `m`'s round trajectory paused at `p` for `d`, and its carrying intervals.
/// A gripper event exactly at `p` happens before the pause (the arm holds
/// a piece it has just grasped while it waits, and has let go of one it has
/// just placed), as in the plan's timeline.
pub fn paused(m: &RoundMotion, p: f64, d: f64) -> (JointTrajectory, Vec<(f64, f64)>) {
    let t = &m.trajectory;
    let traj = prefix(t, p)
        .then(&JointTrajectory::hold(t.position(p), d))
        .then(&suffix(t, p));
    let shift = |x: f64| if x > p { x + d } else { x };
    let carry = m
        .carrying
        .iter()
        .map(|&(a, b)| (shift(a), shift(b)))
        .collect();
    (traj, carry)
}

/// Times at which the planned trajectory is at rest, below `before`.
fn rest_points(m: &RoundMotion, before: f64) -> Vec<f64> {
    m.trajectory
        .samples()
        .iter()
        .filter(|s| s.t < before && s.qd.iter().all(|v| v.abs() < 1e-9))
        .map(|s| s.t)
        .collect()
}

/// What the pair check says of one candidate delay.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Scan {
    /// The pair is clear.
    Clear,
    /// It collides; a longer delay may clear it.
    Blocked,
    /// It collides before the delayed arm moves again (while it stands at
    /// its pause point, or earlier): every longer delay collides there too.
    Hopeless,
}

impl Scan {
    /// The verdict of `report`, a check of a pair in which one arm stands
    /// still from `pause` for `delay` (times on the check's clock).
    pub fn of(report: &PairReport, pause: f64, delay: f64) -> Scan {
        match &report.collision {
            None => Scan::Clear,
            Some(c) if c.time < pause + delay - 1e-9 => Scan::Hopeless,
            Some(_) => Scan::Blocked,
        }
    }
}

/// The smallest delay up to `limit` that `scan` finds clear: the first clear
/// one on the coarse grid, refined on the fine grid below it (the first clear
/// fine delay), or `None` (also as soon as a delay is [`Scan::Hopeless`]).
pub fn smallest_clear(
    limit: f64,
    opts: &CoordinationOptions,
    mut scan: impl FnMut(f64) -> Scan,
) -> Option<f64> {
    let mut d = opts.coarse_s;
    while d <= limit + 1e-9 {
        match scan(d) {
            Scan::Clear => {
                let mut f = (d - opts.coarse_s).max(0.0) + opts.fine_s;
                while f < d - 1e-9 {
                    if scan(f) == Scan::Clear {
                        return Some(f);
                    }
                    f += opts.fine_s;
                }
                return Some(d);
            }
            Scan::Hopeless => return None,
            Scan::Blocked => d += opts.coarse_s,
        }
    }
    None
}

/// The best delay for a colliding round (first collision at `collision_s`).
pub fn find_delay(
    cell: &Cell,
    pair: &[RoundMotion; 2],
    collision_s: f64,
    opts: &CoordinationOptions,
) -> Option<Delay> {
    let piece = cell.carried_piece();
    let mut best: Option<Delay> = None;
    for k in 0..2 {
        let (m, o) = (&pair[k], &pair[1 - k]);
        let other = o.view(cell);
        let clear = |p: f64, d: f64| {
            let (t, c) = paused(m, p, d);
            let view = ArmMotion {
                arm: &cell.arms[m.arm],
                trajectory: &t,
                carrying: &c,
                piece,
            };
            Scan::of(&check_pair(cell, &other, &view), p, d)
        };
        // After the other arm has finished, a longer pause changes nothing.
        let max_delay = o.duration() + opts.coarse_s;
        for p in rest_points(m, collision_s) {
            let bound = best.map_or(f64::INFINITY, |b| b.round_s) - m.duration();
            let limit = max_delay.min(bound);
            let Some(found) = smallest_clear(limit, opts, |d| clear(p, d)) else {
                continue;
            };
            let round_s = o.duration().max(m.duration() + found);
            if best.is_none_or(|b| round_s < b.round_s - 1e-9) {
                best = Some(Delay {
                    arm: k,
                    at_s: p,
                    delay_s: found,
                    round_s,
                });
            }
        }
    }
    best
}

/// Appends the delayed arm's round to its timeline.
fn push_delayed(arm: &mut ArmTimeline, m: &RoundMotion, r: usize, d: &Delay) {
    let t = &m.trajectory;
    let head = prefix(t, d.at_s);
    let stop = Warp {
        t0: d.at_s,
        d: 0.0,
        g0: d.at_s,
        stopping: true,
    };
    arm.push_part(m, r, (-1.0, d.at_s), head, |x| stop.inverse(x));
    arm.push(
        Motion::Wait {
            reason: format!("coordination delay of {:.2} s", d.delay_s),
        },
        JointTrajectory::hold(t.position(d.at_s), d.delay_s),
        &[],
    );
    let tail = suffix(t, d.at_s);
    let start = Warp {
        t0: 0.0,
        d: 0.0,
        g0: d.at_s,
        stopping: false,
    };
    arm.push_part(m, r, (d.at_s, m.duration()), tail, |x| start.inverse(x));
}

/// The coordinated plan of `rounds`. A round no delay clears runs one arm
/// after the other, the waiting one parked if it blocks ([`crate::strategy::solo`]).
pub fn coordinated(
    cell: &Cell,
    planner: &dyn ArmPlanner,
    rounds: &RoundPlan,
    opts: &CoordinationOptions,
) -> Result<ExecutionPlan> {
    let mut resolve =
        |arms: &mut [ArmTimeline; 2], r: usize, pair: &[RoundMotion; 2], c: &PredictedCollision| {
            let d = find_delay(cell, pair, c.time_s, opts)?;
            let k = d.arm;
            if d.at_s <= 0.0 {
                let start = arms[k].end_s();
                arms[k].wait_until(start + d.delay_s, "coordination delay");
                arms[k].push_round(&pair[k]);
            } else {
                push_delayed(&mut arms[k], &pair[k], r, &d);
            }
            arms[1 - k].push_round(&pair[1 - k]);
            Some(Resolution::Delay {
                arm: arms[k].arm.clone(),
                at_s: d.at_s,
                delay_s: d.delay_s,
            })
        };
    run_rounds(cell, planner, rounds, Strategy::Coordinated, &mut resolve)
}
