//! LCM message types of TMA-rs, generated from `lcmtypes/*.lcm` by `tma-lcmgen`.
//!
//! Package `tma` holds the project's own channels ([`tma`]); package `drake`
//! holds the wire-compatible `lcmt_iiwa_command` / `lcmt_iiwa_status` of
//! drake-iiwa-driver ([`drake`]). Every type implements [`Message`];
//! [`TYPES`] lists them all for spies, [`channels`] names every channel and
//! the type it carries.
//!
//! Representation: `int8_t..int64_t` → `i8..i64`, `float`/`double` →
//! `f32`/`f64`, `string` → `String`, `boolean` → `bool`, `byte` → `u8`; a
//! fixed dimension of at most 32 → `[T; N]`, a larger or variable one →
//! `Vec<T>` (so `double position[num_points][num_joints]` is `Vec<Vec<f64>>`
//! and `double p[n][7]` is `Vec<[f64; 7]>`). A variable array's size member
//! stays an ordinary field: [`Message::encode`] refuses (with
//! [`EncodeError::Length`]) a value whose `Vec` lengths disagree with it, so
//! nothing inconsistent ever reaches the wire. (`Default` gives empty `Vec`s,
//! so a type with a fixed dimension above 32 encodes only once it is filled;
//! none of the project's types has one.)
#![warn(missing_docs)]

pub mod channels;
mod error;
mod message;
#[doc(hidden)]
pub mod wire;

pub use error::{DecodeError, EncodeError};
pub use message::{Message, TypeInfo};

include!(concat!(env!("OUT_DIR"), "/lcmtypes.rs"));

/// The type whose fingerprint starts `buf`, if it is one of [`TYPES`].
pub fn type_of(buf: &[u8]) -> Option<&'static TypeInfo> {
    let fp = u64::from_be_bytes(buf.get(..8)?.try_into().ok()?);
    TYPES.iter().find(|t| t.fingerprint == fp)
}

/// The registry entry for a full LCM type name (`tma.heartbeat_t`).
pub fn type_named(name: &str) -> Option<&'static TypeInfo> {
    TYPES.iter().find(|t| t.name == name)
}

#[cfg(test)]
mod tests;

/// Types of `tests/fixtures/*.lcm`, exercising every generator feature in tests.
#[cfg(test)]
mod fixtures {
    include!(concat!(env!("OUT_DIR"), "/fixtures.rs"));
}
