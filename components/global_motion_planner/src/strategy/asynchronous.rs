//! Asynchronous strategy (ours, after APEX-MR's temporal plan graph): each
//! arm runs its whole sequence back to back, without round barriers, and the
//! conflicts between the arms are resolved by the smallest delays.
//!
//! The graph: each arm's planned segments (to-pick, to-place, home; each at
//! rest at both ends) are nodes in a chain, started as early as the chain
//! allows. A conflict — the first collision of the two timelines under the
//! cell's continuous pair check — between the segments the arms are in then
//! becomes a precedence: one of the arms holds at the end of one of its
//! segments until the other has got far enough (a delay `δ` of the next
//! segment and everything after it). Candidates: each arm as the one that
//! waits, paused before the segment it is in at the conflict or before an
//! earlier one not fixed by an earlier resolution (so the other arm can pass
//! where this one would stand), delays on the coordination grids (coarse,
//! then fine below the first clear one), accepted when the pair is clear
//! from the pause until both conflicting segments have ended (`δ` shifts
//! everything after); the one with the shortest makespan wins. A delay whose
//! check collides while the waiting arm still stands at its pause point ends
//! that pause point's scan: a longer wait collides there too. Conflicts are
//! taken in time order, and each resolution clears both arms' conflicting
//! segments, so the loop ends.
//!
//! Where no delay clears a conflict (an arm finished and standing at home in
//! the other's way, or at a pause point the other arm must cross), or the
//! timed plan would touch a piece the motion planner was told lies
//! elsewhere, the task runs in rounds instead
//! ([`crate::strategy::coordinated`]), marked [`Resolution::Rounds`].

use crate::error::Result;
use crate::plan::rounds::{PlannedSegment, RoundPlan};
use crate::plan::timeline::ArmTimeline;
use crate::plan::{ExecutionPlan, Resolution};
use crate::planner::ArmPlanner;
use crate::strategy::coordinated::{coordinated, smallest_clear, CoordinationOptions, Scan};
use crate::strategy::retime::window;
use crate::strategy::solo::return_home;
use crate::strategy::Strategy;
use crate::verify::{check_pair, deepest, PredictedCollision};
use tma_cell::trajectory::JointTrajectory;
use tma_cell::trajectory_pair::{ArmMotion, PairReport};
use tma_cell::{Cell, JointVector};

/// One arm's whole sequence: its planned segments and when each starts.
#[derive(Clone, Debug)]
pub struct ArmPath<'a> {
    /// The arm's index in the cell.
    pub arm: usize,
    /// Where it starts.
    pub start: JointVector,
    /// The segments of every round, in order.
    pub segments: Vec<&'a PlannedSegment>,
    /// The round of each segment.
    pub rounds: Vec<usize>,
    /// The start time of each, s; never before the previous one's end.
    pub starts: Vec<f64>,
}

/// Where an arm is at a time: moving in segment `i`, holding before it
/// (after the previous one), or done.
#[derive(Clone, Copy, Debug, PartialEq)]
enum At {
    Moving(usize),
    Holding(usize),
    Done,
}

impl<'a> ArmPath<'a> {
    /// Sequence arm `j` of `rounds`, its segments back to back from t = 0.
    pub fn new(rounds: &'a RoundPlan, j: usize, start: JointVector) -> Self {
        let mut path = ArmPath {
            arm: rounds.arms[j],
            start,
            segments: Vec::new(),
            rounds: Vec::new(),
            starts: Vec::new(),
        };
        let mut t = 0.0;
        for (r, pair) in rounds.rounds.iter().enumerate() {
            for s in &pair[j].segments {
                path.segments.push(s);
                path.rounds.push(r);
                path.starts.push(t);
                t += s.trajectory.duration();
            }
        }
        path
    }

    fn end_of(&self, i: usize) -> f64 {
        self.starts[i] + self.segments[i].trajectory.duration()
    }

    /// When the arm has finished, s.
    pub fn end_s(&self) -> f64 {
        self.segments
            .len()
            .checked_sub(1)
            .map_or(0.0, |i| self.end_of(i))
    }

    fn at(&self, t: f64) -> At {
        for i in 0..self.segments.len() {
            if t < self.starts[i] {
                return At::Holding(i);
            }
            if t < self.end_of(i) {
                return At::Moving(i);
            }
        }
        At::Done
    }

    /// Until when what the arm does at `t` lasts (a segment's end, a hold's
    /// end; infinite once done).
    fn busy_until(&self, t: f64) -> f64 {
        match self.at(t) {
            At::Moving(i) => self.end_of(i),
            At::Holding(i) => self.starts[i],
            At::Done => f64::INFINITY,
        }
    }

    /// The path with segment `i` and every later one `d` later.
    fn delayed(&self, i: usize, d: f64) -> Self {
        let mut p = self.clone();
        for s in &mut p.starts[i..] {
            *s += d;
        }
        p
    }

    /// The whole path as one trajectory from t = 0 (holds between
    /// segments), and when it carries a piece.
    pub fn motion(&self) -> (JointTrajectory, Vec<(f64, f64)>) {
        let mut t = JointTrajectory::hold(self.start, 0.0);
        let mut carrying = Vec::new();
        for (s, &start) in self.segments.iter().zip(&self.starts) {
            if start > t.end_time() + 1e-12 {
                t = t.then(&JointTrajectory::hold(t.end(), start - t.end_time()));
            }
            let t0 = t.end_time();
            t = t.then(&s.trajectory);
            if matches!(s.motion, crate::plan::motion::Motion::ToPlace { .. }) {
                carrying.push((t0, t.end_time()));
            }
        }
        (t, carrying)
    }

    /// The timeline: each segment at its start, holds before it.
    fn timeline(&self, cell: &Cell, rounds: &RoundPlan) -> ArmTimeline {
        let mut a = ArmTimeline::new(&cell.arms[self.arm], &rounds.table);
        for (s, &start) in self.segments.iter().zip(&self.starts) {
            a.wait_until(start, "asynchronous: the other arm first");
            a.push_planned(s);
        }
        a
    }
}

/// A path's whole motion from t = 0: its trajectory and carrying intervals
/// (built once per path, cut per check).
struct Whole {
    arm: usize,
    trajectory: JointTrajectory,
    carrying: Vec<(f64, f64)>,
}

impl Whole {
    fn new(path: &ArmPath) -> Self {
        let (trajectory, carrying) = path.motion();
        Whole {
            arm: path.arm,
            trajectory,
            carrying,
        }
    }

    /// The motion restricted to `[a, b]`, from t = 0; past its end an arm
    /// stands where it stopped.
    fn cut(&self, a: f64, b: f64) -> Cut {
        let t = &self.trajectory;
        let trajectory = if b > t.end_time() {
            let held = t.then(&JointTrajectory::hold(t.end(), b - t.end_time()));
            window(&held, a, b).shifted(-a)
        } else {
            window(t, a, b).shifted(-a)
        };
        Cut {
            arm: self.arm,
            trajectory,
            carrying: self
                .carrying
                .iter()
                .filter(|(x, y)| *y >= a && *x <= b)
                .map(|(x, y)| (x - a, y - a))
                .collect(),
        }
    }
}

/// A path's motion restricted to an interval, from t = 0.
struct Cut {
    arm: usize,
    trajectory: JointTrajectory,
    carrying: Vec<(f64, f64)>,
}

impl Cut {
    fn view<'a>(&'a self, cell: &'a Cell) -> ArmMotion<'a> {
        ArmMotion {
            arm: &cell.arms[self.arm],
            trajectory: &self.trajectory,
            carrying: &self.carrying,
            piece: cell.carried_piece(),
        }
    }
}

/// The pair check of `motions` (in pair order) on `[a, b]`, from t = 0 at `a`.
fn check_on(cell: &Cell, motions: [&Whole; 2], a: f64, b: f64) -> PairReport {
    let (x, y) = (motions[0].cut(a, b), motions[1].cut(a, b));
    check_pair(cell, &x.view(cell), &y.view(cell))
}

/// A delay that clears a conflict: arm `k`'s segment `segment` and every later one `delay_s` later.
#[derive(Clone, Copy, Debug, PartialEq)]
struct Choice {
    k: usize,
    segment: usize,
    delay_s: f64,
    makespan_s: f64,
}

/// The best delay for the conflict at `t` (see the module doc), if any; no
/// pause starts before `from` (what earlier resolutions fixed).
fn resolve(
    cell: &Cell,
    paths: &[ArmPath; 2],
    from: f64,
    t: f64,
    opts: &CoordinationOptions,
) -> Option<Choice> {
    let wholes = [Whole::new(&paths[0]), Whole::new(&paths[1])];
    let mut best: Option<Choice> = None;
    for k in 0..2 {
        // The arm's segment at `t` (moving in it or holding before it); a
        // pause must come before `t` to change where the arm is then.
        let i = match paths[k].at(t) {
            At::Moving(i) | At::Holding(i) => i,
            At::Done => continue,
        };
        let o = 1 - k;
        let other_until = paths[o].busy_until(t);
        // Pause points: the start of segment i and of the earlier ones not
        // fixed yet, latest first (an earlier pause lets the other arm pass
        // where this one would stand).
        let pauses = (0..=i)
            .rev()
            .filter(|&j| paths[k].starts[j] <= t)
            .take_while(|&j| paths[k].starts[j] >= from - 1e-9);
        for j in pauses {
            let pause = paths[k].starts[j];
            let scan = |d: f64| {
                let p = paths[k].delayed(j, d);
                // The other arm done: clear for the rest of this arm's path.
                let until = if other_until.is_finite() {
                    p.end_of(i).max(other_until)
                } else {
                    p.end_s()
                };
                let delayed = Whole::new(&p);
                let report = check_on(cell, ordered(k, &delayed, &wholes[o]), pause, until);
                Scan::of(&report, 0.0, d)
            };
            // After the other arm has finished, a longer wait changes nothing.
            let mut limit = paths[o].end_s() - pause + opts.coarse_s;
            if let Some(b) = best {
                limit = limit.min(b.makespan_s - paths[k].end_s() - 1e-9);
            }
            let Some(found) = smallest_clear(limit, opts, scan) else {
                continue;
            };
            let makespan_s = (paths[k].end_s() + found).max(paths[o].end_s());
            if best.is_none_or(|b| makespan_s < b.makespan_s - 1e-9) {
                best = Some(Choice {
                    k,
                    segment: j,
                    delay_s: found,
                    makespan_s,
                });
            }
        }
    }
    best
}

/// `p` as arm `k` and `other` as the other, in pair order.
fn ordered<'p>(k: usize, p: &'p Whole, other: &'p Whole) -> [&'p Whole; 2] {
    if k == 0 {
        [p, other]
    } else {
        [other, p]
    }
}

/// The first collision of `paths` at or after `from`: time and what touched.
fn first_collision(cell: &Cell, paths: &[ArmPath; 2], from: f64) -> Option<PredictedCollision> {
    let end = paths[0].end_s().max(paths[1].end_s());
    let (x, y) = (
        Whole::new(&paths[0]).cut(from, end),
        Whole::new(&paths[1]).cut(from, end),
    );
    let (a, b) = (x.view(cell), y.view(cell));
    let first = check_pair(cell, &a, &b).collision?;
    let deep = deepest(cell, &a, &b, &first);
    let t = from + first.time;
    let round = match paths[0].at(t) {
        At::Moving(i) | At::Holding(i) => paths[0].rounds[i],
        At::Done => paths[0].rounds.last().copied().unwrap_or(0),
    };
    Some(PredictedCollision {
        round,
        arms: (
            cell.arms[paths[0].arm].name.clone(),
            cell.arms[paths[1].arm].name.clone(),
        ),
        time_s: t,
        min_distance_m: deep.distance,
        links: (deep.link_a, deep.link_b),
    })
}

/// The delays of the asynchronous plan of `rounds`: the two paths, every
/// conflict and how it was resolved; `None` when one could not be.
pub fn schedule<'a>(
    cell: &Cell,
    rounds: &'a RoundPlan,
    opts: &CoordinationOptions,
) -> Option<([ArmPath<'a>; 2], Vec<(PredictedCollision, Resolution)>)> {
    let home = |j: usize| cell.arms[rounds.arms[j]].home;
    let mut paths = [
        ArmPath::new(rounds, 0, home(0)),
        ArmPath::new(rounds, 1, home(1)),
    ];
    let mut conflicts = Vec::new();
    let mut from = 0.0;
    let bound = 2 * (paths[0].segments.len() + paths[1].segments.len()) + 1;
    for _ in 0..bound {
        let Some(c) = first_collision(cell, &paths, from) else {
            return Some((paths, conflicts));
        };
        let choice = resolve(cell, &paths, from, c.time_s, opts)?;
        let k = choice.k;
        let pause_s = paths[k].starts[choice.segment];
        paths[k] = paths[k].delayed(choice.segment, choice.delay_s);
        from = pause_s;
        conflicts.push((
            c,
            Resolution::Delay {
                arm: cell.arms[paths[k].arm].name.clone(),
                at_s: pause_s,
                delay_s: choice.delay_s,
            },
        ));
    }
    None
}

/// The asynchronous limit of `rounds`: the longer arm's own total (each arm
/// its segments back to back, never waiting), s.
pub fn interference_free_s(rounds: &RoundPlan) -> f64 {
    (0..2)
        .map(|j| {
            rounds
                .rounds
                .iter()
                .flat_map(|pair| &pair[j].segments)
                .map(|s| s.trajectory.duration())
                .sum::<f64>()
        })
        .fold(0.0, f64::max)
}

/// The asynchronous plan of `rounds` (see the module doc).
pub fn asynchronous(
    cell: &Cell,
    planner: &dyn ArmPlanner,
    rounds: &RoundPlan,
    opts: &CoordinationOptions,
) -> Result<ExecutionPlan> {
    let in_rounds = |why: String| -> Result<ExecutionPlan> {
        let mut plan = coordinated(cell, planner, rounds, opts)?;
        plan.strategy = Strategy::Async;
        plan.predicted.push(None);
        plan.resolutions.push(Some(Resolution::Rounds { why }));
        Ok(plan)
    };
    let Some((paths, conflicts)) = schedule(cell, rounds, opts) else {
        return in_rounds("no delay clears a conflict".into());
    };
    let mut arms = [
        paths[0].timeline(cell, rounds),
        paths[1].timeline(cell, rounds),
    ];
    return_home(cell, planner, &mut arms)?;
    let end = arms[0].end_s().max(arms[1].end_s());
    for a in &mut arms {
        a.wait_until(end, "done");
    }
    let (predicted, resolutions) = conflicts
        .into_iter()
        .map(|(c, r)| (Some(c), Some(r)))
        .unzip();
    match ExecutionPlan::verified(cell, Strategy::Async, arms, predicted, resolutions) {
        Ok(plan) => Ok(plan),
        Err(e @ crate::error::GmpError::PlanHitsPiece { .. }) => in_rounds(e.to_string()),
        Err(e) => Err(e),
    }
}
