//! `tma`: the command line of TMA-rs. Parsing and dispatch only: every
//! subcommand's flags and its `run` are in the library (`tma_cli`).
use clap::{Parser, Subcommand};
use tma_cli::{
    bench, experiment, key_cmd, launch_cmd, model_cmd, plan_cmd, render_cmd, run, spy, types,
};

#[derive(Parser)]
#[command(
    name = "tma",
    version,
    about = "Task and Motion Architecture for two KUKA iiwa arms on LCM"
)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Start every process of a cell from a launch file and supervise them.
    Launch(launch_cmd::Args),
    /// Generate artefacts of the cell model (the MJCF).
    Model(model_cmd::ModelArgs),
    /// Print a seeded random scenario, or check a scenario file against the cell.
    Scenario(model_cmd::ScenarioArgs),
    /// Plan a task in process: estimates, task planner, optionally a GMP strategy.
    Plan(plan_cmd::Args),
    /// The paper's Section 4 experiment in process: tables, CSV and figures.
    Experiment(experiment::Args),
    /// Render PNG frames of the cell (offscreen) for a scenario.
    Render(render_cmd::Args),
    /// Run the project's benchmarks and print a table of medians.
    Bench(bench::Args),
    /// List every message type with its LCM fingerprint.
    Types,
    /// Make the cell's key, which signs and checks every command.
    Key(key_cmd::Args),
    /// Watch the bus: channel, type, count, Hz, undecodable.
    Spy(spy::Args),
    /// Launch the cell, run one pick-and-place task, print its summary and a JSON line.
    Run(run::Args),
}

fn main() -> anyhow::Result<()> {
    // Die quietly on a closed pipe (`tma types | head`), as C tools do.
    // SAFETY: restoring the default disposition of one signal at start-up.
    unsafe { libc::signal(libc::SIGPIPE, libc::SIG_DFL) };
    let cli = Cli::parse();
    match cli.command {
        Command::Launch(a) => launch_cmd::run(a),
        Command::Model(a) => model_cmd::run_model(a),
        Command::Scenario(a) => model_cmd::run_scenario(a),
        Command::Plan(a) => plan_cmd::run(a),
        Command::Experiment(a) => experiment::run(a),
        Command::Render(a) => render_cmd::run(a),
        Command::Bench(a) => bench::run(a),
        Command::Types => types::run(),
        Command::Key(a) => key_cmd::run(a),
        Command::Spy(a) => spy::run(a),
        Command::Run(a) => run::run(a),
    }
}
