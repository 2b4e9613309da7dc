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
#[doc(hidden)]
pub mod wire;

include!(concat!(env!("OUT_DIR"), "/lcmtypes.rs"));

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

/// An LCM message type: what the bus needs to publish and decode it.
///
/// Every LCM struct is a message; inside another one it is encoded without its
/// fingerprint (`encode_body`), as LCM's own implementations do.
pub trait Message: Sized {
    /// Full LCM type name, `package.name`.
    const TYPE_NAME: &'static str;
    /// The fingerprint written as the first 8 bytes of every encoding.
    const FINGERPRINT: u64;

    /// Encodes with the leading fingerprint, as LCM's C `_encode` does.
    fn encode(&self) -> Result<Vec<u8>, EncodeError> {
        let mut buf = Vec::new();
        self.encode_into(&mut buf)?;
        Ok(buf)
    }

    /// Appends the encoding to `buf` (cleared by the caller, so a loop reuses its
    /// capacity and allocates nothing); on error `buf` is left as it was.
    fn encode_into(&self, buf: &mut Vec<u8>) -> Result<(), EncodeError> {
        let start = buf.len();
        buf.extend_from_slice(&Self::FINGERPRINT.to_be_bytes());
        let res = self.encode_body(buf);
        if res.is_err() {
            buf.truncate(start);
        }
        res
    }

    /// Decodes bytes produced by any LCM implementation of this type; never
    /// panics, and rejects a wrong fingerprint and trailing bytes.
    fn decode(buf: &[u8]) -> Result<Self, DecodeError> {
        let mut r = wire::Reader::new(buf);
        let found = r.i64("fingerprint")? as u64;
        if found != Self::FINGERPRINT {
            return Err(DecodeError::Fingerprint {
                expected: Self::FINGERPRINT,
                found,
            });
        }
        let msg = Self::decode_body(&mut r)?;
        r.finish()?;
        Ok(msg)
    }

    /// Encodes the members only (how a nested struct is written).
    #[doc(hidden)]
    fn encode_body(&self, buf: &mut Vec<u8>) -> Result<(), EncodeError>;

    /// Decodes the members only (how a nested struct is read).
    #[doc(hidden)]
    fn decode_body(r: &mut wire::Reader<'_>) -> Result<Self, DecodeError>;
}

/// One entry of [`TYPES`]: enough to name and print any message from its bytes.
#[derive(Debug, Clone, Copy)]
pub struct TypeInfo {
    /// Full LCM name, `package.name`.
    pub name: &'static str,
    /// The fingerprint its encodings start with.
    pub fingerprint: u64,
    /// Decodes bytes of this type and pretty-prints them (`{:#?}`).
    pub describe: fn(&[u8]) -> Result<String, DecodeError>,
}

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
