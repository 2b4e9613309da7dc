//! [`render_scenario`]: the picture a user wants first — a scenario's cell and one pick-and-place, as PNGs.

use std::path::{Path, PathBuf};

use tma_cell::scenario::Scenario;

use super::error::RenderError;
use super::image::contact_sheet;
use super::renderer::{Camera, Renderer};
use crate::bridge::setup::{build, SetupError};
use crate::physics::{ArmTrajectory, GripperCommand, PhysicsError};

/// Why a scenario could not be rendered.
#[derive(Debug, thiserror::Error)]
pub enum RenderScenarioError {
    /// The cell or the scenario did not load.
    #[error(transparent)]
    Setup(#[from] SetupError),
    /// The offscreen renderer failed (no EGL, …) or a file could not be written.
    #[error(transparent)]
    Render(#[from] RenderError),
    /// The simulation failed.
    #[error(transparent)]
    Physics(#[from] PhysicsError),
    /// The scenario has no pieces, or no arm can pick and place any of them.
    #[error("nothing to pick and place: {0}")]
    NoRound(String),
    /// The output directory could not be made.
    #[error("cannot create {path}: {source}")]
    Io {
        /// The directory.
        path: String,
        /// Why.
        source: std::io::Error,
    },
}

/// Frames of the round in [`render_scenario`] (plus the start).
pub const FRAMES: usize = 12;

/// Renders `scenario` in the cell of `models/` into `out_dir`: `frame_000.png`
/// (the pieces where the scenario puts them), then frames of the first
/// scenario piece's pick-and-place by the first arm that reaches it
/// (`tma_cell`'s reference round: home → pick → slot → home), evenly spaced in
/// time, and `sheet.png`, all frames 4 to a row. 480 × 360 pixels each,
/// headless (EGL, Mesa surfaceless). Returns the files written.
pub fn render_scenario(
    models: &Path,
    scenario: &Scenario,
    out_dir: &Path,
) -> Result<Vec<PathBuf>, RenderScenarioError> {
    let (cell, mut sim, _) = build(models, scenario)?;
    let first = scenario
        .pieces
        .first()
        .ok_or_else(|| RenderScenarioError::NoRound("the scenario has no pieces".into()))?;
    let (k, round) = cell
        .arms
        .iter()
        .enumerate()
        .find_map(|(k, arm)| Some((k, cell.simple_round(arm, &first.pick, &first.place).ok()?)))
        .ok_or_else(|| {
            RenderScenarioError::NoRound(format!("no arm picks and places piece {:?}", first.id))
        })?;
    sim.execute(k, ArmTrajectory::from(&round.trajectory), 0.0, 1)?;
    let mut r = Renderer::new(sim.model(), 480, 360)?;
    r.camera = Camera {
        lookat: [0.0, 0.0, 0.3],
        distance: 2.4,
        azimuth: 90.0,
        elevation: -35.0,
    };
    std::fs::create_dir_all(out_dir).map_err(|source| RenderScenarioError::Io {
        path: out_dir.display().to_string(),
        source,
    })?;
    let end = round.trajectory.end_time() + 0.5;
    let (mut grasped, mut released) = (false, false);
    let (mut images, mut files) = (Vec::new(), Vec::new());
    for i in 0..=FRAMES {
        let t = end * i as f64 / FRAMES as f64;
        while sim.time() < t {
            if !grasped && sim.time() >= round.carrying.0 {
                sim.gripper(k, GripperCommand::Close)?;
                grasped = true;
            }
            if !released && sim.time() >= round.carrying.1 {
                sim.gripper(k, GripperCommand::Open)?;
                released = true;
            }
            sim.step()?;
        }
        let (model, data) = sim.model_and_data_mut();
        let img = r.render(model, data)?;
        let f = out_dir.join(format!("frame_{i:03}.png"));
        img.write_png(&f)?;
        files.push(f);
        images.push(img);
    }
    if let Some(sheet) = contact_sheet(&images, 4) {
        let f = out_dir.join("sheet.png");
        sheet.write_png(&f)?;
        files.push(f);
    }
    Ok(files)
}
