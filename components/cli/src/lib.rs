//! The library behind the `tma` command line, so tests drive the same code.
//!
//! The split: this library holds every module, each subcommand's flags
//! (`Args`) and its `run`; `main.rs` only parses the command line and
//! dispatches to them. What lives where:
//!
//! * one file per subcommand: [`bench`](mod@bench), [`launch_cmd`], [`model_cmd`]
//!   (`tma model` and `tma scenario`), [`plan_cmd`], [`render_cmd`], [`spy`],
//!   [`types`];
//! * [`run`]: `tma run`, the command and its driver (launch or attach, wait
//!   for readiness, send the task, watch the bus, report);
//! * [`experiment`]: `tma experiment`, the command and its parts
//!   (configurations, tables, figures, statistics, MuJoCo in process);
//! * `pipeline`: the cell's planning chain in one process, behind `tma plan`
//!   and `tma experiment`;
//! * shared by several subcommands: [`launch`] (the launch file and the
//!   process supervisor), [`cell_ready`] (readiness from heartbeats) and
//!   [`cell_judge`] (how `CELL_STATE` is judged: contacts and placement).
#![warn(missing_docs)]

pub mod bench;
pub mod cell_judge;
pub mod cell_ready;
pub mod experiment;
pub mod key_cmd;
pub mod launch;
pub mod launch_cmd;
pub mod model_cmd;
pub mod pipeline;
pub mod plan_cmd;
pub mod render_cmd;
pub mod run;
pub mod spy;
pub mod types;
