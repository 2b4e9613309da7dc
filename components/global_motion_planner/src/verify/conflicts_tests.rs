//! Conflicts on the committed cell with the reference planner: every
//! colliding round, keyed by its round motions, its context the states of
//! other pieces only.

use super::*;
use crate::planner::simple::SimplePlanner;
use crate::scenario::{sequence, Sharing};
use crate::verify::{predict_rounds, verify_rounds, Verdict};

fn cell() -> Cell {
    match Cell::load(concat!(env!("CARGO_MANIFEST_DIR"), "/../../models")) {
        Ok(c) => c,
        Err(e) => panic!("committed cell does not load: {e}"),
    }
}

#[test]
fn every_colliding_round_is_a_conflict_keyed_by_its_round_motions() {
    let cell = cell();
    let planner = SimplePlanner::new(&cell);
    let (mut tasks, mut several, mut with_context) = (0, 0, 0);
    for seed in 0..24 {
        let Some(seq) = sequence(&cell, 8, seed, Sharing::Random) else {
            continue;
        };
        let Ok(plan) = plan_rounds(&cell, &seq, &planner) else {
            continue;
        };
        tasks += 1;
        let checked = match check_sequence(&cell, &plan, &planner) {
            Ok(c) => c,
            Err(e) => panic!("seed {seed}: {e}"),
        };
        let every: Vec<PredictedCollision> =
            predict_rounds(&cell, &plan).into_iter().flatten().collect();
        let found: Vec<PredictedCollision> = checked
            .conflicts
            .iter()
            .map(|c| c.collision.clone())
            .collect();
        assert_eq!(found, every, "seed {seed}");
        match verify_rounds(&cell, &plan) {
            Verdict::Free { closest_m } => {
                assert!(checked.is_free() && closest_m == checked.closest_m)
            }
            Verdict::Collision(c) => assert_eq!(Some(&c), every.first(), "seed {seed}"),
        }
        for c in &checked.conflicts {
            let r = c.collision.round;
            for (j, key) in c.motions.iter().enumerate() {
                let pieces = &seq.per_arm[j];
                let id = |i: usize| pieces.get(i).map(|p| p.id);
                let want = RoundKey {
                    arm: cell.arms[j].name.clone(),
                    from: r.checked_sub(1).and_then(id),
                    piece: id(r),
                    home: r + 1 == pieces.len(),
                };
                assert_eq!(key, &want, "seed {seed} round {r}");
            }
            assert_eq!(
                (&c.motions[0].arm, &c.motions[1].arm),
                (&c.collision.arms.0, &c.collision.arms.1)
            );
            for s in &c.context {
                let at = seq
                    .per_arm
                    .iter()
                    .find_map(|own| own.iter().position(|p| p.id == s.piece));
                let Some(i) = at else {
                    panic!("seed {seed}: unknown piece {}", s.piece)
                };
                assert!(
                    i != r && s.placed == (i < r),
                    "seed {seed} round {r}: {s:?}"
                );
            }
            assert!(c.context.windows(2).all(|w| w[0].piece < w[1].piece));
            with_context += usize::from(!c.context.is_empty());
        }
        several += usize::from(checked.conflicts.len() >= 2);
    }
    eprintln!(
        "{tasks} tasks, {several} with several conflicts, {with_context} conflicts with a context"
    );
    assert!(
        tasks >= 12 && several > 0,
        "{tasks} tasks, {several} with several conflicts"
    );
}
