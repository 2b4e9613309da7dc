//! The wire format: big-endian writers and a bounds-checked [`Reader`] that
//! never panics nor over-allocates.

use crate::error::{DecodeError, EncodeError};

macro_rules! put_be {
    ($($name:ident: $t:ty),*) => {$(
        /// Appends the value big-endian.
        pub fn $name(w: &mut Vec<u8>, v: $t) {
            w.extend_from_slice(&v.to_be_bytes());
        }
    )*};
}
put_be!(put_i8: i8, put_i16: i16, put_i32: i32, put_i64: i64, put_f32: f32, put_f64: f64, put_u8: u8);

/// Appends a boolean as one byte, 0 or 1.
pub fn put_bool(w: &mut Vec<u8>, v: bool) {
    w.push(u8::from(v));
}

/// Appends a string as LCM does: int32 length counting the NUL, the bytes, the NUL.
pub fn put_string(w: &mut Vec<u8>, s: &str, field: &'static str) -> Result<(), EncodeError> {
    if s.as_bytes().contains(&0) {
        return Err(EncodeError::Invalid {
            field,
            reason: "string contains NUL",
        });
    }
    let len = i32::try_from(s.len() + 1).map_err(|_| EncodeError::Invalid {
        field,
        reason: "string too long for an int32 length",
    })?;
    put_i32(w, len);
    w.extend_from_slice(s.as_bytes());
    w.push(0);
    Ok(())
}

/// Checks that an array has the length its size member (or definition) says.
pub fn check_len(found: usize, expected: i64, field: &'static str) -> Result<(), EncodeError> {
    if usize::try_from(expected) == Ok(found) {
        Ok(())
    } else {
        Err(EncodeError::Length {
            field,
            expected,
            found,
        })
    }
}

/// A size member's value as a count, negative as 0 (for size estimates only).
pub fn dim(v: i64) -> usize {
    usize::try_from(v).unwrap_or(0)
}

/// Fewest bytes one array element takes: inner dimensions times the leaf's minimum size.
pub fn elem_bytes(inner: &[usize], leaf: usize) -> usize {
    inner.iter().fold(leaf, |acc, &d| acc.saturating_mul(d))
}

/// How many elements that take no bytes (empty inner arrays) one decode may create.
const ZERO_SIZE_BUDGET: usize = 1 << 20;
/// How deep structs may nest while decoding (only recursive types get near it).
const MAX_DEPTH: u32 = 64;

/// Reads one message, checking every length against the bytes that are left.
pub struct Reader<'a> {
    buf: &'a [u8],
    pos: usize,
    zero_budget: usize,
    depth: u32,
}

macro_rules! get_be {
    ($($name:ident: $t:ty),*) => {$(
        /// Reads a big-endian value.
        pub fn $name(&mut self, field: &'static str) -> Result<$t, DecodeError> {
            let b = self.take(std::mem::size_of::<$t>(), field)?;
            let mut a = [0u8; std::mem::size_of::<$t>()];
            a.copy_from_slice(b);
            Ok(<$t>::from_be_bytes(a))
        }
    )*};
}

impl<'a> Reader<'a> {
    /// Starts reading at the beginning of `buf`.
    pub fn new(buf: &'a [u8]) -> Reader<'a> {
        Reader {
            buf,
            pos: 0,
            zero_budget: ZERO_SIZE_BUDGET,
            depth: 0,
        }
    }

    fn remaining(&self) -> usize {
        self.buf.len() - self.pos
    }

    fn take(&mut self, n: usize, field: &'static str) -> Result<&'a [u8], DecodeError> {
        if n > self.remaining() {
            return Err(DecodeError::Truncated { field });
        }
        let b = &self.buf[self.pos..self.pos + n];
        self.pos += n;
        Ok(b)
    }

    get_be!(i8: i8, i16: i16, i32: i32, i64: i64, f32: f32, f64: f64, u8: u8);

    /// Reads a boolean byte; like LCM's C and Java readers, any non-zero byte is true.
    pub fn bool(&mut self, field: &'static str) -> Result<bool, DecodeError> {
        Ok(self.u8(field)? != 0)
    }

    /// Reads an LCM string; it must be NUL-terminated, NUL-free inside and UTF-8.
    pub fn string(&mut self, field: &'static str) -> Result<String, DecodeError> {
        let len = self.i32(field)?;
        let len = usize::try_from(len)
            .ok()
            .filter(|&l| l >= 1)
            .ok_or(DecodeError::Invalid {
                field,
                reason: "string length below 1 (it counts the NUL)",
            })?;
        let bytes = self.take(len, field)?;
        let (body, nul) = bytes.split_at(len - 1);
        if nul != [0] {
            return Err(DecodeError::Invalid {
                field,
                reason: "string not NUL-terminated",
            });
        }
        if body.contains(&0) {
            return Err(DecodeError::Invalid {
                field,
                reason: "string contains NUL",
            });
        }
        String::from_utf8(body.to_vec()).map_err(|_| DecodeError::Invalid {
            field,
            reason: "string not UTF-8",
        })
    }

    /// A size member's value as an array length; negative is invalid.
    pub fn count(&mut self, v: i64, field: &'static str) -> Result<usize, DecodeError> {
        usize::try_from(v).map_err(|_| DecodeError::Invalid {
            field,
            reason: "negative array length",
        })
    }

    /// Refuses `n` elements of at least `elem_bytes` each when fewer bytes are left,
    /// so a forged length cannot make the decoder allocate more than the input justifies.
    pub fn reserve(
        &mut self,
        n: usize,
        elem_bytes: usize,
        field: &'static str,
    ) -> Result<(), DecodeError> {
        if let Some(fits) = self.remaining().checked_div(elem_bytes) {
            if n > fits {
                return Err(DecodeError::Truncated { field });
            }
        } else if n > self.zero_budget {
            return Err(DecodeError::Invalid {
                field,
                reason: "too many empty array elements",
            });
        } else {
            self.zero_budget -= n;
        }
        Ok(())
    }

    /// Decodes a nested struct, refusing nesting deeper than 64 (no stack overflow).
    pub fn nested<T>(
        &mut self,
        field: &'static str,
        f: fn(&mut Reader<'a>) -> Result<T, DecodeError>,
    ) -> Result<T, DecodeError> {
        if self.depth >= MAX_DEPTH {
            return Err(DecodeError::Invalid {
                field,
                reason: "structs nested deeper than 64",
            });
        }
        self.depth += 1;
        let res = f(self);
        self.depth -= 1;
        res
    }

    /// Ends the message: every byte must have been read.
    pub fn finish(&self) -> Result<(), DecodeError> {
        match self.remaining() {
            0 => Ok(()),
            extra => Err(DecodeError::Trailing { extra }),
        }
    }
}
