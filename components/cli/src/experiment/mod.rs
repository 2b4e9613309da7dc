//! `tma experiment`: the paper's Section 4 on our cell, in process. Seeded
//! random configurations run in parallel (rayon), each through every
//! algorithm variant and strategy, with `--mujoco` every plan also in the
//! physics; the results go to `DIR/results.csv`, `DIR/tables.md` and
//! `DIR/figures/`.
//!
//! This file is the command ([`Args`], [`run`]) and the whole experiment
//! ([`execute`]); its parts:
//!
//! * [`configuration`]: one configuration, every variant and strategy on
//!   it, and its CSV rows;
//! * [`mujoco`]: one execution plan run in MuJoCo in process, judged as
//!   `tma run` judges it (tested end to end in `mujoco_tests.rs`);
//! * [`tables`](mod@tables): `tables.md`; [`figures`]: the box plots (SVG, PNG);
//!   [`stats`]: means, quantiles, the Wilcoxon signed-rank test.

pub mod configuration;
pub mod figures;
pub mod mujoco;
pub mod mujoco_bench;
pub mod safe_point_study;
pub mod space;
pub mod stats;
pub mod tables;
pub mod tables_async;
pub mod tables_execution;

use crate::experiment::configuration::{csv_rows, run_config, ConfigResult, CSV_HEADER, VARIANTS};
use crate::experiment::figures::{box_plot_svg, write_png};
use crate::experiment::tables::{skipped_note, tables};
use anyhow::Context;
use indicatif::{ProgressBar, ProgressStyle};
use rayon::prelude::*;
use std::path::{Path, PathBuf};
use std::sync::Arc;
use std::time::Instant;
use tma_cell::Cell;
use tma_global_motion_planner::{SafePointSearch, Strategy};
use tma_task_planner::BalanceRule;

/// What one experiment does.
#[derive(Clone, Debug)]
pub struct ExperimentOptions {
    /// Folder with cell.toml and the URDF.
    pub models: PathBuf,
    /// Configurations.
    pub configs: usize,
    /// Seed of configuration 0; configuration i uses `seed + i`.
    pub seed: u64,
    /// Pieces per configuration.
    pub pieces: usize,
    /// The hybrid strategy's safe-point search.
    pub safe_point: SafePointSearch,
    /// The task planner's balance constraint (every algorithm's space).
    pub balance: BalanceRule,
    /// The strategies executed (none: sequences and collision checks only).
    pub strategies: Vec<Strategy>,
    /// Where the results go.
    pub out: PathBuf,
    /// Show a progress bar on standard error.
    pub progress: bool,
    /// Also run every plan in MuJoCo ([`mujoco`]).
    pub mujoco: bool,
}

/// What the run took and what it wrote.
#[derive(Clone, Debug)]
pub struct ExperimentSummary {
    /// Wall time of the configurations, s.
    pub wall_s: f64,
    /// Configurations that could not be set up.
    pub failed: usize,
    /// Why BSEQ and WSEQ were skipped in some configurations (beyond the
    /// enumeration limit), as `tables.md` says it; `None` when they were not.
    pub skipped: Option<String>,
    /// Wall time of every plan run in MuJoCo, s (empty without `mujoco`).
    pub mujoco_wall_s: Vec<f64>,
    /// Files written.
    pub files: Vec<PathBuf>,
}

fn write(path: &Path, text: &str, files: &mut Vec<PathBuf>) -> anyhow::Result<()> {
    std::fs::write(path, text).with_context(|| format!("writing {}", path.display()))?;
    files.push(path.to_path_buf());
    Ok(())
}

/// The figure number of a strategy (the paper's 7–9; 10 and 11 are ours).
fn figure_number(s: Strategy) -> usize {
    match s {
        Strategy::Sequential => 7,
        Strategy::Hybrid => 8,
        Strategy::Parallel => 9,
        Strategy::Coordinated => 10,
        Strategy::Async => 11,
    }
}

/// Runs the experiment and writes its files.
pub fn execute(o: &ExperimentOptions) -> anyhow::Result<ExperimentSummary> {
    let cell = Arc::new(Cell::load(&o.models)?);
    let figures = o.out.join("figures");
    std::fs::create_dir_all(&figures).with_context(|| format!("creating {}", figures.display()))?;
    let strategies = &o.strategies;
    let bar = if o.progress {
        ProgressBar::new(o.configs as u64)
    } else {
        ProgressBar::hidden()
    };
    bar.set_style(
        ProgressStyle::with_template(
            "{elapsed_precise} [{bar:40}] {pos}/{len} configurations, ETA {eta}",
        )
        .unwrap_or_else(|_| ProgressStyle::default_bar()),
    );
    let t = Instant::now();
    let results: Vec<ConfigResult> = (0..o.configs)
        .into_par_iter()
        .map(|i| {
            let r = run_config(
                &cell,
                i,
                o.seed + i as u64,
                o.pieces,
                strategies,
                o.safe_point,
                o.balance,
                o.mujoco.then_some(o.models.as_path()),
            );
            bar.inc(1);
            r
        })
        .collect();
    bar.finish_and_clear();
    let wall_s = t.elapsed().as_secs_f64();
    let mut files = Vec::new();
    let mut csv = String::from(CSV_HEADER);
    csv.push('\n');
    for r in &results {
        for row in csv_rows(r, o.balance) {
            csv.push_str(&row);
            csv.push('\n');
        }
    }
    write(&o.out.join("results.csv"), &csv, &mut files)?;
    let balance = crate::pipeline::report::serde_name(&o.balance);
    let header = format!(
        "{} configurations of {} pieces, seeds {}..{}, cell `{}`, safe point {}, balance {balance}; {:.1} s wall on {} thread(s).",
        o.configs,
        o.pieces,
        o.seed,
        o.seed + o.configs as u64,
        o.models.display(),
        o.safe_point.name(),
        wall_s,
        rayon::current_num_threads()
    );
    write(
        &o.out.join("tables.md"),
        &tables(&results, strategies, o.mujoco, o.balance, &header),
        &mut files,
    )?;
    for &s in strategies {
        let series: Vec<(String, Vec<f64>)> = VARIANTS
            .iter()
            .enumerate()
            .map(|(v, (label, ..))| {
                let xs = results
                    .iter()
                    .filter_map(|c| c.runs.get(v))
                    .flat_map(|r| r.executions.iter().filter(|e| e.strategy == s))
                    .map(|e| e.makespan_s)
                    .filter(|x| x.is_finite())
                    .collect();
                (label.to_string(), xs)
            })
            .collect();
        let n = figure_number(s);
        let title = format!(
            "Figure {n}: executed total time per algorithm, {} strategy",
            s.name()
        );
        let svg = box_plot_svg(&title, "total time, s", &series);
        let stem = figures.join(format!("figure{n}_{}", s.name()));
        write(&stem.with_extension("svg"), &svg, &mut files)?;
        let png = stem.with_extension("png");
        write_png(&svg, &png)?;
        files.push(png);
    }
    Ok(ExperimentSummary {
        wall_s,
        failed: results.iter().filter(|c| c.error.is_some()).count(),
        skipped: skipped_note(&results),
        mujoco_wall_s: results
            .iter()
            .flat_map(|c| c.mujoco_wall_s.clone())
            .collect(),
        files,
    })
}

/// Flags of `tma experiment`.
#[derive(clap::Args)]
pub struct Args {
    /// Folder with cell.toml and the URDF
    #[arg(long, default_value = "models")]
    models: PathBuf,
    /// Number of random configurations
    #[arg(long, default_value_t = 1000)]
    configs: usize,
    /// Seed of the first configuration (configuration i: seed + i)
    #[arg(long, default_value_t = 0)]
    seed: u64,
    /// Pieces per configuration
    #[arg(long, default_value_t = tma_cell::scenario::DEFAULT_PIECES)]
    pieces: usize,
    /// The hybrid strategy's safe-point search: linear, binary or exponential
    #[arg(long, default_value = "binary")]
    safe_point: SafePointSearch,
    /// The task planner's balance constraint: off (no cap: the space closest
    /// to the paper's 24–96 sequences per configuration), auto (⌈p/K⌉ per
    /// arm, dropped when reachability forbids it), tightest or strict
    #[arg(long, default_value = "off", value_parser = crate::plan_cmd::parse_balance)]
    balance: BalanceRule,
    /// Strategies to execute, comma-separated; `none` for sequences and collision checks only
    #[arg(long, value_delimiter = ',', default_value = "sequential,hybrid,parallel,coordinated,async", value_parser = parse_strategy)]
    strategies: Vec<Option<Strategy>>,
    /// Output folder (results.csv, tables.md, figures/)
    #[arg(long)]
    out: PathBuf,
    /// Also execute every plan in MuJoCo (in process: the GMP's dispatch into the
    /// sim bridge library); results.csv and tables.md add executed times,
    /// arm–arm contacts and placement success
    #[arg(long)]
    mujoco: bool,
}

/// A strategy name, or `none`.
fn parse_strategy(s: &str) -> Result<Option<Strategy>, String> {
    match s {
        "none" => Ok(None),
        s => s.parse().map(Some),
    }
}

/// Runs `tma experiment` and prints where the results are.
pub fn run(args: Args) -> anyhow::Result<()> {
    let summary = execute(&ExperimentOptions {
        models: args.models,
        configs: args.configs,
        seed: args.seed,
        pieces: args.pieces,
        safe_point: args.safe_point,
        balance: args.balance,
        strategies: args.strategies.into_iter().flatten().collect(),
        out: args.out,
        progress: true,
        mujoco: args.mujoco,
    })?;
    println!(
        "{} configurations in {:.1} s ({} could not be set up)",
        args.configs, summary.wall_s, summary.failed
    );
    if let Some(note) = &summary.skipped {
        println!("{}", note.replace("**", ""));
    }
    if args.mujoco {
        let mut w = summary.mujoco_wall_s.clone();
        w.sort_by(f64::total_cmp);
        println!(
            "{} plans run in MuJoCo, wall per plan median {:.2} s",
            w.len(),
            crate::experiment::stats::quantile(&w, 0.5)
        );
    }
    for f in &summary.files {
        println!("{}", f.display());
    }
    Ok(())
}

#[cfg(test)]
mod args_tests {
    use super::*;
    use clap::Parser;

    #[derive(Parser)]
    struct Cli {
        #[command(flatten)]
        args: Args,
    }

    #[test]
    fn pieces_are_parsed_with_the_four_piece_default() {
        let parse =
            |a: &[&str]| Cli::try_parse_from([&["tma", "--out", "x"], a].concat()).map(|c| c.args);
        assert_eq!(
            parse(&[]).map(|a| a.pieces).ok(),
            Some(tma_cell::scenario::DEFAULT_PIECES)
        );
        assert_eq!(parse(&["--pieces", "6"]).map(|a| a.pieces).ok(), Some(6));
        assert!(parse(&["--pieces", "-1"]).is_err());
    }
}

/// `--mujoco` end to end: the experiment's rows and one plan in MuJoCo. Part
/// of this file, above both the configurations and the physics they use.
#[cfg(test)]
#[path = "mujoco_tests.rs"]
mod mujoco_tests;
