//! The library behind the `tma` command line, so tests drive the same code.
#![warn(missing_docs)]

pub mod launch;
pub mod run_cmd_cell;
pub mod run_cmd_report;
pub mod run_cmd_task;
pub mod run_cmd_watch;
