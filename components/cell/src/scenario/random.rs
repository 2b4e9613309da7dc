//! [`Scenario::random`]: seeded random tasks of any number of pieces.
//!
//! Piece `i < slots` is drawn exactly as the four-slot generator always drew
//! it (one pick draw — x, y, yaw — per attempt, kept when it is
//! `min_separation_m` from every earlier pick and some arm picks and places
//! it), so the paper's tasks never change. Piece `i ≥ slots` (id `p{i+1}`)
//! then draws its pick the same way, clear of every place, and up to
//! [`PLACE_TRIES`] places in the `[[place_areas]]` (an area chosen by its
//! size): on the table, clear of every pick, the area's `min_separation_m`
//! from every other place, and placed by an arm that picks it.

use super::check::{footprint, on_table};
use super::{distance, Scenario, ScenarioPiece};
use crate::arm_model::JointVector;
use crate::cell::{Arm, Cell};
use crate::error::{CellError, Result};
use crate::simple_round::PlanarPose;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use std::f64::consts::PI;

/// Attempts (pick and place draws) before the generator gives up, at least;
/// the four-slot generator's budget.
const ATTEMPTS: usize = 10_000;
/// Attempts per piece beyond that, for larger tasks.
const ATTEMPTS_PER_PIECE: usize = 2_500;
/// Place draws for one accepted pick of a piece beyond the slots.
const PLACE_TRIES: usize = 50;

impl Scenario {
    /// A seeded random task of `count` pieces (see the module docs). Fails
    /// when the cell file has too few slots and no place areas, or when the
    /// pieces do not fit ([`CellError::GeneratorExhausted`]).
    pub fn random(cell: &Cell, count: usize, seed: u64) -> Result<Scenario> {
        let slots = &cell.config.slots;
        if count > slots.len() && cell.config.place_areas.is_empty() {
            return Err(CellError::InvalidScenario {
                file: Scenario::generated_name(),
                message: format!(
                    "{count} pieces asked for, but the cell file has {} [[slots]] and no [[place_areas]] for the pieces beyond them",
                    slots.len()
                ),
            });
        }
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let area = cell.pick_area();
        let budget = ATTEMPTS.max(ATTEMPTS_PER_PIECE * count);
        let mut pieces: Vec<ScenarioPiece> = Vec::with_capacity(count);
        let mut attempts = 0;
        while pieces.len() < count {
            attempts += 1;
            if attempts > budget {
                return Err(CellError::GeneratorExhausted {
                    count,
                    attempts: budget,
                });
            }
            let pick = PlanarPose {
                x: rng.gen_range(area.x_min..=area.x_max),
                y: rng.gen_range(area.y_min..=area.y_max),
                yaw: rng.gen_range(-PI..PI),
            };
            let far = pieces
                .iter()
                .all(|p| (p.pick.x - pick.x).hypot(p.pick.y - pick.y) >= area.min_separation);
            if !far {
                continue;
            }
            let Some(slot) = slots.get(pieces.len()) else {
                if let Some(p) = beyond_slots(cell, &mut rng, &pieces, pick, &mut attempts) {
                    pieces.push(p);
                }
                continue;
            };
            let piece = ScenarioPiece {
                id: slot.id.clone(),
                pick,
                place: PlanarPose {
                    x: slot.x,
                    y: slot.y,
                    yaw: slot.yaw,
                },
            };
            if cell
                .arms
                .iter()
                .any(|arm| cell.piece_reason(arm, &piece).is_none())
            {
                pieces.push(piece);
            }
        }
        let scenario = Scenario { pieces };
        if count > slots.len() {
            // The draws above keep every rule of the check; this proves it.
            scenario.check(cell, &Scenario::generated_name())?;
        }
        Ok(scenario)
    }
}

/// Piece number `pieces.len()` beyond the slots with pick `pick`, or `None`
/// when the pick is unusable or no place was found in [`PLACE_TRIES`] draws.
fn beyond_slots(
    cell: &Cell,
    rng: &mut ChaCha8Rng,
    pieces: &[ScenarioPiece],
    pick: PlanarPose,
    attempts: &mut usize,
) -> Option<ScenarioPiece> {
    let footprint = footprint(cell);
    if !on_table(cell, &pick) || pieces.iter().any(|p| distance(&p.place, &pick) < footprint) {
        return None;
    }
    let at_pick: Vec<(&Arm, JointVector)> = cell
        .arms
        .iter()
        .filter_map(|a| {
            cell.reach_piece(a, &pick, &a.home)
                .ok()
                .map(|(s, _)| (a, s.q))
        })
        .collect();
    if at_pick.is_empty() {
        return None;
    }
    let areas = &cell.config.place_areas;
    let total: f64 = areas.iter().map(|a| a.area()).sum();
    for _ in 0..PLACE_TRIES {
        *attempts += 1;
        let mut u = rng.gen_range(0.0..total);
        let area = areas
            .iter()
            .find(|a| {
                u -= a.area();
                u < 0.0
            })
            .unwrap_or(&areas[areas.len() - 1]);
        let place = PlanarPose {
            x: rng.gen_range(area.x_min..=area.x_max),
            y: rng.gen_range(area.y_min..=area.y_max),
            yaw: rng.gen_range(-PI..PI),
        };
        let clear = on_table(cell, &place)
            && pieces.iter().all(|p| {
                distance(&p.place, &place) >= area.min_separation
                    && distance(&p.pick, &place) >= footprint
            });
        if clear
            && at_pick
                .iter()
                .any(|(arm, q)| cell.reach_piece(arm, &place, q).is_ok())
        {
            return Some(ScenarioPiece {
                id: format!("p{}", pieces.len() + 1),
                pick,
                place,
            });
        }
    }
    None
}
