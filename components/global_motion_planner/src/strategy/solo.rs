//! One arm moving alone while the other keeps out of its way — the sequential
//! strategy, and the fallback of the simultaneous ones when a round cannot be
//! shared.
//!
//! The waiting arm stays where it is if the mover's motion is clear of it
//! there. If not (in the committed cell an arm at home reaches 0.3 m into the
//! shared pick area, and blocks most motions of the other arm near it), it
//! first moves to a **park pose** ([`park_poses`]: home with the shoulder
//! (joint 2) tilted back by [`PARK_TILT_RAD`] and the elbow (joint 4) folded
//! by [`PARK_FOLD_RAD`], which takes the gripper about 0.2 m back from the
//! shared area; else the arm nearly upright, leaning back — slower to reach,
//! farther away), and stays there: its next motion is planned again from the
//! park pose ([`crate::plan::rounds::RoundMotion::from_here`]), so there is no
//! way back to check. Home is tried first (an arm at home is usually out of
//! the way).

use crate::error::{GmpError, Result};
use crate::plan::motion::Motion;
use crate::plan::rounds::{PlannedSegment, RoundMotion};
use crate::plan::timeline::ArmTimeline;
use crate::planner::{ArmPlanner, Goal};
use crate::verify::check_pair;
use tma_cell::trajectory::JointTrajectory;
use tma_cell::trajectory_pair::ArmMotion;
use tma_cell::{Arm, Cell, JointVector};

/// Shoulder tilt of the park pose from home, rad (towards the arm's own base side).
pub const PARK_TILT_RAD: f64 = 0.8;

/// Elbow fold of the park pose from home, rad.
pub const PARK_FOLD_RAD: f64 = 0.33;

/// The park poses of `arm`, nearest first (see the module docs); those that
/// break a joint limit or touch the environment are left out.
pub fn park_poses(cell: &Cell, arm: &Arm) -> Vec<JointVector> {
    let mut tucked = arm.home;
    tucked[1] -= PARK_TILT_RAD;
    tucked[3] += PARK_FOLD_RAD.copysign(if tucked[3] == 0.0 { -1.0 } else { tucked[3] });
    let mut upright = arm.home;
    upright[1] -= 0.4;
    upright[3] = -0.3;
    upright[5] = 0.0;
    [tucked, upright]
        .into_iter()
        .filter(|q| arm.model.within_limits(q) && cell.check_static(arm, q, None).is_ok())
        .collect()
}

/// The first park pose of `arm` (home if none is valid).
pub fn park_pose(cell: &Cell, arm: &Arm) -> JointVector {
    park_poses(cell, arm).first().copied().unwrap_or(arm.home)
}

const ALWAYS: [(f64, f64); 1] = [(0.0, f64::INFINITY)];

/// Whether `m` (from now) is clear of arm `holder` standing at `at`
/// (holding a piece if `carrying`).
fn clear_of(cell: &Cell, m: &RoundMotion, holder: usize, at: JointVector, carrying: bool) -> bool {
    let hold = JointTrajectory::hold(at, 0.0);
    let carry: &[(f64, f64)] = if carrying { &ALWAYS } else { &[] };
    let h = ArmMotion {
        arm: &cell.arms[holder],
        trajectory: &hold,
        carrying: carry,
        piece: cell.carried_piece(),
    };
    check_pair(cell, &m.view(cell), &h).is_clear()
}

/// Whether arm `mover` moving along `t` (holding a piece if `carrying`) is
/// clear of arm `other` standing at `at` (holding one if `other_carrying`).
fn move_clear(
    cell: &Cell,
    mover: usize,
    t: JointTrajectory,
    carrying: bool,
    other: usize,
    at: JointVector,
    other_carrying: bool,
) -> bool {
    let m = RoundMotion {
        arm: mover,
        piece: None,
        segments: Vec::new(),
        trajectory: t,
        carrying: if carrying {
            ALWAYS.to_vec()
        } else {
            Vec::new()
        },
    };
    clear_of(cell, &m, other, at, other_carrying)
}

/// Runs a round one arm after the other with [`run_alone`], `first` first,
/// else the other way round (each arm's part planned again from wherever it
/// is when it starts); returns which arm went first and which parked.
pub fn round_alone(
    cell: &Cell,
    planner: &dyn ArmPlanner,
    arms: &mut [ArmTimeline; 2],
    pair: &[RoundMotion; 2],
    first: usize,
) -> Result<(usize, Vec<String>)> {
    let mut failure = None;
    for f in [first, 1 - first] {
        let mut trial = arms.clone();
        let mut parked = Vec::new();
        let run = [f, 1 - f].into_iter().try_for_each(|j| {
            let m = pair[j].from_here(cell, planner, trial[j].position())?;
            if run_alone(
                cell,
                planner,
                &mut trial,
                j,
                &m,
                [false; 2],
                "the other arm finishes its round alone",
            )? {
                parked.push(trial[1 - j].arm.clone());
            }
            Ok::<(), GmpError>(())
        });
        match run {
            Ok(()) => {
                *arms = trial;
                return Ok((f, parked));
            }
            Err(e) => {
                failure.get_or_insert(e);
            }
        }
    }
    Err(failure.unwrap_or(GmpError::ArmCount { found: 2 }))
}

/// Appends `m` to `arms[mover]` while `arms[1 − mover]` waits, first moving
/// it to a park pose when it stands in the way (it stays there). Both
/// timelines start at the later of their ends. Returns whether it parked.
/// `carrying[k]`: whether arm `k` of the pair holds a piece meanwhile (the
/// holder throughout, the mover at the start of `m`, where it waits for the
/// holder to park).
pub fn run_alone(
    cell: &Cell,
    planner: &dyn ArmPlanner,
    arms: &mut [ArmTimeline; 2],
    mover: usize,
    m: &RoundMotion,
    carrying: [bool; 2],
    why: &str,
) -> Result<bool> {
    let holder = 1 - mover;
    let start = arms[0].end_s().max(arms[1].end_s());
    for a in arms.iter_mut() {
        a.wait_until(start, why);
    }
    let (h_idx, at) = (arms[holder].index, arms[holder].position());
    let held = carrying[holder];
    if clear_of(cell, m, h_idx, at, held) {
        arms[mover].push_round(m);
        let end = arms[mover].end_s();
        arms[holder].wait_until(end, why);
        return Ok(false);
    }
    let h_arm = &cell.arms[h_idx];
    let m_idx = arms[mover].index;
    let c_start = carrying[mover] && m.is_carrying(0.0);
    let mut chosen = None;
    for park in std::iter::once(h_arm.home).chain(park_poses(cell, h_arm)) {
        if !clear_of(cell, m, h_idx, park, held) {
            continue;
        }
        let there = planner.plan(
            h_arm,
            &at,
            &Goal::Joints(park),
            &arms[holder].scene(&arms[mover]),
        )?;
        if move_clear(
            cell,
            h_idx,
            there.clone(),
            held,
            m_idx,
            m.trajectory.start(),
            c_start,
        ) {
            chosen = Some(there);
            break;
        }
    }
    let Some(there) = chosen else {
        return Err(GmpError::Blocked {
            mover: arms[mover].arm.clone(),
            holder: h_arm.name.clone(),
        });
    };
    arms[holder].push(
        Motion::Aside {
            note: "parks out of the other arm's way".into(),
        },
        there,
        &[],
    );
    let parked = arms[holder].end_s();
    arms[mover].wait_until(parked, "the other arm parks");
    arms[mover].push_round(m);
    let done = arms[mover].end_s();
    arms[holder].wait_until(done, why);
    Ok(true)
}

/// Sends every arm that is not at home (one a fallback parked) home, one
/// after the other, the other arm waiting (parked if in the way).
pub fn return_home(
    cell: &Cell,
    planner: &dyn ArmPlanner,
    arms: &mut [ArmTimeline; 2],
) -> Result<()> {
    for k in 0..2 {
        let arm = &cell.arms[arms[k].index];
        let here = arms[k].position();
        if here
            .iter()
            .zip(&arm.home)
            .map(|(a, b)| (a - b).abs())
            .fold(0.0, f64::max)
            > 1e-9
        {
            let scene = arms[k].scene(&arms[1 - k]);
            let t = planner.plan(arm, &here, &Goal::Home, &scene)?;
            let seg = PlannedSegment {
                motion: Motion::ToHome,
                trajectory: t,
                scene,
            };
            let home = RoundMotion::from_segments(arm.index, None, here, vec![seg]);
            run_alone(
                cell,
                planner,
                arms,
                k,
                &home,
                [false; 2],
                "the other arm goes home",
            )?;
        }
    }
    Ok(())
}
