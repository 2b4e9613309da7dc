//! Seeded sequences that collide when both arms move in rounds: what gives
//! the async strategy work in its benchmarks and tests.

use crate::plan::rounds::{plan_rounds, RoundPlan};
use crate::planner::simple::SimplePlanner;
use crate::scenario::random_sequence;
use crate::verify::verify_rounds;
use tma_cell::Cell;

/// The planned rounds ([`SimplePlanner`]) of the first seeded `pieces`-piece
/// sequence (seeds 0..100) whose simultaneous execution collides: what gives
/// the async strategy work in its benchmarks and tests.
pub fn colliding_rounds(cell: &Cell, pieces: usize) -> Option<RoundPlan> {
    let planner = SimplePlanner::new(cell);
    (0..100).find_map(|seed| {
        let rounds = plan_rounds(cell, &random_sequence(cell, pieces, seed)?, &planner).ok()?;
        (!verify_rounds(cell, &rounds).is_free()).then_some(rounds)
    })
}
