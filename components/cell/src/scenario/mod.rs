//! Scenarios: which pieces lie where and where each goes.
//!
//! * [`Scenario::random`] (`random.rs`): the seeded generator — `count`
//!   pieces with uniform positions in the pick area at least
//!   `min_separation_m` apart and uniform yaw, each handled by at least one
//!   arm (a draw no arm can pick and place is drawn again). The first pieces
//!   take the ids and poses of the cell file's `[[slots]]` (the paper's four);
//!   pieces beyond them are `p5`, `p6`, … with places drawn in the
//!   `[[place_areas]]`. Up to the slot count the draws are those of the
//!   four-slot generator, so `random(cell, 4, seed)` never changes (a golden
//!   record in the tests holds it) and `random(cell, n, seed)` starts with it.
//! * [`Scenario::load`] / [`Scenario::parse`]: JSON files
//!   `{"pieces":[{"id":"red","pick":{"x":0.1,"y":0.05,"yaw":0.3},"place":{"x":-0.1,"y":0.4,"yaw":0.0}}]}`
//!   in the cell's world frame, metres and radians (`models/scenarios/` has
//!   examples).
//! * [`Scenario::check`] (`check.rs`): every problem of a task at once —
//!   ids, numbers, table, overlaps, reach — in one
//!   [`CellError::InvalidTask`] naming each piece and field.

mod check;
mod random;

/// Largest coordinate a task may use, m: far beyond any cell, small enough
/// that every computation on it stays exact to well under a millimetre.
pub const MAX_COORDINATE_M: f64 = 10.0;

use crate::cell::Cell;
use crate::error::{CellError, Result};
use crate::simple_round::PlanarPose;
use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};

/// Pieces in a random configuration unless asked otherwise.
pub const DEFAULT_PIECES: usize = 4;

/// One piece of a scenario.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ScenarioPiece {
    /// Piece id; names its slot in the cell file.
    pub id: String,
    /// Where it lies, world frame.
    pub pick: PlanarPose,
    /// Where it goes, world frame.
    pub place: PlanarPose,
}

/// A configuration of pieces.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Scenario {
    /// The pieces, in file order.
    pub pieces: Vec<ScenarioPiece>,
}

/// Which arms can handle each piece (pick and place), from [`Scenario::check`].
#[derive(Clone, Debug, PartialEq)]
pub struct Reachability {
    /// `handles[i][k]`: arm `k` (cell order) reaches both poses of piece `i`.
    pub handles: Vec<Vec<bool>>,
}

impl Scenario {
    /// Reads a scenario JSON file (not yet checked against a cell).
    pub fn load(path: &Path) -> Result<Scenario> {
        let text = std::fs::read_to_string(path).map_err(|source| CellError::Io {
            file: path.to_path_buf(),
            source,
        })?;
        Self::parse(&text, path)
    }

    /// Parses scenario JSON; `path` names the source in errors.
    pub fn parse(text: &str, path: &Path) -> Result<Scenario> {
        serde_json::from_str(text).map_err(|e| CellError::Syntax {
            file: path.to_path_buf(),
            format: "JSON",
            message: format!("{e} (expected {{\"pieces\":[{{\"id\",\"pick\":{{\"x\",\"y\",\"yaw\"}},\"place\":{{…}}}}]}})"),
        })
    }

    /// Pretty JSON of the scenario.
    pub fn to_json(&self) -> String {
        serde_json::to_string_pretty(self).unwrap_or_default()
    }

    /// Loads and checks a scenario file in one go.
    pub fn load_checked(cell: &Cell, path: &Path) -> Result<(Scenario, Reachability)> {
        let s = Self::load(path)?;
        let r = s.check(cell, path)?;
        Ok((s, r))
    }

    /// Name used for generated scenarios in errors.
    pub fn generated_name() -> PathBuf {
        PathBuf::from("<generated>")
    }
}

impl Cell {
    /// Why `arm` cannot handle `piece` (pick or place pose unreachable), or
    /// `None` when it can.
    pub fn piece_reason(&self, arm: &crate::cell::Arm, piece: &ScenarioPiece) -> Option<String> {
        let pick = self.reach_piece(arm, &piece.pick, &arm.home);
        let Ok((at_pick, _)) = pick else {
            return pick
                .err()
                .map(|e| format!("pick ({:.3}, {:.3}) {e}", piece.pick.x, piece.pick.y));
        };
        self.reach_piece(arm, &piece.place, &at_pick.q)
            .err()
            .map(|e| format!("place ({:.3}, {:.3}) {e}", piece.place.x, piece.place.y))
    }
}

/// A pose's planar distance to another.
fn distance(a: &PlanarPose, b: &PlanarPose) -> f64 {
    (a.x - b.x).hypot(a.y - b.y)
}

#[cfg(test)]
mod tests;
