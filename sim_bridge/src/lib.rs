//! tma-sim-bridge: the two-iiwa cell in MuJoCo 2.2.2.
//!
//! * [`mujoco`]: a small safe wrapper over the `bindgen` bindings (model, data,
//!   step, names, contacts, equality toggles, error hooks).
//! * [`physics`]: the cell in physics as a library (no I/O): joint-trajectory
//!   tracking, grippers, grasp welds, classified contacts.
//! * [`bridge`]: the bus process's library (translator, bridge core, driver
//!   emulation, clock pace); the binary `tma-sim-bridge` is its transport loop.
//! * [`benches`]: this crate's entries for `tma bench` (`sim_step`; `sim_realtime_factor` = dt / its median).
#![warn(missing_docs)]

pub mod bench;
pub mod bridge;
pub mod mujoco;
pub mod physics;

pub use bench::benches;
pub mod render;
