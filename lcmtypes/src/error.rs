//! Why bytes did not decode ([`DecodeError`]) or a value could not be
//! encoded ([`EncodeError`]).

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
    /// The buffer ended inside `field` (or an array length asks for more bytes than are left).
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

/// Why a value could not be encoded; nothing was written to the wire.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum EncodeError {
    /// An array's length differs from the member that sizes it (or from its fixed size, for
    /// fixed arrays longer than 32 held in a `Vec`); a negative size member never matches.
    Length {
        /// The array (`type.field`).
        field: &'static str,
        /// The length its size member (or the definition) asks for.
        expected: i64,
        /// The length it has.
        found: usize,
    },
    /// A value the wire format cannot carry: a string containing NUL (C and Java
    /// readers would cut it there) or longer than an int32 length allows.
    Invalid {
        /// The field being written (`type.field`).
        field: &'static str,
        /// What was wrong.
        reason: &'static str,
    },
}

impl std::fmt::Display for EncodeError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            EncodeError::Length {
                field,
                expected,
                found,
            } => {
                write!(
                    f,
                    "field {field} has {found} elements, its size says {expected}"
                )
            }
            EncodeError::Invalid { field, reason } => write!(f, "field {field}: {reason}"),
        }
    }
}

impl std::error::Error for EncodeError {}
