//! The multi-process test harness.
//!
//! * [`unique_url`]: an LCM udpm URL of its own per test (random multicast
//!   group and port), so tests run in parallel without crosstalk.
//! * [`Processes`]: spawns the built `tma-…` binaries on that URL with their
//!   output in a log folder, and kills every child on drop (also when the test
//!   fails; children also die with the test process via `PR_SET_PDEATHSIG`).
//! * [`Recorder`]: records every message on the URL in a background thread,
//!   and waits for heartbeats or any message a test expects.
//! * [`launched`]: a cell from `tma launch` (a variant of `launch/cell.toml`)
//!   and tasks sent to it with `tma run --attach`.
//! * [`lcm_log`]: reads the log files `lcm-logger` writes.
//! * [`cell_states`]: what `CELL_STATE` showed over a run.
//! * [`cell_tasks`]: the GMP process tests' task requests and planner processes.
//! * [`hw`]: what the hardware bridge's tests share (emulated gripper,
//!   trajectories, the per-cycle jump check).
//! * [`moves`]: smooth joint-space moves to send, and joint differences.
//! * [`signing`]: the tests' cell key; the commands a test publishes are
//!   signed with it as the cell's senders sign theirs.
//! * [`sim`]: the sim bridge on a test's URL, for its process tests.
//! * [`realtime`]: the lock that runs real-time tests one at a time.
#![warn(missing_docs)]

pub mod cell_states;
pub mod cell_tasks;
pub mod hw;
pub mod launched;
pub mod lcm_log;
pub mod moves;
mod processes;
pub mod realtime;
mod recorder;
pub mod signing;
pub mod sim;

mod binaries;
pub use binaries::{bin, bin_dir, log_dir, unique_url};
pub use processes::Processes;
pub use recorder::{Recorded, Recorder};
