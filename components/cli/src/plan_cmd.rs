//! `tma plan`: the task planner (and optionally the GMP's strategy) in
//! process on a scenario file or a seeded random scenario.

use crate::pipeline::report::{human, serde_name};
use crate::pipeline::{run as run_pipeline, PipelineOptions};
use anyhow::bail;
use std::path::{Path, PathBuf};
use std::sync::Arc;
use tma_cell::error::{CellError, ProblemKind};
use tma_cell::scenario::{Scenario, DEFAULT_PIECES};
use tma_cell::Cell;
use tma_global_motion_planner::{SafePointSearch, Strategy};
use tma_task_planner::{Algorithm, BalanceRule, Objective};

/// Every algorithm, in the order of the command line's help.
pub const ALGORITHMS: [Algorithm; 6] = [
    Algorithm::Bilp,
    Algorithm::RBilp,
    Algorithm::CrBilp,
    Algorithm::Bseq,
    Algorithm::Wseq,
    Algorithm::Rseq,
];

/// `bilp`, `r-bilp`, … to an [`Algorithm`].
pub fn parse_algorithm(s: &str) -> Result<Algorithm, String> {
    ALGORITHMS
        .into_iter()
        .find(|a| serde_name(a) == s)
        .ok_or_else(|| {
            format!("unknown algorithm `{s}` (expected bilp, r-bilp, cr-bilp, bseq, wseq or rseq)")
        })
}

/// `total`, `makespan` or `async` to an [`Objective`].
pub fn parse_objective(s: &str) -> Result<Objective, String> {
    [Objective::Total, Objective::Makespan, Objective::Async]
        .into_iter()
        .find(|o| serde_name(o) == s)
        .ok_or_else(|| format!("unknown objective `{s}` (expected total, makespan or async)"))
}

/// `auto`, `tightest`, `off` or `strict` to a [`BalanceRule`] (the task
/// planner's balance constraint; `auto` is the paper's ⌈p/K⌉ cap).
pub fn parse_balance(s: &str) -> Result<BalanceRule, String> {
    [
        BalanceRule::Auto,
        BalanceRule::Tightest,
        BalanceRule::Off,
        BalanceRule::Strict,
    ]
    .into_iter()
    .find(|b| serde_name(b) == s)
    .ok_or_else(|| format!("unknown balance `{s}` (expected auto, tightest, off or strict)"))
}

/// Flags of `tma plan`.
#[derive(clap::Args)]
pub struct Args {
    /// Folder with cell.toml and the URDF
    #[arg(long, default_value = "models")]
    models: PathBuf,
    /// A scenario JSON file
    #[arg(long, conflicts_with = "seed")]
    scenario: Option<PathBuf>,
    /// Seed of a random scenario (the default when no --scenario: 0)
    #[arg(long)]
    seed: Option<u64>,
    /// Pieces of a random scenario
    #[arg(long, default_value_t = DEFAULT_PIECES, conflicts_with = "scenario")]
    pieces: usize,
    /// bilp, r-bilp, cr-bilp, bseq, wseq or rseq
    #[arg(long, value_parser = parse_algorithm)]
    algorithm: Algorithm,
    /// total (the paper's), makespan (round-synchronised) or async (the
    /// longer arm's own total)
    #[arg(long, default_value = "total", value_parser = parse_objective)]
    objective: Objective,
    /// The balance constraint: auto (⌈p/K⌉ per arm, dropped when reachability
    /// forbids it), tightest, off (no cap) or strict
    #[arg(long, default_value = "auto", value_parser = parse_balance)]
    balance: BalanceRule,
    /// Also plan the execution: sequential, hybrid, parallel, coordinated or
    /// async
    #[arg(long)]
    strategy: Option<Strategy>,
    /// The hybrid strategy's safe-point search: linear, binary or exponential
    #[arg(long, default_value = "binary")]
    safe_point: SafePointSearch,
    /// RSEQ's seed
    #[arg(long, default_value_t = 0)]
    rseq_seed: u64,
    /// Verify the sequence's simultaneous execution (CR-BILP and --strategy always do)
    #[arg(long)]
    check: bool,
    /// Print one JSON object instead of the summary
    #[arg(long)]
    json: bool,
}

/// The scenario of the flags. A task with problems is an error naming every
/// one ([`Scenario::check`]), except that BILP (which ignores reachability
/// and flags its result) accepts pieces no arm can handle.
fn scenario(cell: &Cell, args: &Args) -> anyhow::Result<Scenario> {
    let Some(path) = &args.scenario else {
        return Ok(Scenario::random(cell, args.pieces, args.seed.unwrap_or(0))?);
    };
    let s = Scenario::load(path)?;
    match s.check(cell, path) {
        Ok(_) => Ok(s),
        Err(CellError::InvalidTask { problems, .. })
            if args.algorithm == Algorithm::Bilp
                && problems.iter().all(|p| p.kind == ProblemKind::Unreachable) =>
        {
            Ok(s)
        }
        Err(e) => Err(e.into()),
    }
}

/// Runs `tma plan`.
pub fn run(args: Args) -> anyhow::Result<()> {
    let cell = Arc::new(Cell::load(Path::new(&args.models))?);
    let scenario = scenario(&cell, &args)?;
    let options = PipelineOptions {
        algorithm: args.algorithm,
        objective: args.objective,
        balance: args.balance,
        strategy: args.strategy,
        safe_point: args.safe_point,
        seed: args.rseq_seed,
        check: args.check,
    };
    let report = run_pipeline(cell, &scenario, &options)?;
    if args.json {
        println!("{}", serde_json::to_string_pretty(&report)?);
    } else {
        print!("{}", human(&report));
    }
    if let Some(e) = &report.error {
        bail!("{e}");
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use clap::Parser;

    #[derive(Parser)]
    struct Cli {
        #[command(flatten)]
        args: Args,
    }

    #[test]
    fn pieces_are_parsed_and_exclude_a_scenario() {
        let parse = |a: &[&str]| {
            Cli::try_parse_from([&["tma", "--algorithm", "r-bilp"], a].concat()).map(|c| c.args)
        };
        assert_eq!(parse(&[]).map(|a| a.pieces).ok(), Some(DEFAULT_PIECES));
        assert_eq!(parse(&["--pieces", "12"]).map(|a| a.pieces).ok(), Some(12));
        assert!(parse(&["--pieces", "12", "--scenario", "t.json"]).is_err());
    }
}
