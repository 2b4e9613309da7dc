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
    /// Generate the MJCF of the cell and a task, the model the sim bridge builds
    Mjcf {
        /// Folder with cell.toml and the URDF
        #[arg(long, default_value = "models")]
        models: PathBuf,
        /// The task: a scenario file (else a random one of --seed and --pieces)
        #[arg(long, conflicts_with_all = ["seed", "pieces"])]
        scenario: Option<PathBuf>,
        /// Seed of the random task [default: 0, the sim bridge's]
        #[arg(long)]
        seed: Option<u64>,
        /// Pieces of the random task [default: 4]
        #[arg(long)]
        pieces: Option<usize>,
        /// Write here instead of standard output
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
        ModelCommand::Mjcf {
            models,
            scenario,
            seed,
            pieces,
            out,
        } => {
            let cell = Cell::load(&models)?;
            let task = mjcf_task(&cell, scenario, seed, pieces)?;
            match out {
                Some(path) => tma_cell::mjcf::write(&cell, &task, &path)?,
                None => print!("{}", tma_cell::mjcf::generate(&cell, &task)),
            }
        }
    }
    Ok(())
}

/// The task of `tma model mjcf`, chosen as `tma-sim-bridge` chooses its own
/// (`--scenario`, else `--seed` and `--pieces` with the bridge's defaults), so
/// the file is the model the bridge builds.
pub fn mjcf_task(
    cell: &Cell,
    scenario: Option<PathBuf>,
    seed: Option<u64>,
    pieces: Option<usize>,
) -> anyhow::Result<Scenario> {
    use tma_sim_bridge::bridge::setup::{self, PieceSource, DEFAULT_SEED};
    let source = match scenario {
        Some(p) => PieceSource::File(p),
        None => PieceSource::Seed {
            seed: seed.unwrap_or(DEFAULT_SEED),
            pieces: pieces.unwrap_or(DEFAULT_PIECES),
        },
    };
    Ok(setup::scenario(cell, &source)?)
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

#[cfg(test)]
mod tests {
    use super::*;
    use tma_sim_bridge::bridge::setup;

    fn models() -> PathBuf {
        PathBuf::from(concat!(env!("CARGO_MANIFEST_DIR"), "/../../models"))
    }

    /// What `tma model mjcf --scenario FILE --out X` writes is the model the
    /// bridge builds from `--scenario FILE`, and MuJoCo 2.2 loads it.
    #[test]
    fn model_mjcf_writes_the_bridges_model_of_the_scenario_and_mujoco_loads_it() {
        let cell = Cell::load(models()).unwrap_or_else(|e| panic!("{e}"));
        let dir = std::env::temp_dir().join(format!("tma-model-mjcf-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap_or_else(|e| panic!("{e}"));
        let file = dir.join("task.json");
        let task = r#"{"pieces":[{"id":"p1","pick":{"x":-0.1,"y":0.0,"yaw":0.2},"place":{"x":-0.2,"y":0.4,"yaw":0.0}},
                               {"id":"p2","pick":{"x":0.1,"y":0.05,"yaw":0.0},"place":{"x":0.2,"y":-0.4,"yaw":0.0}}]}"#;
        std::fs::write(&file, task).unwrap_or_else(|e| panic!("{e}"));
        let out = dir.join("cell.xml");
        let args = ModelArgs {
            what: ModelCommand::Mjcf {
                models: models(),
                scenario: Some(file.clone()),
                seed: None,
                pieces: None,
                out: Some(out.clone()),
            },
        };
        run_model(args).unwrap_or_else(|e| panic!("{e}"));
        let written = std::fs::read_to_string(&out).unwrap_or_default();
        let bridge_task = setup::scenario(&cell, &setup::PieceSource::File(file));
        let _ = std::fs::remove_dir_all(&dir);
        let bridge_task = bridge_task.unwrap_or_else(|e| panic!("{e}"));
        assert_eq!(written, tma_cell::mjcf::generate(&cell, &bridge_task));
        let model = tma_sim_bridge::mujoco::Model::from_xml_str(&written)
            .unwrap_or_else(|e| panic!("MuJoCo 2.2 loads it: {e}"));
        let specs = [
            tma_sim_bridge::physics::ArmSpec::standard("left"),
            tma_sim_bridge::physics::ArmSpec::standard("right"),
        ];
        let sim = tma_sim_bridge::physics::CellSim::new(model, &specs, Default::default())
            .unwrap_or_else(|e| panic!("{e}"));
        let names: Vec<&str> = sim
            .layout()
            .pieces
            .iter()
            .map(|p| p.name.as_str())
            .collect();
        assert_eq!(names, ["piece_p1", "piece_p2"]);
    }

    #[test]
    fn the_default_task_is_the_bridges_default() {
        let cell = Cell::load(models()).unwrap_or_else(|e| panic!("{e}"));
        let ours = mjcf_task(&cell, None, None, None).unwrap_or_else(|e| panic!("{e}"));
        let source = setup::PieceSource::Seed {
            seed: setup::DEFAULT_SEED,
            pieces: DEFAULT_PIECES,
        };
        let theirs = setup::scenario(&cell, &source).unwrap_or_else(|e| panic!("{e}"));
        assert_eq!(ours, theirs);
        assert_eq!(ours.pieces.len(), 4);
        let eight = mjcf_task(&cell, None, Some(3), Some(8)).unwrap_or_else(|e| panic!("{e}"));
        assert_eq!(eight.pieces.len(), 8);
    }
}
