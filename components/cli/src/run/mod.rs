//! `tma run`: the main job — launch the cell (or attach to one), send one
//! pick-and-place task, follow it on the bus, print a summary and, as the last
//! line on stdout, one JSON object. Exit status 1 when the task did not finish.
//!
//! This file is the command ([`Args`], [`run`]); the driver is in:
//!
//! * [`task`]: the `TMA_TASK_REQUEST` sent, and the command line's names of
//!   its enumerations;
//! * [`cell`]: launch or attach, wait for readiness, send the task, follow
//!   it to the end, stop what was started;
//! * [`watch`] (tests in `watch_tests.rs`): what the bus says about the task,
//!   without I/O;
//! * [`report`]: the summary and the JSON line.

pub mod cell;
pub mod report;
pub mod task;
pub mod watch;

use crate::cell_judge::targets;
use crate::launch::{expected_names, LaunchFile};
use crate::run::cell::{prepare, run as run_task, RunConfig};
use crate::run::task::{task_request, TaskChoice};
use crate::run::watch::Watch;
use anyhow::Context;
use std::path::PathBuf;
use std::sync::atomic::AtomicBool;
use std::sync::Arc;
use std::time::Duration;
use tma_bus::runtime::now_utime;
use tma_cell::scenario::{Scenario, DEFAULT_PIECES};
use tma_cell::Cell;

/// Flags of `tma run`.
#[derive(clap::Args)]
pub struct Args {
    /// The launch file naming the cell's processes
    #[arg(long, default_value = "launch/cell.toml")]
    launch: PathBuf,
    /// Override the file's bridge: sim or hw
    #[arg(long)]
    bridge: Option<String>,
    /// Override the file's LCM URL
    #[arg(long)]
    lcm_url: Option<String>,
    /// Seed of the random task (and of RSEQ)
    #[arg(long, default_value_t = 0)]
    seed: u64,
    /// A scenario JSON file instead of a seeded task
    #[arg(long, conflicts_with = "pieces")]
    scenario: Option<PathBuf>,
    /// Pieces of the seeded task
    #[arg(long, default_value_t = DEFAULT_PIECES)]
    pieces: usize,
    /// bilp, r-bilp, cr-bilp, bseq, wseq or rseq
    #[arg(long, default_value = "cr-bilp")]
    algorithm: String,
    /// sequential, hybrid, parallel, coordinated or async
    #[arg(long, default_value = "coordinated")]
    strategy: String,
    /// The hybrid strategy's safe-point search: binary, linear or exponential
    #[arg(long, default_value = "binary")]
    safe_point: String,
    /// default, time, distance, makespan or async
    #[arg(long, default_value = "default")]
    objective: String,
    /// The task planner's balance constraint: auto (⌈p/K⌉ per arm, dropped when
    /// reachability forbids it), off (no cap) or strict
    #[arg(long, default_value = "auto")]
    balance: String,
    /// The sim bridge's speed: max, or simulated seconds per wall second (1.0 = real time)
    #[arg(long, default_value = "max")]
    speed: String,
    /// Seconds the task may take from the request to done
    #[arg(long, default_value_t = 600.0)]
    timeout_s: f64,
    /// Seconds the processes may take to come up: every one alive, every `ready = true` one (the bridges) ready
    #[arg(long, default_value_t = 60.0)]
    ready_timeout_s: f64,
    /// Use a cell already running on the URL (`tma launch`) instead of launching one
    #[arg(long)]
    attach: bool,
    /// Folder with cell.toml and the URDF (for the task's pieces)
    #[arg(long, default_value = "models")]
    models: PathBuf,
    /// File of the cell's key, which signs the task request and which the
    /// launched processes are given (made there if missing, unless
    /// `--attach`) [default: $TMA_KEY_FILE, else ~/.config/tma/cell.key]
    #[arg(long)]
    key_file: Option<PathBuf>,
}

fn seconds(flag: &str, s: f64) -> anyhow::Result<Duration> {
    if s.is_finite() && s > 0.0 {
        Ok(Duration::from_secs_f64(s))
    } else {
        anyhow::bail!("{flag}: expected a positive number of seconds, got {s}")
    }
}

fn check_speed(s: &str) -> anyhow::Result<()> {
    match s.parse::<f64>() {
        _ if s == "max" => Ok(()),
        Ok(f) if f.is_finite() && f > 0.0 => Ok(()),
        _ => anyhow::bail!("--speed: expected max or a positive factor such as 1.0, got {s:?}"),
    }
}

/// The cell's key from `flag` (else the default path), made there if it is
/// missing and `make` (a cell `tma run` launches itself); the processes it
/// starts read the same file (`TMA_KEY_FILE`).
pub fn cell_key(flag: Option<&std::path::Path>, make: bool) -> anyhow::Result<tma_auth::Key> {
    let path = tma_auth::key_path(flag);
    let key = match tma_auth::Key::load(&path) {
        Err(tma_auth::KeyError::Missing { .. }) if make => {
            let k = tma_auth::Key::write_new(&path, false)?;
            eprintln!(
                "tma: made a new cell key at {} (copy it to every machine of the cell)",
                path.display()
            );
            k
        }
        r => r?,
    };
    // Children inherit it; nothing else runs yet, so setting it is safe.
    std::env::set_var("TMA_KEY_FILE", &path);
    Ok(key)
}

/// Runs the task; the process exits 1 when it did not finish.
pub fn run(args: Args) -> anyhow::Result<()> {
    tma_bus::runtime::init_logging("warn");
    let choice = TaskChoice::parse(
        &args.algorithm,
        &args.strategy,
        &args.safe_point,
        &args.objective,
        &args.balance,
        args.seed,
    )
    .map_err(anyhow::Error::msg)?;
    check_speed(&args.speed)?;
    let timeout = seconds("--timeout-s", args.timeout_s)?;
    let ready_timeout = seconds("--ready-timeout-s", args.ready_timeout_s)?;
    let file = LaunchFile::load(&args.launch)?;
    let bridge = args.bridge.clone().unwrap_or_else(|| file.bridge.clone());
    if bridge != "sim" && bridge != "hw" {
        anyhow::bail!("--bridge: expected sim or hw, got {bridge:?}");
    }
    let url = args
        .lcm_url
        .clone()
        .or(file.lcm_url.clone())
        .unwrap_or_else(tma_bus::url_from_env);
    let cell =
        Cell::load(&args.models).with_context(|| format!("--models {}", args.models.display()))?;
    let scenario = match &args.scenario {
        Some(p) => Scenario::load_checked(&cell, p)?.0,
        None => Scenario::random(&cell, args.pieces, args.seed)?,
    };
    let request_id = now_utime();
    let request = task_request(&cell, &scenario, request_id, &choice, now_utime());
    let watch = Watch::new(request.clone(), targets(&cell, &scenario));

    let specs = file.selected(&bridge);
    let key = cell_key(args.key_file.as_deref(), !args.attach)?;
    let task_planner = specs
        .iter()
        .find(|p| p.bin.ends_with("tma-task-planner"))
        .map_or_else(
            || tma_auth::TASK_PLANNER_NAME.to_string(),
            |p| p.name.clone(),
        );
    let (expect, ready) = expected_names(&specs);
    let scenario_file =
        std::env::temp_dir().join(format!("tma-run-{}-{request_id}.json", std::process::id()));
    let launch = if args.attach {
        Vec::new()
    } else {
        std::fs::write(&scenario_file, scenario.to_json()).with_context(|| {
            format!("writing the task's scenario to {}", scenario_file.display())
        })?;
        prepare(specs, &args.speed, &scenario_file, &args.models)
    };
    let config = RunConfig {
        launch,
        expect,
        ready,
        url,
        sim: bridge == "sim",
        ready_timeout,
        timeout,
        signer: tma_auth::Signer::new(key, "tma-run"),
        task_planner,
    };

    let stop = Arc::new(AtomicBool::new(false));
    for sig in [signal_hook::consts::SIGINT, signal_hook::consts::SIGTERM] {
        // A second Ctrl-C exits at once.
        signal_hook::flag::register_conditional_shutdown(sig, 130, stop.clone())?;
        signal_hook::flag::register(sig, stop.clone())?;
    }
    eprintln!(
        "tma run: {} pieces, {} + {}, seed {}, bridge {bridge} at speed {}",
        scenario.pieces.len(),
        args.algorithm,
        args.strategy,
        args.seed,
        args.speed
    );
    let result = run_task(&config, request, watch, &stop, &mut |line| {
        eprintln!("tma run: {line}")
    });
    let _ = std::fs::remove_file(&scenario_file);
    let report = result?;
    print!("{}", report.human());
    println!("{}", report.json());
    if report.state != "done" {
        eprintln!(
            "tma run: {}: {}",
            report.state,
            report.error.as_deref().unwrap_or("task not done")
        );
        std::process::exit(1);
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
        let parse = |a: &[&str]| Cli::try_parse_from([&["tma"], a].concat()).map(|c| c.args);
        assert_eq!(parse(&[]).map(|a| a.pieces).ok(), Some(DEFAULT_PIECES));
        assert_eq!(parse(&["--pieces", "8"]).map(|a| a.pieces).ok(), Some(8));
        assert!(parse(&["--pieces", "eight"]).is_err());
        assert!(parse(&["--pieces", "8", "--scenario", "t.json"]).is_err());
    }

    #[test]
    fn a_seeded_task_of_eight_pieces_is_a_request_of_eight() {
        let cell = Cell::load(concat!(env!("CARGO_MANIFEST_DIR"), "/../../models"));
        let Ok(cell) = cell else {
            panic!("{:?}", cell.err())
        };
        let sc = Scenario::random(&cell, 8, 0);
        let Ok(sc) = sc else { panic!("{sc:?}") };
        let choice = TaskChoice::parse("r-bilp", "coordinated", "binary", "default", "auto", 0);
        let Ok(choice) = choice else {
            panic!("{choice:?}")
        };
        let req = task_request(&cell, &sc, 1, &choice, 0);
        assert_eq!(req.num_pieces, 8);
        assert_eq!(req.pieces[7].name, "p8");
    }
}
