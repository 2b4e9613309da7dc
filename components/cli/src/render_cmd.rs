//! `tma render`: PNG frames and a contact sheet of the cell (offscreen, headless EGL),
//! the model generated from the cell file and the scenario as the sim bridge builds it.

use std::path::PathBuf;
use tma_cell::scenario::{Scenario, DEFAULT_PIECES};
use tma_cell::Cell;

/// Flags of `tma render`.
#[derive(clap::Args)]
pub struct Args {
    /// Folder with cell.toml and the URDF (the MJCF is generated from them and the scenario)
    #[arg(long, default_value = "models")]
    models: PathBuf,
    /// Seed of a random scenario (ignored with --scenario)
    #[arg(long, default_value_t = 0)]
    seed: u64,
    /// Pieces of a random scenario (ignored with --scenario)
    #[arg(long, default_value_t = DEFAULT_PIECES)]
    pieces: usize,
    /// A scenario file instead of a seeded one
    #[arg(long)]
    scenario: Option<PathBuf>,
    /// Where the PNG frames and sheet.png go
    #[arg(long, default_value = "out/render")]
    out: PathBuf,
}

/// Renders the scenario's first pick-and-place into `--out`.
pub fn run(args: Args) -> anyhow::Result<()> {
    let cell = Cell::load(&args.models)?;
    let scenario = match &args.scenario {
        Some(p) => Scenario::load_checked(&cell, p)?.0,
        None => Scenario::random(&cell, args.pieces, args.seed)?,
    };
    std::fs::create_dir_all(&args.out)?;
    for path in tma_sim_bridge::render::render_scenario(&args.models, &scenario, &args.out)? {
        println!("{}", path.display());
    }
    Ok(())
}
