//! Building the bridge's cell from the cell file and a task: the MJCF
//! [`tma_cell::mjcf::generate`] writes for exactly the task's pieces,
//! compiled in memory (no MJCF file is read), arms at home or where they
//! stand, pieces resting at their pick poses.

use std::path::{Path, PathBuf};

use tma_cell::scenario::Scenario;
use tma_cell::Cell;
use tma_wire::admission::ConfigError;
use tma_wire::{Admission, AdmissionConfig, JointLimits};

use super::translate::BusPiece;
use crate::mujoco::Model;
use crate::physics::{ArmSpec, CellSim, PhysicsError, SimOptions};
use tma_cell::mjcf::MjcfOptions;

/// The seed of the default scenario (`--seed` not given, no `--scenario`).
pub const DEFAULT_SEED: u64 = 0;

/// Where the pieces come from.
#[derive(Debug, Clone, PartialEq)]
pub enum PieceSource {
    /// A scenario JSON file (checked against the cell).
    File(PathBuf),
    /// `tma_cell::scenario::Scenario::random(cell, pieces, seed)`.
    Seed {
        /// The generator's seed.
        seed: u64,
        /// How many pieces (`tma_cell::scenario::DEFAULT_PIECES` by default).
        pieces: usize,
    },
}

/// Why the cell could not be set up.
#[derive(Debug, thiserror::Error)]
pub enum SetupError {
    /// The cell files (`cell.toml`, URDF) or the scenario did not load.
    #[error(transparent)]
    Cell(#[from] tma_cell::CellError),
    /// The generated MJCF did not load or does not fit the cell.
    #[error("{path}: {source}")]
    Physics {
        /// Which model (the cell file and the task's size).
        path: String,
        /// Why.
        source: PhysicsError,
    },
    /// An admission setting is out of its range (a flag).
    #[error("admission: {0}")]
    Admission(#[from] ConfigError),
    /// The admission lets a joint go beyond the model's joint range (a
    /// `--position-margin-deg` below the cell's `joint_limit_margin_deg`).
    #[error("the admission lets {arm} joint {joint} reach [{admitted_min:.4}, {admitted_max:.4}] rad, beyond the model's range [{model_min:.4}, {model_max:.4}]: raise the position margin to the cell's joint_limit_margin_deg or more")]
    AdmissionBeyondModel {
        /// The arm.
        arm: String,
        /// Joint index, 0-based.
        joint: usize,
        /// Admitted lower limit, rad.
        admitted_min: f64,
        /// Admitted upper limit, rad.
        admitted_max: f64,
        /// The model's lower limit, rad.
        model_min: f64,
        /// The model's upper limit, rad.
        model_max: f64,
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
        PieceSource::Seed { seed, pieces } => Scenario::random(cell, *pieces, *seed)?,
    })
}

/// How a generated model is named in errors: its cell file and the task's size.
fn model_name(cell: &Cell, scenario: &Scenario) -> String {
    format!(
        "the MJCF generated from {} for {} piece(s)",
        cell.config.source.display(),
        scenario.pieces.len()
    )
}

/// How the physics of a cell is built: the MJCF's integration and the
/// simulated cell's run-time options. The default is what the sim bridge
/// runs; [`PhysicsOptions::reference`] the physics of before issue #15's
/// speed-up, for side-by-side comparisons.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct PhysicsOptions {
    /// The generated MJCF's timestep and where the servo damping is.
    pub mjcf: MjcfOptions,
    /// The simulated cell's options.
    pub sim: SimOptions,
}

impl PhysicsOptions {
    /// 2 ms, servo damping explicit in the actuators, no collision culling.
    pub fn reference() -> Self {
        PhysicsOptions {
            mjcf: MjcfOptions::reference(),
            sim: SimOptions {
                cull_collisions: false,
                ..SimOptions::default()
            },
        }
    }
}

/// The cell's MuJoCo model for `scenario` ([`tma_cell::mjcf::generate`], compiled in memory).
pub fn model(cell: &Cell, scenario: &Scenario) -> Result<Model, SetupError> {
    model_with(cell, scenario, &MjcfOptions::default())
}

/// [`model`] integrating as `options` say ([`tma_cell::mjcf::generate_with`]).
pub fn model_with(
    cell: &Cell,
    scenario: &Scenario,
    options: &MjcfOptions,
) -> Result<Model, SetupError> {
    Model::from_xml_str(&tma_cell::mjcf::generate_with(cell, scenario, options)).map_err(|e| {
        SetupError::Physics {
            path: model_name(cell, scenario),
            source: e.into(),
        }
    })
}

/// Loads `models/cell.toml` (and its URDF) and builds the cell of
/// `scenario` in it ([`build_in`], both arms at home). The MJCF is generated
/// from them now; no MJCF file is read.
pub fn build(
    models: &Path,
    scenario: &Scenario,
) -> Result<(Cell, CellSim, Vec<BusPiece>), SetupError> {
    build_with(models, scenario, &PhysicsOptions::default())
}

/// [`build`] with the physics of `options`.
pub fn build_with(
    models: &Path,
    scenario: &Scenario,
    options: &PhysicsOptions,
) -> Result<(Cell, CellSim, Vec<BusPiece>), SetupError> {
    let cell = Cell::load(models)?;
    let (sim, pieces) = build_in_with(&cell, scenario, None, options)?;
    Ok((cell, sim, pieces))
}

/// The simulated cell of `cell` holding exactly the pieces of `scenario`,
/// each resting at its pick pose, the arms at `arms_at` (joint positions per
/// cell arm, at rest) or else at their homes. Bus ids are 1-based in
/// scenario order (as the global motion planner's scenarios number them).
pub fn build_in(
    cell: &Cell,
    scenario: &Scenario,
    arms_at: Option<&[Vec<f64>]>,
) -> Result<(CellSim, Vec<BusPiece>), SetupError> {
    build_in_with(cell, scenario, arms_at, &PhysicsOptions::default())
}

/// [`build_in`] with the physics of `options`.
pub fn build_in_with(
    cell: &Cell,
    scenario: &Scenario,
    arms_at: Option<&[Vec<f64>]>,
    options: &PhysicsOptions,
) -> Result<(CellSim, Vec<BusPiece>), SetupError> {
    let physics = |source| SetupError::Physics {
        path: model_name(cell, scenario),
        source,
    };
    let specs: Vec<ArmSpec> = cell
        .arms
        .iter()
        .map(|a| ArmSpec::standard(&a.name))
        .collect();
    let model = model_with(cell, scenario, &options.mjcf)?;
    let mut sim = CellSim::new(model, &specs, options.sim).map_err(physics)?;
    for (k, arm) in cell.arms.iter().enumerate() {
        let q = arms_at
            .and_then(|a| a.get(k))
            .map_or(&arm.home[..], |q| &q[..]);
        sim.set_arm_joints(k, q).map_err(physics)?;
    }
    let mut pieces = Vec::with_capacity(scenario.pieces.len());
    for (i, p) in scenario.pieces.iter().enumerate() {
        let index = sim
            .layout()
            .piece_index(&format!("piece_{}", p.id))
            .ok_or_else(|| SetupError::NoPiece { id: p.id.clone() })?;
        pieces.push(BusPiece {
            index,
            id: tma_wire::bus_piece_id(i),
        });
    }
    if sim.layout().pieces.len() != pieces.len() {
        return Err(physics(PhysicsError::Structure {
            reason: format!(
                "{} free bodies for a task of {} pieces",
                sim.layout().pieces.len(),
                pieces.len()
            ),
        }));
    }
    Ok((sim, pieces))
}

/// The admission check of the cell's arms: the RAW limits of the cell's URDF
/// (`cell.config.urdf`, read again: the cell's arm models may be narrowed
/// for the planners, and the margin must not be applied twice) with `config`
/// (the bridge's flags; [`AdmissionConfig::default`] is the shared default).
pub fn admission(cell: &Cell, config: AdmissionConfig) -> Result<Admission, SetupError> {
    let urdf = JointLimits::load(&cell.config.urdf)?;
    Ok(Admission::new(urdf, config)?)
}

/// Checks that everything `admission` admits lies within every arm's joint
/// ranges in `sim`'s model (to 1e-9 rad), so the model's hard limits and
/// [`CellSim::execute`]'s guard never refuse an admitted trajectory.
pub fn check_admission(sim: &CellSim, admission: &Admission) -> Result<(), SetupError> {
    let l = admission.limits();
    for arm in &sim.layout().arms {
        for (joint, &(model_min, model_max)) in arm.limits.iter().enumerate() {
            let (Some(&lo), Some(&hi)) = (l.lower.get(joint), l.upper.get(joint)) else {
                continue;
            };
            if lo < model_min - 1e-9 || hi > model_max + 1e-9 {
                return Err(SetupError::AdmissionBeyondModel {
                    arm: arm.name.clone(),
                    joint,
                    admitted_min: lo,
                    admitted_max: hi,
                    model_min,
                    model_max,
                });
            }
        }
    }
    Ok(())
}
