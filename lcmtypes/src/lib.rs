//! LCM message types of TMA-rs, generated from `lcmtypes/*.lcm` by `tma-lcmgen`.
//!
//! Package `tma` holds the project's own channels; package `drake` holds the
//! wire-compatible `lcmt_iiwa_command` / `lcmt_iiwa_status` of drake-iiwa-driver.
#![warn(missing_docs)]

/// Why bytes did not decode into a message.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum DecodeError {
    /// The first 8 bytes are not this type's fingerprint.
    Fingerprint {
        /// The fingerprint of the type asked for.
        expected: u64,
        /// The fingerprint found in the bytes.
        found: u64,
    },
    /// The buffer ended inside `field`.
    Truncated {
        /// The field being read (`type.field`).
        field: &'static str,
    },
    /// A field holds a value its type cannot (negative array length, string not UTF-8 or not NUL-terminated).
    Invalid {
        /// The field being read (`type.field`).
        field: &'static str,
        /// What was wrong.
        reason: &'static str,
    },
    /// Bytes were left after the message.
    Trailing {
        /// How many bytes were left.
        extra: usize,
    },
}

impl std::fmt::Display for DecodeError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            DecodeError::Fingerprint { expected, found } => {
                write!(f, "fingerprint 0x{found:016x}, expected 0x{expected:016x}")
            }
            DecodeError::Truncated { field } => write!(f, "message ends inside field {field}"),
            DecodeError::Invalid { field, reason } => write!(f, "field {field}: {reason}"),
            DecodeError::Trailing { extra } => write!(f, "{extra} bytes after the message"),
        }
    }
}

impl std::error::Error for DecodeError {}

/// An LCM message type: what the bus needs to publish and decode it.
pub trait Message: Sized {
    /// Full LCM type name, `package.name`.
    const TYPE_NAME: &'static str;
    /// The fingerprint written as the first 8 bytes of every encoding.
    const FINGERPRINT: u64;
    /// Encodes with the leading fingerprint, as LCM's C `_encode` does.
    fn encode(&self) -> Vec<u8>;
    /// Decodes bytes produced by any LCM implementation of this type.
    fn decode(buf: &[u8]) -> Result<Self, DecodeError>;
}
