//! What goes on the wire between the TMA processes, in one place every
//! process links: the admission check of `ARM_TRAJECTORY_<ARM>` that both
//! bridges call ([`admission`], with the joint limits it enforces in
//! [`limits`]; the cubic segment it bounds is `tma_cell::hermite`'s), the
//! watch on a peer's `TMA_HEARTBEAT`
//! ([`peer_watch`]), the readiness a bridge reports in its heartbeat
//! ([`readiness`]) and drake-iiwa-driver's rules for `IIWA_COMMAND`, which
//! the hardware bridge and both driver emulations keep ([`drake_driver`]);
//! the message ↔ type conversions the planners share (poses and
//! trajectories in [`convert`], the motion a planner is asked for in
//! [`motion`], a piece's grasp pose back to where it lies in [`grasp`]) and
//! the bus numbering of pieces ([`piece_id`]).
//!
//! Clock contract of `ARM_TRAJECTORY_<ARM>`: `start_utime` is on the bridge
//! clock, the clock of `ARM_STATUS_<ARM>.bridge_time_s`, in µs (simulated
//! time in the sim bridge, the KUKA controller's clock as drake-iiwa-driver
//! stamps `IIWA_STATUS.utime` in the hardware bridge). Nothing compares it
//! with the host's clock.
#![warn(missing_docs)]

pub mod admission;
pub mod bridge_args;
pub mod convert;
pub mod drake_driver;
pub mod grasp;
pub mod limits;
pub mod motion;
pub mod peer_watch;
pub mod piece_id;
pub mod readiness;

pub use admission::{Admission, AdmissionConfig, Admitted, Refusal};
pub use bridge_args::BridgeArgs;
pub use convert::FieldError;
pub use limits::JointLimits;
pub use motion::Motion;
pub use peer_watch::PeerWatch;
pub use piece_id::{bus_piece_id, piece_index};
