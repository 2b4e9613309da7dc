//! The conflict keys are valid: a conflict found on one sequence recurs,
//! with the same two round trajectories, in other sequences that make the
//! same round motions in the same round and satisfy its context — the
//! earlier and later rounds' pieces permuted between arms and positions,
//! pieces the context does not name moved from before the round to after it
//! and back. Planned with [`Detouring`], a planner that keeps the scene
//! contract and changes a motion that would touch a piece (slowed down by a
//! factor drawn from the exact scene), so both kinds of context occur: the
//! pieces near a motion, and every piece where one forced a detour.

mod common;

use common::{cell, position, tasks, Detouring, DETOUR_MARGIN_M};
use rand::seq::SliceRandom;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use std::sync::atomic::Ordering;
use tma_cell::Cell;
use tma_global_motion_planner::verify::check_round;
use tma_global_motion_planner::verify::conflicts::CONTEXT_SLACK_M;
use tma_global_motion_planner::*;

/// A sequence with the same round motions in round `r` as `seq` and the
/// context of `c` kept: every other piece to a random slot of an earlier
/// round (but the one each arm comes from) or of a later one, of the same
/// arm unless `across`, a piece the context names to one on its side of the
/// round. Also whether some piece changed sides.
fn alternative(
    seq: &TaskSequence,
    c: &Conflict,
    across: bool,
    rng: &mut ChaCha8Rng,
) -> (TaskSequence, bool) {
    let r = c.collision.round;
    let state = |id: PieceId| c.context.iter().find(|s| s.piece == id).map(|s| s.placed);
    let groups: Vec<Vec<usize>> = if across {
        vec![(0..seq.per_arm.len()).collect()]
    } else {
        (0..seq.per_arm.len()).map(|k| vec![k]).collect()
    };
    let mut out = seq.clone();
    let mut moved = false;
    for arms in groups {
        let (mut before, mut after) = (Vec::new(), Vec::new());
        for &k in &arms {
            for i in 0..seq.per_arm[k].len() {
                if i + 1 < r {
                    before.push((k, i));
                } else if i > r {
                    after.push((k, i));
                }
            }
        }
        let (mut early, mut late, mut free) = (Vec::new(), Vec::new(), Vec::new());
        for &(k, i) in before.iter().chain(&after) {
            let p = seq.per_arm[k][i];
            match state(p.id) {
                Some(true) => early.push(p),
                Some(false) => late.push(p),
                None => free.push(p),
            }
        }
        free.shuffle(rng);
        let room = before.len() - early.len();
        late.extend(free.split_off(room));
        early.extend(free);
        early.shuffle(rng);
        late.shuffle(rng);
        let was = |p: &PieceTask| position(seq, p.id).map_or(r, |(_, j)| j);
        moved |= early.iter().any(|p| was(p) > r) || late.iter().any(|p| was(p) < r);
        for (&(k, i), p) in before.iter().zip(&early).chain(after.iter().zip(&late)) {
            out.per_arm[k][i] = *p;
        }
    }
    (out, moved)
}

/// `seq` with `piece` swapped with a piece on the other side of round `r`
/// (not the one an arm comes from), if there is one.
fn violating(seq: &TaskSequence, r: usize, piece: PieceId) -> Option<TaskSequence> {
    let (k, i) = position(seq, piece)?;
    let (l, j) = seq.per_arm.iter().enumerate().find_map(|(l, own)| {
        (0..own.len())
            .find(|&j| if i < r { j > r } else { j + 1 < r })
            .map(|j| (l, j))
    })?;
    let mut out = seq.clone();
    out.per_arm[k][i] = seq.per_arm[l][j];
    out.per_arm[l][j] = seq.per_arm[k][i];
    Some(out)
}

/// The states every piece but the round's has in round `r` of `seq`.
fn all_states(seq: &TaskSequence, r: usize) -> Vec<PieceState> {
    let mut s: Vec<PieceState> = seq
        .per_arm
        .iter()
        .flat_map(|own| own.iter().enumerate())
        .filter(|(i, _)| *i != r)
        .map(|(i, p)| PieceState {
            piece: p.id,
            placed: i < r,
        })
        .collect();
    s.sort_by_key(|s| s.piece);
    s
}

/// Whether a segment of round `r` of `plan` was planned around a piece.
fn detoured(d: &Detouring, cell: &Cell, plan: &RoundPlan, r: usize) -> bool {
    plan.rounds[r].iter().any(|m| {
        let arm = &cell.arms[m.arm];
        let mut from = m.trajectory.start();
        m.goals().iter().zip(&m.segments).any(|(g, s)| {
            let start = from;
            from = s.trajectory.end();
            d.inner
                .plan(arm, &start, g, &s.scene)
                .is_ok_and(|bare| d.touches(arm, &bare, &s.scene))
        })
    })
}

#[test]
fn a_conflict_recurs_wherever_its_round_motions_and_context_do() {
    const { assert!(DETOUR_MARGIN_M < CONTEXT_SLACK_M) };
    let cell = cell();
    let planner = Detouring::new(&cell);
    let mut rng = ChaCha8Rng::seed_from_u64(20);
    let (mut conflicts, mut with_pieces, mut empty, mut exact) = (0, 0, 0, 0);
    let (mut recurred, mut moved, mut unplannable, mut differ) = (0, 0, 0, 0);
    let mut extra_calls = 0;
    for (what, seq) in tasks(&cell, if cfg!(debug_assertions) { 3 } else { 12 }) {
        let Ok(plan) = plan_rounds(&cell, &seq, &planner) else {
            continue;
        };
        let before = planner.calls.load(Ordering::Relaxed);
        let checked = match check_sequence(&cell, &plan, &planner) {
            Ok(c) => c,
            Err(e) => panic!("{what}: {e}"),
        };
        extra_calls += planner.calls.load(Ordering::Relaxed) - before;
        for c in &checked.conflicts {
            let r = c.collision.round;
            conflicts += 1;
            let others = all_states(&seq, r)
                .into_iter()
                .filter(|s| !c.motions.iter().any(|m| m.piece == Some(s.piece)))
                .collect::<Vec<_>>();
            if others.is_empty() {
                continue;
            }
            with_pieces += 1;
            empty += usize::from(c.context.is_empty());
            if detoured(&planner, &cell, &plan, r) {
                // A piece made a motion go around it: the exact scene.
                assert_eq!(c.context, others, "{what} round {r}");
                exact += 1;
                // Changing a piece's side may change the motion: allowed.
                let alt = c.context.iter().find_map(|s| violating(&seq, r, s.piece));
                if let Some(alt) = alt {
                    if let Ok(p) = plan_rounds(&cell, &alt, &planner) {
                        let same = (0..2)
                            .all(|j| p.rounds[r][j].trajectory == plan.rounds[r][j].trajectory);
                        differ += usize::from(!same);
                    }
                }
            }
            for across in [false, false, true, true] {
                let (alt, flips) = alternative(&seq, c, across, &mut rng);
                let Ok(p) = plan_rounds(&cell, &alt, &planner) else {
                    // A piece went to an arm that does not reach it.
                    unplannable += 1;
                    continue;
                };
                for j in 0..2 {
                    assert!(
                        p.rounds[r][j].trajectory == plan.rounds[r][j].trajectory,
                        "{what} round {r}: arm {j}'s round motion changed in {:?}",
                        alt.per_arm
                            .iter()
                            .map(|a| a.iter().map(|p| p.id).collect::<Vec<_>>())
                            .collect::<Vec<_>>()
                    );
                }
                let again = check_round(&cell, r, &p.rounds[r]).1;
                assert_eq!(again.as_ref(), Some(&c.collision), "{what} round {r}");
                recurred += 1;
                moved += usize::from(flips);
            }
        }
    }
    eprintln!(
        "{conflicts} conflicts, {with_pieces} with other pieces: {empty} empty contexts, \
         {exact} exact scenes (a detour; {differ} differ with one piece moved); \
         {recurred} alternatives recurred ({moved} with a piece moved across the round), \
         {unplannable} not plannable; {:.1} extra planning calls per conflict",
        extra_calls as f64 / conflicts.max(1) as f64
    );
    assert!(
        recurred >= 20 && moved >= 5,
        "too few alternatives: {recurred}, {moved} moved"
    );
    assert!(
        exact > 0,
        "no detour: the exact-scene context is not exercised"
    );
}
