//! The conflict keys are valid, and the round a conflict was found in does
//! not matter (the task planner cuts a conflict in every round it can happen
//! in): the same round motions moved
//! to another round — round 0 only from home, any later round from a place —
//! with every context condition kept relative to that round give the same
//! two round trajectories there, bit for bit, and the same collision; with
//! [`Detouring`] and with [`SimplePlanner`].

mod common;

use common::{cell, position, tasks, Detouring};
use rand::seq::SliceRandom;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use tma_cell::table_pieces::Scene;
use tma_cell::trajectory::JointTrajectory;
use tma_cell::Cell;
use tma_global_motion_planner::verify::check_round;
use tma_global_motion_planner::*;

/// Why a conflict's round motions could not be moved to another round.
#[derive(Clone, Copy, Debug)]
enum Skip {
    /// Too few or too many pieces for the slots the keys leave around the
    /// round (before it, after it, at most that many on an arm at rest).
    Slots,
    /// A context condition has no slot on its side of the round.
    Condition,
}

/// Per arm (sequence order) the round motion a conflict keys: where it
/// comes from, its piece, whether it goes home; `None`: at rest at home.
fn keyed(c: &Conflict) -> [Option<(Option<PieceId>, PieceId, bool)>; 2] {
    [0, 1].map(|j| {
        let m = &c.motions[j];
        m.piece.map(|p| (m.from, p, m.home))
    })
}

/// A sequence of the pieces of `seq` in which both arms make the round
/// motions of `c` in round `to` (≥ 1, the arms coming from a place) and
/// every condition of its context holds relative to `to`: before the round
/// an arm that moves has exactly `to − 1` pieces and then its from piece;
/// after its piece come none when it goes home, else at least one; an arm at
/// rest has at most `to` pieces. A piece keeps its arm where the slots allow
/// (so that few pieces go to an arm that may not reach them);
/// placed-condition pieces go before the round, not-placed ones after it,
/// the others where there is room. `Err` names what failed; [`skip`] tells
/// the two apart exactly.
fn in_round(
    seq: &TaskSequence,
    c: &Conflict,
    to: usize,
    rng: &mut ChaCha8Rng,
) -> std::result::Result<TaskSequence, Skip> {
    let keys = keyed(c);
    let task = |id: PieceId| {
        let Some((k, i)) = position(seq, id) else {
            panic!("piece {id} of the key is not in the sequence")
        };
        seq.per_arm[k][i]
    };
    let fixed: Vec<PieceId> = keys
        .iter()
        .flatten()
        .flat_map(|&(f, p, _)| f.into_iter().chain([p]))
        .collect();
    let state = |id: PieceId| c.context.iter().find(|s| s.piece == id).map(|s| s.placed);
    let mut pool: Vec<(usize, PieceTask)> = seq
        .per_arm
        .iter()
        .enumerate()
        .flat_map(|(k, own)| own.iter().map(move |p| (k, *p)))
        .filter(|(_, p)| !fixed.contains(&p.id))
        .collect();
    pool.shuffle(rng);
    let room = keys.map(|k| if k.is_some() { to - 1 } else { to });
    let after_ok = keys.map(|k| matches!(k, Some((_, _, false))));
    let (mut before, mut after): ([Vec<PieceTask>; 2], [Vec<PieceTask>; 2]) = Default::default();
    let own_first = |k: usize| [k, 1 - k];
    let mut free = Vec::new();
    for (k, p) in pool {
        match state(p.id) {
            Some(true) => match own_first(k)
                .into_iter()
                .find(|&a| before[a].len() < room[a])
            {
                Some(a) => before[a].push(p),
                None => return Err(Skip::Condition),
            },
            Some(false) => match own_first(k).into_iter().find(|&a| after_ok[a]) {
                Some(a) => after[a].push(p),
                None => return Err(Skip::Condition),
            },
            None => free.push((k, p)),
        }
    }
    // A free piece for arm `a`: one of its own if there is one.
    let take = |free: &mut Vec<(usize, PieceTask)>, a: usize| {
        let i = free
            .iter()
            .position(|(k, _)| *k == a)
            .or((!free.is_empty()).then_some(0))?;
        Some(free.remove(i).1)
    };
    for a in 0..2 {
        if after_ok[a] && after[a].is_empty() {
            after[a].push(take(&mut free, a).ok_or(Skip::Slots)?);
        }
    }
    for a in (0..2).filter(|&a| keys[a].is_some()) {
        while before[a].len() < room[a] {
            before[a].push(take(&mut free, a).ok_or(Skip::Slots)?);
        }
    }
    for (k, p) in free {
        if let Some(a) = own_first(k).into_iter().find(|&a| after_ok[a]) {
            after[a].push(p);
        } else if let Some(a) = own_first(k)
            .into_iter()
            .find(|&a| before[a].len() < room[a])
        {
            before[a].push(p);
        } else {
            return Err(Skip::Slots);
        }
    }
    let per_arm = (0..2)
        .map(|a| {
            let mut own = before[a].clone();
            if let Some((from, piece, _)) = keys[a] {
                let Some(from) = from else {
                    panic!("a motion from home outside round 0: {c:?}")
                };
                own.extend([task(from), task(piece)]);
                own.extend(after[a].iter().copied());
            }
            own
        })
        .collect();
    Ok(TaskSequence { per_arm })
}

/// Why `c` cannot be moved to round `to` of `seq`'s pieces: [`Skip::Slots`]
/// when it cannot even without its context (the counts of pieces), else
/// [`Skip::Condition`].
fn skip(seq: &TaskSequence, c: &Conflict, to: usize, rng: &mut ChaCha8Rng) -> Skip {
    let bare = Conflict {
        context: Vec::new(),
        ..c.clone()
    };
    match in_round(seq, &bare, to, rng) {
        Ok(_) => Skip::Condition,
        Err(_) => Skip::Slots,
    }
}

/// Whether `seq` holds the conflict `c` in round `r`, as the task planner's
/// `Conflict::holds_at` reads it: the keyed round motions there (from,
/// piece, home; at rest: no piece left) and every context condition
/// relative to `r`.
fn holds_at(seq: &TaskSequence, c: &Conflict, r: usize) -> bool {
    let id = |k: usize, i: usize| seq.per_arm[k].get(i).map(|p| p.id);
    let moves = keyed(c).iter().enumerate().all(|(k, key)| match key {
        None => seq.per_arm[k].len() <= r,
        Some((from, piece, home)) => {
            id(k, r) == Some(*piece)
                && (r == 0 && from.is_none() || r > 0 && from.is_some() && id(k, r - 1) == *from)
                && (seq.per_arm[k].len() == r + 1) == *home
        }
    });
    moves
        && c.context.iter().all(|s| match position(seq, s.piece) {
            Some((_, i)) if s.placed => i < r,
            Some((_, i)) => i > r,
            None => false,
        })
}

/// Every number of a trajectory, as bits.
fn bits(t: &JointTrajectory) -> Vec<u64> {
    t.samples()
        .iter()
        .flat_map(|s| [s.t].into_iter().chain(s.q).chain(s.qd))
        .map(f64::to_bits)
        .collect()
}

/// A scene as text, pieces sorted (the planners' scene is a set).
fn scene_text(s: &Scene) -> String {
    let mut p: Vec<String> = s
        .pieces
        .iter()
        .map(|p| format!("{} {:?}", p.id, p.frame))
        .collect();
    p.sort();
    format!("carrying {} {p:?}", s.carrying)
}

/// Where two round motions differ, if they do bit for bit: the first
/// segment that does, and whether its start or scene does (a scene alone
/// may differ, in pieces the context leaves free).
fn difference(a: &RoundMotion, b: &RoundMotion) -> Option<String> {
    let ids = |m: &RoundMotion| m.piece.map(|p| p.id);
    if ids(a) != ids(b) || a.segments.len() != b.segments.len() {
        return Some(format!(
            "piece {:?} with {} segments, was {:?} with {}",
            ids(b),
            b.segments.len(),
            ids(a),
            a.segments.len()
        ));
    }
    let (mut qa, mut qb) = (a.trajectory.start(), b.trajectory.start());
    for (i, (x, y)) in a.segments.iter().zip(&b.segments).enumerate() {
        let start = qa.map(f64::to_bits) != qb.map(f64::to_bits);
        let scene = scene_text(&x.scene) != scene_text(&y.scene);
        // The scene may differ in pieces the context leaves free: told, not
        // a difference.
        if x.motion != y.motion || start || bits(&x.trajectory) != bits(&y.trajectory) {
            return Some(format!(
                "segment {i} ({:?}): start differs {start} ({qa:?} / {qb:?}), scene differs \
                 {scene} ({} / {}), durations {} / {}",
                y.motion,
                scene_text(&x.scene),
                scene_text(&y.scene),
                x.trajectory.duration(),
                y.trajectory.duration()
            ));
        }
        qa = x.trajectory.end();
        qb = y.trajectory.end();
    }
    let carrying = |m: &RoundMotion| -> Vec<u64> {
        m.carrying
            .iter()
            .flat_map(|&(s, e)| [s.to_bits(), e.to_bits()])
            .collect()
    };
    (a.trajectory.start().map(f64::to_bits) != b.trajectory.start().map(f64::to_bits)
        || bits(&a.trajectory) != bits(&b.trajectory)
        || carrying(a) != carrying(b))
    .then(|| "the joined round trajectory or its carrying times".to_string())
}

/// Per arm the piece ids in order.
fn orders(seq: &TaskSequence) -> Vec<Vec<PieceId>> {
    seq.per_arm
        .iter()
        .map(|a| a.iter().map(|p| p.id).collect())
        .collect()
}

/// How many times each conflict is moved to each other round (pieces
/// shuffled anew; repeats dropped).
const VARIANTS: usize = 2;

/// What the cross-round test did with one planner.
#[derive(Default, Debug)]
struct CrossRound {
    conflicts: usize,
    /// Found in round 0 with the moving arms from home: no other round.
    from_home: usize,
    /// Alternatives planned in which the conflict recurred, and of those
    /// later / earlier than found, and with an arm at rest.
    recurred: usize,
    later: usize,
    earlier: usize,
    at_rest: usize,
    /// Recurring alternatives whose conflict has a context, and in which a
    /// piece the context leaves free lies elsewhere in a keyed motion's scene.
    with_context: usize,
    scene_changed: usize,
    /// Pieces that changed sides of the round in the recurring alternatives.
    crossed: usize,
    /// Skipped rounds: the pieces do not fit the slots the keys leave
    /// (every arm ends by the round), they do only without the context;
    /// and alternatives in which an arm does not reach a piece it was given.
    slots: usize,
    condition: usize,
    unplannable: usize,
}

/// Moves every conflict `planner` finds on `tasks` to every other round it
/// can happen in and checks that it recurs there.
fn cross_round(
    cell: &Cell,
    planner: &dyn ArmPlanner,
    tasks: &[(String, TaskSequence)],
    name: &str,
) -> CrossRound {
    let mut n = CrossRound::default();
    let mut rng = ChaCha8Rng::seed_from_u64(21);
    for (what, seq) in tasks {
        let Ok(plan) = plan_rounds(cell, seq, planner) else {
            continue;
        };
        let checked = match check_sequence(cell, &plan, planner) {
            Ok(c) => c,
            Err(e) => panic!("{name}, {what}: {e}"),
        };
        for c in &checked.conflicts {
            n.conflicts += 1;
            let r = c.collision.round;
            let keys = keyed(c);
            assert!(holds_at(seq, c, r), "{name}, {what}: {c:?}");
            assert!(keys.iter().any(Option::is_some), "{name}, {what}: {c:?}");
            if keys.iter().flatten().all(|(from, _, _)| from.is_none()) {
                assert_eq!(r, 0, "{name}, {what}: from home in round {r}");
                n.from_home += 1;
                continue;
            }
            // The latest round the keys can be in: `to − 1` pieces before
            // each moving arm's two, one after each that does not go home.
            let moving = keys.iter().flatten().count();
            let then = keys.iter().flatten().filter(|k| !k.2).count();
            let Some(spare) = seq.pieces().checked_sub(2 * moving + then) else {
                panic!("{name}, {what}: keys of more pieces than the task's: {c:?}")
            };
            let mut seen = vec![orders(seq)];
            let targets = (1..=spare / moving + 1).filter(|&to| to != r);
            for to in targets {
                for _ in 0..VARIANTS {
                    let alt = match in_round(seq, c, to, &mut rng) {
                        Ok(alt) if seen.contains(&orders(&alt)) => continue,
                        Ok(alt) => {
                            seen.push(orders(&alt));
                            alt
                        }
                        Err(_) => {
                            match skip(seq, c, to, &mut rng) {
                                Skip::Slots => n.slots += 1,
                                Skip::Condition => n.condition += 1,
                            }
                            break;
                        }
                    };
                    recur(
                        cell,
                        planner,
                        (name, what),
                        (seq, &plan, c),
                        (&alt, to),
                        &mut n,
                    );
                }
            }
        }
    }
    n
}

/// Checks that `alt`, which holds the conflict `c` of `seq` (planned as
/// `plan`) in round `to`, has the same two round trajectories there and the
/// same collision; counts it in `n`.
fn recur(
    cell: &Cell,
    planner: &dyn ArmPlanner,
    (name, what): (&str, &str),
    (seq, plan, c): (&TaskSequence, &RoundPlan, &Conflict),
    (alt, to): (&TaskSequence, usize),
    n: &mut CrossRound,
) {
    let r = c.collision.round;
    let keys = keyed(c);
    let mut a: Vec<PieceId> = orders(alt).concat();
    let mut b: Vec<PieceId> = orders(seq).concat();
    a.sort_unstable();
    b.sort_unstable();
    assert_eq!(a, b, "{name}, {what}: not the task's pieces");
    assert!(
        holds_at(alt, c, to),
        "{name}, {what}: {:?} does not hold {c:?} in round {to}",
        orders(alt)
    );
    let Ok(p) = plan_rounds(cell, alt, planner) else {
        n.unplannable += 1;
        return;
    };
    for j in 0..2 {
        if let Some(why) = difference(&plan.rounds[r][j], &p.rounds[to][j]) {
            panic!(
                "{name}, {what}: the conflict of round {r} of {:?} ({:?}, context \
                 {:?}) moved to round {to} of {:?}: arm {j}'s round motion differs: {why}",
                orders(seq),
                c.motions,
                c.context,
                orders(alt)
            );
        }
    }
    let again = check_round(cell, to, &p.rounds[to]).1;
    let want = PredictedCollision {
        round: to,
        ..c.collision.clone()
    };
    assert_eq!(
        again.as_ref(),
        Some(&want),
        "{name}, {what}: round {r} of {:?} moved to round {to} of {:?}",
        orders(seq),
        orders(alt)
    );
    n.recurred += 1;
    n.with_context += usize::from(!c.context.is_empty());
    n.scene_changed += usize::from((0..2).any(|j| {
        let scenes = |m: &RoundMotion| -> Vec<String> {
            m.segments.iter().map(|s| scene_text(&s.scene)).collect()
        };
        scenes(&plan.rounds[r][j]) != scenes(&p.rounds[to][j])
    }));
    n.later += usize::from(to > r);
    n.earlier += usize::from(to < r);
    n.at_rest += usize::from(keys.iter().any(Option::is_none));
    let side = |s: &TaskSequence, id: PieceId, r: usize| position(s, id).map(|(_, i)| i.cmp(&r));
    n.crossed += b
        .iter()
        .filter(|&&id| side(seq, id, r) != side(alt, id, to))
        .count();
}

#[test]
fn a_conflict_recurs_in_every_round_its_round_motions_and_context_can_happen() {
    let cell = cell();
    let tasks = tasks(&cell, if cfg!(debug_assertions) { 4 } else { 12 });
    let detouring = Detouring::new(&cell);
    let simple = SimplePlanner::new(&cell);
    let planners: [(&str, &dyn ArmPlanner); 2] =
        [("Detouring", &detouring), ("SimplePlanner", &simple)];
    for (name, planner) in planners {
        let n = cross_round(&cell, planner, &tasks, name);
        eprintln!(
            "{name}: {} conflicts ({} from home in round 0, no other round); {} alternatives \
             built, all recurred ({} later, {} earlier, {} with an arm at rest; {} pieces \
             changed sides of the round; {} with a context, {} with a scene changed in free \
             pieces); skipped {}: {} rounds the pieces do not fit, {} rounds they fit only \
             without the context, {} alternatives not plannable (reach)",
            n.conflicts,
            n.from_home,
            n.recurred,
            n.later,
            n.earlier,
            n.at_rest,
            n.crossed,
            n.with_context,
            n.scene_changed,
            n.slots + n.condition + n.unplannable,
            n.slots,
            n.condition,
            n.unplannable
        );
        assert!(
            n.recurred >= 20 && n.later >= 5 && n.earlier >= 5,
            "{name}: too few alternatives: {n:?}"
        );
    }
}
