//! `tma model mjcf` and `tma scenario`: artefacts generated from the one cell description.

use std::path::PathBuf;
use tma_cell::scenario::{Scenario, DEFAULT_PIECES};
use tma_cell::Cell;

/// Flags of `tma model`.
#[derive(clap::Args)]
pub struct ModelArgs {
    #[command(subcommand)]
    what: ModelCommand,
}

#[derive(clap::Subcommand)]
enum ModelCommand {
    /// Generate the MJCF of the whole cell from the URDF and the cell file
    Mjcf {
        /// Folder with cell.toml and the URDF
        #[arg(long, default_value = "models")]
        models: PathBuf,
        /// Write here instead of standard output (models/cell.xml is the committed one)
        #[arg(long)]
        out: Option<PathBuf>,
    },
}

/// Flags of `tma scenario`.
#[derive(clap::Args)]
pub struct ScenarioArgs {
    /// Folder with cell.toml and the URDF
    #[arg(long, default_value = "models")]
    models: PathBuf,
    /// Seed of the random configuration
    #[arg(long, default_value_t = 0)]
    seed: u64,
    /// Number of pieces
    #[arg(long, default_value_t = DEFAULT_PIECES)]
    pieces: usize,
    /// Check this scenario file against the cell instead of generating one
    #[arg(long)]
    check: Option<PathBuf>,
}

/// Runs `tma model …`.
pub fn run_model(args: ModelArgs) -> anyhow::Result<()> {
    match args.what {
        ModelCommand::Mjcf { models, out } => {
            let cell = Cell::load(&models)?;
            match out {
                Some(path) => tma_cell::mjcf::write(&cell, &path)?,
                None => print!("{}", tma_cell::mjcf::generate(&cell)),
            }
        }
    }
    Ok(())
}

/// Runs `tma scenario`: prints a seeded random scenario as JSON, or checks a file.
pub fn run_scenario(args: ScenarioArgs) -> anyhow::Result<()> {
    let cell = Cell::load(&args.models)?;
    let scenario = match &args.check {
        Some(path) => Scenario::load_checked(&cell, path)?.0,
        None => Scenario::random(&cell, args.pieces, args.seed)?,
    };
    println!("{}", scenario.to_json());
    Ok(())
}
