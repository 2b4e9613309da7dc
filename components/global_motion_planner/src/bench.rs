//! The crate's benchmarks (`tma bench`): collision verification of a 4-piece
//! sequence and the three safe-point searches, on a seeded scenario of the
//! committed cell. Set-up (loading the cell, planning the rounds) happens
//! once, outside the measured closures.

use crate::hybrid::{find_safe_point, SafePointOptions};
use crate::planner::SimplePlanner;
use crate::rounds::{plan_rounds, RoundPlan};
use crate::safe_point::SafePointSearch;
use crate::scenario::random_sequence;
use crate::verify::{check_round, verify_rounds};
use std::sync::Arc;
use tma_bench::Bench;
use tma_cell::Cell;

/// The committed cell (`models/` of the workspace).
pub(crate) fn committed_cell() -> Option<Cell> {
    Cell::load(std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../models")).ok()
}

/// A seeded 4-piece scenario, its planned rounds and its first colliding
/// round with the collision time.
pub(crate) fn colliding_case(cell: &Cell, seed_from: u64) -> Option<(RoundPlan, usize, f64)> {
    let planner = SimplePlanner::new(cell);
    (seed_from..seed_from + 100).find_map(|seed| {
        let rounds = plan_rounds(cell, &random_sequence(cell, 4, seed)?, &planner).ok()?;
        let (r, t) = rounds
            .rounds
            .iter()
            .enumerate()
            .find_map(|(r, pair)| check_round(cell, r, pair).1.map(|c| (r, c.time_s)))?;
        Some((rounds, r, t))
    })
}

/// The benchmarks of this crate (empty when the committed cell does not load).
pub fn benches() -> Vec<Bench> {
    let Some(cell) = committed_cell() else {
        return Vec::new();
    };
    let cell = Arc::new(cell);
    let planner = SimplePlanner::new(&cell);
    let mut out = Vec::new();
    // A 4-piece sequence whose simultaneous execution is collision-free: the
    // whole of both rounds is checked (a colliding one stops at the contact).
    let free = (0..500).find_map(|seed| {
        let rounds = plan_rounds(&cell, &random_sequence(&cell, 4, seed)?, &planner).ok()?;
        verify_rounds(&cell, &rounds).is_free().then_some(rounds)
    });
    let any = free.or_else(|| plan_rounds(&cell, &random_sequence(&cell, 4, 0)?, &planner).ok());
    if let Some(rounds) = any {
        let c = cell.clone();
        out.push(Bench::new(
            "collision_verification_4",
            "verify a planned 4-piece sequence (2 rounds) under simultaneous execution",
            move || {
                std::hint::black_box(verify_rounds(&c, &rounds));
            },
        ));
    }
    if let Some((rounds, r, t)) = colliding_case(&cell, 0) {
        let rounds = Arc::new(rounds);
        for (name, search) in [
            ("safe_point_binary", SafePointSearch::Binary),
            ("safe_point_exponential", SafePointSearch::Exponential),
            ("safe_point_linear", SafePointSearch::Linear),
        ] {
            let (c, rp) = (cell.clone(), rounds.clone());
            let opts = SafePointOptions {
                search,
                ..SafePointOptions::default()
            };
            out.push(Bench::new(
                name,
                "hybrid safe point of a colliding round (0.1 s candidates)",
                move || {
                    std::hint::black_box(find_safe_point(&c, &rp.rounds[r], t, &opts));
                },
            ));
        }
    }
    out
}
