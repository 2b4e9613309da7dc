//! The simulation bridge: the cell in physics behind the same channels as the hardware bridge.
//!
//! Split as Drake's iiwa interface is: a pure translator ([`translate`]:
//! messages ↔ [`crate::physics::CellSim`] calls and state), the bridge core
//! ([`SimBridge`]: bytes in, one physics step, due messages out; no I/O), the
//! holds ([`safety`]: e-stop, the planner's heartbeat), the driver
//! emulation ([`iiwa`], `--iiwa-driver`), the pace of the clock
//! ([`clock`]), the set-up from `models/` and a scenario ([`setup`]) and the
//! tasks the model follows ([`task`]). The binary `tma-sim-bridge` is the
//! thin transport loop around them.

pub mod auth;
pub mod awaited;
pub mod clock;
pub mod core;
pub mod follow;
pub mod iiwa;
pub mod safety;
pub mod setup;
pub mod task;
pub mod translate;

pub use self::core::{
    BridgeOptions, SimBridge, ARM_STATUS_PERIOD_S, CELL_STATE_PERIOD_S, GMP_NAME, GMP_TIMEOUT_S,
    REBUILD_SETTLE_S,
};
pub use clock::{Pace, Pacer, Speed};
pub use safety::HoldCause;
pub use setup::{admission, build, build_in, build_with, PhysicsOptions, PieceSource, SetupError};

#[cfg(test)]
mod translate_tests;
