//! The crate's benchmarks (`tma bench`): collision verification of a 4-piece
//! sequence, the three safe-point searches and the async strategy, on a seeded scenario of the
//! committed cell planned by [`SimplePlanner`] (the motion-planner
//! counterparts, `*_mp_*`, are `tma-cli`'s: this crate links no planner).
//! Set-up (loading the cell, planning the rounds) happens once, outside the
//! measured closures; a set-up that fails is a
//! [`Bench::failed`] naming the benchmark and why, never a benchmark that
//! silently vanishes.

use crate::colliding::colliding_rounds;
use crate::plan::rounds::{plan_rounds, RoundPlan};
use crate::planner::simple::SimplePlanner;
use crate::scenario::random_sequence;
use crate::strategy::hybrid::{find_safe_point, SafePointOptions};
use crate::strategy::plan_sequence::{plan_strategy, StrategyOptions};
use crate::strategy::safe_point::SafePointSearch;
use crate::strategy::Strategy;
use crate::verify::{check_round, verify_rounds};
use std::sync::Arc;
use tma_bench::Bench;
use tma_cell::Cell;

/// The committed cell (`models/` of the workspace), or why it does not load.
pub(crate) fn committed_cell() -> Result<Cell, String> {
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../models");
    Cell::load(&dir)
        .map_err(|e| format!("the committed cell ({}) does not load: {e}", dir.display()))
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

const VERIFICATION: (&str, &str) = (
    "collision_verification_4",
    "verify a planned 4-piece sequence (2 rounds) under simultaneous execution, SimplePlanner trajectories",
);
const SAFE_POINT: &str =
    "hybrid safe point of a colliding round, SimplePlanner trajectories (0.1 s candidates)";
const SEARCHES: [(&str, SafePointSearch); 3] = [
    ("safe_point_binary", SafePointSearch::Binary),
    ("safe_point_exponential", SafePointSearch::Exponential),
    ("safe_point_linear", SafePointSearch::Linear),
];

/// The benchmarks of this crate; each one whose set-up fails (the committed
/// cell does not load, no case to measure) is listed as failed with why.
pub fn benches() -> Vec<Bench> {
    let cell = match committed_cell() {
        Ok(c) => Arc::new(c),
        Err(e) => {
            return std::iter::once((VERIFICATION.0, VERIFICATION.1))
                .chain(SEARCHES.iter().map(|s| (s.0, SAFE_POINT)))
                .chain(ASYNC.iter().map(|a| (a.0, ASYNC_WHAT)))
                .map(|(name, what)| Bench::failed(name, what, &e))
                .collect();
        }
    };
    let planner = SimplePlanner::new(&cell);
    let mut out = Vec::new();
    // A 4-piece sequence whose simultaneous execution is collision-free: the
    // whole of both rounds is checked (a colliding one stops at the contact).
    let free = (0..500).find_map(|seed| {
        let rounds = plan_rounds(&cell, &random_sequence(&cell, 4, seed)?, &planner).ok()?;
        verify_rounds(&cell, &rounds).is_free().then_some(rounds)
    });
    let any = free.or_else(|| plan_rounds(&cell, &random_sequence(&cell, 4, 0)?, &planner).ok());
    let c = cell.clone();
    out.push(Bench::from_setup(
        VERIFICATION.0,
        VERIFICATION.1,
        any.map(|rounds| {
            move || {
                std::hint::black_box(verify_rounds(&c, &rounds));
            }
        })
        .ok_or("no seed gives a 4-piece sequence SimplePlanner plans"),
    ));
    let case = colliding_case(&cell, 0).map(|(rounds, r, t)| (Arc::new(rounds), r, t));
    for (name, search) in SEARCHES {
        let opts = SafePointOptions {
            search,
            ..SafePointOptions::default()
        };
        let c = cell.clone();
        let setup = case
            .clone()
            .map(|(rp, r, t)| {
                move || {
                    std::hint::black_box(find_safe_point(&c, &rp.rounds[r], t, &opts));
                }
            })
            .ok_or("no colliding round in the 4-piece sequences of seeds 0..100");
        out.push(Bench::from_setup(name, SAFE_POINT, setup));
    }
    for (name, pieces) in ASYNC {
        let c = cell.clone();
        let setup = colliding_rounds(&cell, pieces)
            .map(|rounds| {
                move || {
                    // Borrows the cell only (what plan_strategy's replanning needs).
                    let p = SimplePlanner::new(&c);
                    let opts = StrategyOptions::default();
                    std::hint::black_box(plan_strategy(&c, &p, &rounds, Strategy::Async, &opts))
                        .ok();
                }
            })
            .ok_or("no colliding sequence of that many pieces in seeds 0..100");
        out.push(Bench::from_setup(name, ASYNC_WHAT, setup));
    }
    out
}

const ASYNC: [(&str, usize); 2] = [("async_4", 4), ("async_8", 8)];
const ASYNC_WHAT: &str = "the async strategy (delays, final verification) on a planned sequence that collides in rounds, SimplePlanner trajectories";
