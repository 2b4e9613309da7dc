//! Seeded random tasks for tests, benchmarks and the strategy comparison:
//! the cell's seeded scenarios ([`tma_cell::scenario::Scenario::random`]:
//! pieces at random pick poses in the pick area, each going to its slot), or
//! any scenario ([`shared`]), ids the bus ids `1..=n` in scenario order,
//! shared out between the arms (respecting reachability, at most ⌈n/2⌉
//! each) in random order. [`Sharing::Random`] gives any reaching arm
//! any piece (the paper's RSEQ kind of sequence: arms often cross);
//! [`Sharing::Nearest`] gives each arm the pieces on its side first (what a
//! time-minimising task planner mostly does), so only some sequences collide.

use crate::task::{PieceTask, TaskSequence};
use rand::seq::SliceRandom;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use tma_cell::scenario::Scenario;
use tma_cell::Cell;

/// How pieces are shared out between the arms.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Sharing {
    /// Any arm that reaches a piece, at random.
    Random,
    /// The arm whose base is nearer the pick, as far as the balance allows.
    Nearest,
}

/// A random two-arm sequence of `n` pieces (at most the number of slots),
/// ids `1..=n`, from `seed`, shared out at random ([`Sharing::Random`]).
/// `None` when the cell's generator cannot place them.
pub fn random_sequence(cell: &Cell, n: usize, seed: u64) -> Option<TaskSequence> {
    sequence(cell, n, seed, Sharing::Random)
}

/// A seeded sequence with the given sharing (see the module docs).
pub fn sequence(cell: &Cell, n: usize, seed: u64, sharing: Sharing) -> Option<TaskSequence> {
    let scenario = Scenario::random(cell, n, seed).ok()?;
    shared(cell, &scenario, seed, sharing)
}

/// The pieces of `scenario` shared out between the arms with `sharing`,
/// in an order drawn from `seed` (see the module docs); `None` when the
/// scenario is invalid or a piece no arm handles.
pub fn shared(
    cell: &Cell,
    scenario: &Scenario,
    seed: u64,
    sharing: Sharing,
) -> Option<TaskSequence> {
    let n = scenario.pieces.len();
    let mut rng = ChaCha8Rng::seed_from_u64(seed ^ 0x5eed_5ca1_ab1e);
    let reach = scenario.check(cell, &Scenario::generated_name()).ok()?;
    let mut pieces: Vec<(PieceTask, Vec<usize>)> = scenario
        .pieces
        .iter()
        .zip(&reach.handles)
        .enumerate()
        .map(|(i, (p, h))| {
            let task = PieceTask {
                id: tma_wire::bus_piece_id(i) as u32,
                pick: p.pick,
                place: p.place,
            };
            (
                task,
                (0..h.len().min(2))
                    .filter(|&k| h[k])
                    .collect::<Vec<usize>>(),
            )
        })
        .collect();
    if pieces.iter().any(|(_, arms)| arms.is_empty()) {
        return None;
    }
    let cap = n.div_ceil(2);
    let mut per_arm: Vec<Vec<PieceTask>> = vec![Vec::new(), Vec::new()];
    pieces.shuffle(&mut rng);
    // How much nearer arm 0's base the pick is than arm 1's (negative: arm 0's side).
    let side = |p: &PieceTask| {
        let d =
            |k: usize| (cell.arms[k].base.p.x - p.pick.x).hypot(cell.arms[k].base.p.y - p.pick.y);
        d(0) - d(1)
    };
    // Pieces only one arm reaches first, so the cap cannot strand them; then
    // (nearest sharing) the most one-sided pieces first.
    match sharing {
        Sharing::Random => pieces.sort_by_key(|(_, arms)| arms.len()),
        Sharing::Nearest => pieces.sort_by(|(a, x), (b, y)| {
            x.len()
                .cmp(&y.len())
                .then(side(b).abs().total_cmp(&side(a).abs()))
        }),
    }
    for (task, arms) in pieces {
        let open: Vec<usize> = arms
            .iter()
            .copied()
            .filter(|&a| per_arm[a].len() < cap)
            .collect();
        let choice = match (open.as_slice(), sharing) {
            ([], _) => arms[0],
            ([only], _) => *only,
            (_, Sharing::Random) => open[rng.gen_range(0..open.len())],
            (_, Sharing::Nearest) => usize::from(side(&task) > 0.0),
        };
        per_arm[choice].push(task);
    }
    for a in &mut per_arm {
        a.shuffle(&mut rng);
    }
    Some(TaskSequence { per_arm })
}
