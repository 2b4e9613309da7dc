//! What goes on the wire between the TMA processes, in one place every
//! process links: the admission check of `ARM_TRAJECTORY_<ARM>` that both
//! bridges call ([`admission`], with the joint limits it enforces in
//! [`limits`] and the exact bounds of a cubic segment in
//! [`segment_bounds`]), the watch on a peer's `TMA_HEARTBEAT`
//! ([`peer_watch`]) and the readiness a bridge reports in its heartbeat
//! ([`readiness`]).
//!
//! Clock contract of `ARM_TRAJECTORY_<ARM>`: `start_utime` is on the bridge
//! clock, the clock of `ARM_STATUS_<ARM>.bridge_time_s`, in µs (simulated
//! time in the sim bridge, the KUKA controller's clock as drake-iiwa-driver
//! stamps `IIWA_STATUS.utime` in the hardware bridge). Nothing compares it
//! with the host's clock.
#![warn(missing_docs)]

pub mod admission;
pub mod limits;
pub mod peer_watch;
pub mod readiness;
pub mod segment_bounds;

pub use admission::{Admission, AdmissionConfig, Admitted, Refusal};
pub use limits::JointLimits;
pub use peer_watch::PeerWatch;
