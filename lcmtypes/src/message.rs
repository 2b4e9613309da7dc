//! [`Message`]: what the bus needs of an LCM message type, and [`TypeInfo`],
//! one entry of the type registry.

use crate::error::{DecodeError, EncodeError};
use crate::wire::codec::Reader;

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
        let mut r = Reader::new(buf);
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
    fn decode_body(r: &mut Reader<'_>) -> Result<Self, DecodeError>;
}

/// One entry of [`TYPES`](crate::TYPES): enough to name and print any message from its bytes.
#[derive(Debug, Clone, Copy)]
pub struct TypeInfo {
    /// Full LCM name, `package.name`.
    pub name: &'static str,
    /// The fingerprint its encodings start with.
    pub fingerprint: u64,
    /// Decodes bytes of this type and pretty-prints them (`{:#?}`).
    pub describe: fn(&[u8]) -> Result<String, DecodeError>,
}

/// Decodes and pretty-prints: the `describe` of every [`crate::TypeInfo`].
pub fn describe<T: Message + std::fmt::Debug>(buf: &[u8]) -> Result<String, DecodeError> {
    T::decode(buf).map(|m| format!("{m:#?}"))
}
