//! What the sim bridge's process tests (`tests/tests/sim_bridge_*.rs`)
//! share: `tma-sim-bridge` on a URL of its own with a [`Recorder`] on it, and
//! the first status of an arm.

use crate::binaries::unique_url;
use crate::cell_tasks::MODELS;
use crate::{Processes, Recorder};
use std::time::Duration;
use tma_lcmtypes::channels;
use tma_lcmtypes::tma::ArmStatus;

/// How long a test waits for any one answer: generous, as the machine's two
/// cores are shared and the physics runs only as fast as the load allows.
pub const TIMEOUT: Duration = Duration::from_secs(120);

/// `tma-sim-bridge --models MODELS args…` as `sim` for `test` on a fresh
/// [`unique_url`], with a [`Recorder`] started before it (nothing it
/// publishes is missed).
pub fn bridge(test: &str, args: &[&str]) -> (Processes, Recorder) {
    let url = unique_url();
    let bus = Recorder::start(&url);
    let mut procs = Processes::new(test, &url);
    let mut a = vec!["--models", MODELS];
    a.extend_from_slice(args);
    procs.spawn("sim", "tma-sim-bridge", &a);
    (procs, bus)
}

/// The bridge's first 7-joint `ARM_STATUS_<ARM>` of `arm`; panics with its
/// log when none comes within [`TIMEOUT`].
pub fn first_status(procs: &Processes, bus: &Recorder, arm: &str) -> ArmStatus {
    bus.wait_for::<ArmStatus>(&channels::arm_status(arm), TIMEOUT, |s| s.num_joints == 7)
        .unwrap_or_else(|| {
            panic!(
                "no ARM_STATUS of {arm} from the bridge: {}",
                procs.stderr_of("sim")
            )
        })
}
