//! Building the bridge's cell: the generated MJCF, arms at home, pieces where a scenario puts them.

use std::path::{Path, PathBuf};

use tma_cell::scenario::Scenario;
use tma_cell::Cell;

use super::translate::BusPiece;
use crate::physics::{ArmSpec, CellSim, PhysicsError, SimOptions};

/// The seed of the default scenario (`--seed` not given, no `--scenario`).
pub const DEFAULT_SEED: u64 = 0;

/// Where the pieces come from.
#[derive(Debug, Clone, PartialEq)]
pub enum PieceSource {
    /// A scenario JSON file (checked against the cell).
    File(PathBuf),
    /// `tma_cell::scenario::Scenario::random(cell, DEFAULT_PIECES, seed)`.
    Seed(u64),
}

/// Why the cell could not be set up.
#[derive(Debug, thiserror::Error)]
pub enum SetupError {
    /// The cell files (`cell.toml`, URDF) or the scenario did not load.
    #[error(transparent)]
    Cell(#[from] tma_cell::CellError),
    /// The MJCF did not load or does not fit the cell.
    #[error("{path}: {source}")]
    Physics {
        /// The MJCF.
        path: String,
        /// Why.
        source: PhysicsError,
    },
    /// A scenario piece has no body `piece_<id>` in the model.
    #[error("scenario piece {id:?} has no body piece_{id} in the model")]
    NoPiece {
        /// The piece id.
        id: String,
    },
}

/// The scenario `source` names.
pub fn scenario(cell: &Cell, source: &PieceSource) -> Result<Scenario, SetupError> {
    Ok(match source {
        PieceSource::File(p) => Scenario::load_checked(cell, p)?.0,
        PieceSource::Seed(s) => Scenario::random(cell, tma_cell::scenario::DEFAULT_PIECES, *s)?,
    })
}

/// Loads `models/cell.toml` and `models/cell.xml`, puts both arms at their
/// home and the pieces of `scenario` at their pick poses (resting on the
/// table). Bus ids are 1-based in scenario order (as the global motion
/// planner's scenarios number them); model pieces the scenario does not use
/// stay where the model has them (their slots) with id −1.
pub fn build(
    models: &Path,
    scenario: &Scenario,
) -> Result<(Cell, CellSim, Vec<BusPiece>), SetupError> {
    let cell = Cell::load(models)?;
    let path = models.join("cell.xml");
    let physics = |source| SetupError::Physics {
        path: path.display().to_string(),
        source,
    };
    let specs: Vec<ArmSpec> = cell
        .arms
        .iter()
        .map(|a| ArmSpec::standard(&a.name))
        .collect();
    let mut sim = CellSim::from_file(&path, &specs, SimOptions::default()).map_err(physics)?;
    for (k, arm) in cell.arms.iter().enumerate() {
        sim.set_arm_joints(k, &arm.home).map_err(physics)?;
    }
    let z = cell.table_top() + 0.5 * cell.piece_size().z;
    let mut pieces: Vec<BusPiece> = (0..sim.layout().pieces.len())
        .map(|index| BusPiece { index, id: -1 })
        .collect();
    for (i, p) in scenario.pieces.iter().enumerate() {
        let index = sim
            .layout()
            .piece_index(&format!("piece_{}", p.id))
            .ok_or_else(|| SetupError::NoPiece { id: p.id.clone() })?;
        sim.set_piece_planar(index, p.pick.x, p.pick.y, z, p.pick.yaw)
            .map_err(physics)?;
        pieces[index].id = i as i32 + 1;
    }
    Ok((cell, sim, pieces))
}

/// The velocity limit of every joint of every arm (cell order), rad/s, from the URDF.
pub fn velocity_limits(cell: &Cell) -> Vec<Vec<f64>> {
    cell.arms
        .iter()
        .map(|a| a.model.velocity_limits().to_vec())
        .collect()
}
