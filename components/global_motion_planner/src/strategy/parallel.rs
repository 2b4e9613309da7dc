//! Simultaneous parallel strategy (paper §3.4.3): rounds together; when the
//! arms would collide, the **master** (the arm nearer its target) goes
//! straight there while the **slave** moves beside it — end effectors aligned
//! on one axis at the safety distance — and waits; when the master has
//! finished that pick (or place), the roles swap.
//!
//! Within a round, decisions are taken with both arms at rest:
//! 1. Check both arms' remaining round motions together; if clear, run them.
//! 2. Else, at the first collision `t_c`: the master is the arm with less time
//!    left in the segment it is in at `t_c` (after a hand-over, the previous
//!    slave). It runs its segments up to the end of that one.
//! 3. The slave's aside pose: the master's target TCP position moved along
//!    the axis through the two bases towards the slave by `d`, raised by the
//!    approach height, gripper down. `d` grows from
//!    [`ParallelOptions::min_distance_m`] in steps; the first `d` whose pose
//!    the slave reaches (IK) and whose motion there is clear of the master's
//!    is the safety distance. If none is, the slave waits where it is, and
//!    if that collides too it retreats to its park pose — the plan says which.
//! 4. The slave's remaining goals are re-planned from where it waited; repeat.
//!
//! When the slave can neither move aside nor wait nor park while the master
//! moves, the master's part runs alone with the slave parked first
//! ([`crate::strategy::solo`]).
//!
//! Every step makes the master finish at least one segment, so a round ends
//! after at most as many steps as it has segments (times two, with hand-overs).

use crate::error::{GmpError, Result};
use crate::plan::motion::Motion;
use crate::plan::rounds::{PlannedSegment, RoundMotion, RoundPlan};
use crate::plan::timeline::ArmTimeline;
use crate::plan::{ExecutionPlan, Resolution};
use crate::planner::{ArmPlanner, Goal};
use crate::strategy::solo::run_alone;
use crate::strategy::Strategy;
use crate::verify::{check_pair, check_round};
use tma_cell::table_pieces::Scene;
use tma_cell::trajectory::JointTrajectory;
use tma_cell::trajectory_pair::ArmMotion;
use tma_cell::{top_down, Cell, JointVector};

/// Where the slave waits.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ParallelOptions {
    /// Smallest end-effector distance tried, m.
    pub min_distance_m: f64,
    /// Largest, m.
    pub max_distance_m: f64,
    /// Step, m.
    pub step_m: f64,
}

impl Default for ParallelOptions {
    fn default() -> Self {
        Self {
            min_distance_m: 0.2,
            max_distance_m: 0.7,
            step_m: 0.05,
        }
    }
}

const ALWAYS: [(f64, f64); 1] = [(0.0, f64::INFINITY)];

/// An arm's remaining work in the round: its goals and their plans from where it is.
#[derive(Default)]
struct Remaining<'p> {
    goals: Vec<Goal<'p>>,
    segments: Vec<PlannedSegment>,
}

impl Remaining<'_> {
    fn motion(&self, arm: usize, at: JointVector) -> RoundMotion {
        RoundMotion::from_segments(arm, None, at, self.segments.clone())
    }

    /// Whether the arm holds a piece now (its next motion is a place).
    fn carrying(&self) -> bool {
        matches!(
            self.segments.first().map(|s| &s.motion),
            Some(Motion::ToPlace { .. })
        )
    }
}

fn motion_of(goal: &Goal) -> Motion {
    match goal {
        Goal::Pick(p) => Motion::ToPick { piece: p.id },
        Goal::Place(p) => Motion::ToPlace { piece: p.id },
        Goal::Home => Motion::ToHome,
        Goal::Joints(_) => Motion::Aside {
            note: "joint target".into(),
        },
    }
}

/// Re-plans the remaining goals one after the other from `from`, each in
/// the scene it was planned in before.
fn replan<'p>(
    cell: &Cell,
    planner: &dyn ArmPlanner,
    arm: usize,
    from: JointVector,
    rem: Remaining<'p>,
) -> Result<Remaining<'p>> {
    let a = &cell.arms[arm];
    let mut q = from;
    let mut segments = Vec::with_capacity(rem.goals.len());
    for (g, before) in rem.goals.iter().zip(&rem.segments) {
        let t = planner.plan(a, &q, g, &before.scene)?;
        q = t.end();
        segments.push(PlannedSegment {
            motion: motion_of(g),
            trajectory: t,
            scene: before.scene.clone(),
        });
    }
    Ok(Remaining {
        goals: rem.goals,
        segments,
    })
}

/// The slave's move while the master runs `master` (from now), with a note;
/// the slave is (its cell index, where it is, its scene).
fn slave_move(
    cell: &Cell,
    planner: &dyn ArmPlanner,
    master: &RoundMotion,
    (slave, at, scene): (usize, JointVector, &Scene),
    carrying: bool,
    opts: &ParallelOptions,
) -> Option<(Option<JointTrajectory>, String)> {
    let (ma, sa) = (&cell.arms[master.arm], &cell.arms[slave]);
    let piece = cell.carried_piece();
    let carry: &[(f64, f64)] = if carrying { &ALWAYS } else { &[] };
    let clear = |t: &JointTrajectory| {
        let s = ArmMotion {
            arm: sa,
            trajectory: t,
            carrying: carry,
            piece,
        };
        check_pair(cell, &master.view(cell), &s).is_clear()
    };
    let target = ma.fk_tcp(&master.trajectory.end()).p;
    let mut axis = sa.base.p - ma.base.p;
    axis.z = 0.0;
    let axis = if axis.norm() > 1e-9 {
        axis.normalize()
    } else {
        nalgebra::Vector3::x()
    };
    let x = sa.fk_tcp(&at).x_axis();
    let yaw = x.y.atan2(x.x);
    let z = target.z + cell.config.approach_height;
    let steps = ((opts.max_distance_m - opts.min_distance_m) / opts.step_m.max(1e-3))
        .floor()
        .max(0.0) as usize;
    for i in 0..=steps {
        let d = opts.min_distance_m + i as f64 * opts.step_m;
        let p = target + axis * d;
        let Ok(sol) = cell.reach(sa, &top_down(p.x, p.y, z, yaw), &at) else {
            continue;
        };
        let Ok(t) = planner.plan(sa, &at, &Goal::Joints(sol.q), scene) else {
            continue;
        };
        if clear(&t) {
            return Some((
                Some(t),
                format!("beside `{}` at {d:.2} m along the base axis", ma.name),
            ));
        }
    }
    if clear(&JointTrajectory::hold(at, 0.0)) {
        return Some((
            None,
            "waits in place (no reachable, clear aside pose)".into(),
        ));
    }
    let park = planner
        .plan(
            sa,
            &at,
            &Goal::Joints(crate::strategy::solo::park_pose(cell, sa)),
            scene,
        )
        .ok()?;
    clear(&park).then(|| {
        (
            Some(park),
            "retreats to its park pose (no reachable, clear aside pose)".into(),
        )
    })
}

/// Index of the segment of `m` running at time `t`, and the time left in it.
fn segment_at(m: &RoundMotion, t: f64) -> (usize, f64) {
    let times = m.segment_times();
    let i = times
        .iter()
        .position(|&(_, b)| t <= b)
        .unwrap_or(times.len().saturating_sub(1));
    (i, times.get(i).map_or(0.0, |&(_, b)| b - t))
}

/// Largest joint difference, rad.
fn joint_gap(a: &JointVector, b: &JointVector) -> f64 {
    a.iter()
        .zip(b)
        .map(|(x, y)| (x - y).abs())
        .fold(0.0, f64::max)
}

/// Steps one round may take before the strategy gives up.
const MAX_STEPS: usize = 16;

/// The parallel plan of `rounds`.
pub fn parallel(
    cell: &Cell,
    planner: &dyn ArmPlanner,
    rounds: &RoundPlan,
    opts: &ParallelOptions,
) -> Result<ExecutionPlan> {
    let mut arms = ArmTimeline::pair(cell, rounds);
    let mut predicted = Vec::new();
    let mut resolutions = Vec::new();
    for (r, pair) in rounds.rounds.iter().enumerate() {
        let (_, hit) = check_round(cell, r, pair);
        let mut rem: Vec<Remaining> = (0..2)
            .map(|k| Remaining {
                goals: pair[k].goals(),
                segments: pair[k].segments.clone(),
            })
            .collect();
        // An arm that ended the last round beside the other starts from there.
        for k in 0..2 {
            let here = arms[k].position();
            if joint_gap(&here, &pair[k].trajectory.start()) > 1e-9 {
                let taken = std::mem::take(&mut rem[k]);
                rem[k] = replan(cell, planner, pair[k].arm, here, taken)?;
            }
        }
        let mut steps = Vec::new();
        let mut last_master: Option<usize> = None;
        for step in 0.. {
            let now = arms[0].end_s().max(arms[1].end_s());
            for a in &mut arms {
                a.wait_until(now, "round step start");
            }
            let q = [arms[0].position(), arms[1].position()];
            let m = [
                rem[0].motion(pair[0].arm, q[0]),
                rem[1].motion(pair[1].arm, q[1]),
            ];
            let report = check_pair(cell, &m[0].view(cell), &m[1].view(cell));
            let Some(c) = report.collision else {
                for k in 0..2 {
                    arms[k].push_round(&m[k]);
                }
                break;
            };
            if step >= MAX_STEPS {
                return Err(GmpError::Unresolved {
                    strategy: "parallel",
                    round: r,
                    time_s: c.time,
                    reason: format!("no progress after {MAX_STEPS} master/slave steps"),
                });
            }
            let preferred = match last_master {
                Some(k) if !rem[1 - k].segments.is_empty() => 1 - k,
                _ => {
                    let (a, b) = (segment_at(&m[0], c.time), segment_at(&m[1], c.time));
                    usize::from(
                        rem[0].segments.is_empty() || (!rem[1].segments.is_empty() && b.1 < a.1),
                    )
                }
            };
            let order: Vec<usize> = [preferred, 1 - preferred]
                .into_iter()
                .filter(|&k| !rem[k].segments.is_empty())
                .collect();
            // The master's part: its segments up to the end of the one it is in at t_c.
            let take = |k: usize| (segment_at(&m[k], c.time).0 + 1).min(rem[k].segments.len());
            let head = |k: usize| {
                RoundMotion::from_segments(
                    pair[k].arm,
                    None,
                    q[k],
                    rem[k].segments[..take(k)].to_vec(),
                )
            };
            // 1. The slave beside the master (or waiting, or parking) while the master moves.
            let mut chosen = None;
            for &master in &order {
                let slave = 1 - master;
                let mm = head(master);
                if let Some(mv) = slave_move(
                    cell,
                    planner,
                    &mm,
                    (pair[slave].arm, q[slave], &arms[slave].scene(&arms[master])),
                    rem[slave].carrying(),
                    opts,
                ) {
                    chosen = Some((master, mm, mv));
                    break;
                }
            }
            if let Some((master, mm, (mv, note))) = chosen {
                let slave = 1 - master;
                let n = take(master);
                rem[master].segments.drain(..n);
                let g = n.min(rem[master].goals.len());
                rem[master].goals.drain(..g);
                steps.push(format!("master `{}`, slave {note}", arms[master].arm));
                arms[master].push_round(&mm);
                if let Some(t) = mv {
                    let at = t.end();
                    arms[slave].push(Motion::Aside { note }, t, &[]);
                    let taken = std::mem::take(&mut rem[slave]);
                    rem[slave] = replan(cell, planner, pair[slave].arm, at, taken)?;
                }
                let end = arms[master].end_s();
                arms[slave].wait_until(end, "slave waits for the master");
                last_master = Some(master);
                continue;
            }
            // 2. Nowhere to wait while the master moves: the master's part alone,
            // the slave parked first if it is in the way.
            let mut failure = None;
            for &master in &order {
                let slave = 1 - master;
                let mm = head(master);
                let mut held = [false; 2];
                held[slave] = rem[slave].carrying();
                held[master] = mm.is_carrying(0.0);
                let mut trial = arms.clone();
                match run_alone(
                    cell,
                    planner,
                    &mut trial,
                    master,
                    &mm,
                    held,
                    "the master moves alone",
                ) {
                    Ok(parked) => {
                        arms = trial;
                        let n = take(master);
                        if parked {
                            let taken = std::mem::take(&mut rem[slave]);
                            rem[slave] = replan(
                                cell,
                                planner,
                                pair[slave].arm,
                                arms[slave].position(),
                                taken,
                            )?;
                        }
                        rem[master].segments.drain(..n);
                        let g = n.min(rem[master].goals.len());
                        rem[master].goals.drain(..g);
                        let how = if parked {
                            "parks while the master moves alone"
                        } else {
                            "waits while the master moves alone"
                        };
                        steps.push(format!("master `{}`, slave {how}", arms[master].arm));
                        last_master = Some(master);
                        failure = None;
                        break;
                    }
                    Err(e) => {
                        failure.get_or_insert(e);
                    }
                }
            }
            if let Some(e) = failure {
                return Err(e);
            }
        }
        resolutions.push(hit.as_ref().map(|_| Resolution::MasterSlave { steps }));
        predicted.push(hit);
    }
    // An arm left beside the other after its last motion goes home alone.
    crate::strategy::solo::return_home(cell, planner, &mut arms)?;
    let end = arms[0].end_s().max(arms[1].end_s());
    for a in &mut arms {
        a.wait_until(end, "done");
    }
    ExecutionPlan::verified(cell, Strategy::Parallel, arms, predicted, resolutions)
}
