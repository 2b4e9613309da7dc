//! The library behind the `tma` command line, so tests drive the same code.
#![warn(missing_docs)]

pub mod cell_judge;
pub mod cell_ready;
pub mod experiment;
pub mod experiment_figures;
pub mod experiment_mujoco;
pub mod experiment_run;
pub mod experiment_stats;
pub mod experiment_tables;
pub mod launch;
pub mod pipeline;
pub mod pipeline_report;
pub mod run_cmd_cell;
pub mod run_cmd_report;
pub mod run_cmd_task;
pub mod run_cmd_watch;
