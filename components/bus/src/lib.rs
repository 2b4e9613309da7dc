//! The bus of TMA-rs: LCM through bindgen over Debian's `liblcm` (1.3.1).
//!
//! * [`Lcm`]: open a URL (`udpm://`, `memq://`, `file://` for log replay),
//!   publish typed messages, subscribe typed handlers ([`Lcm::subscribe`]) or
//!   inboxes ([`Lcm::inbox`]) to a channel name or regex, handle with a
//!   timeout, poll on [`Lcm::fileno`].
//! * [`Stats`]: per-channel received and undecodable counts; bad bytes are
//!   counted and logged, never fatal.
//! * [`runtime::Component`]: flags, logging, heartbeat and signals shared by
//!   every process.
#![warn(missing_docs)]

pub mod benches;
mod ffi;
mod lcm;
pub mod runtime;
pub mod spy;
mod stats;

pub use lcm::{
    url_from_env, BusError, Lcm, Publisher, Received, SubscriptionId, DEFAULT_URL, MAX_CHANNEL_LEN,
    QUEUE_CAPACITY,
};
pub use stats::{ChannelCounts, Stats};
