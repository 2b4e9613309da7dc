//! The wire-format runtime the generated code calls: big-endian writers, a
//! bounds-checked reader that never panics nor over-allocates
//! (`codec`), [`describe`] for the type registry, and (for tests) a
//! deterministic random value generator (`random`). Not a stable API.

pub(crate) mod codec;
#[cfg(any(test, feature = "random"))]
mod random;

pub use crate::message::describe;
pub use codec::*;
#[cfg(any(test, feature = "random"))]
pub use random::{Random, RandomType, Rng, STRING_PIECES};
