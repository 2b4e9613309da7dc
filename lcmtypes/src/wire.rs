//! The wire-format runtime the generated code calls: big-endian writers, a
//! bounds-checked reader that never panics nor over-allocates, and (for tests)
//! a deterministic random value generator. Not a stable API.

use crate::{DecodeError, EncodeError, Message};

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

/// Decodes and pretty-prints: the `describe` of every [`crate::TypeInfo`].
pub fn describe<T: Message + std::fmt::Debug>(buf: &[u8]) -> Result<String, DecodeError> {
    T::decode(buf).map(|m| format!("{m:#?}"))
}

#[cfg(any(test, feature = "random"))]
pub use random::{Random, RandomType, Rng, STRING_PIECES};

#[cfg(any(test, feature = "random"))]
mod random {
    use crate::{DecodeError, EncodeError, Message};

    /// One type's random-value functions, type-erased so tests can loop over every type.
    #[derive(Debug, Clone, Copy)]
    pub struct RandomType {
        /// Full LCM name.
        pub name: &'static str,
        /// Encodes the value drawn from `Rng::new(seed)`.
        pub encode: fn(u64) -> Result<Vec<u8>, EncodeError>,
        /// Decodes bytes and compares them with the value drawn from `Rng::new(seed)`:
        /// `Ok(true)` when equal.
        pub decodes_to: fn(&[u8], u64) -> Result<bool, DecodeError>,
        /// Decodes and re-encodes: what any bytes that decode must survive unchanged.
        pub reencode: fn(&[u8]) -> Result<Vec<u8>, String>,
    }

    impl RandomType {
        /// The entry for `T`.
        pub const fn of<T: Random + Message + PartialEq>(name: &'static str) -> RandomType {
            RandomType {
                name,
                encode: |seed| T::random(&mut Rng::new(seed)).encode(),
                decodes_to: |buf, seed| T::decode(buf).map(|v| v == T::random(&mut Rng::new(seed))),
                reencode: |buf| {
                    let v = T::decode(buf).map_err(|e| e.to_string())?;
                    v.encode().map_err(|e| e.to_string())
                },
            }
        }
    }

    /// What random strings are made of: ASCII, multi-byte UTF-8 and characters that need escaping.
    pub const STRING_PIECES: &[&str] = &[
        "a", "Z", "0", " ", "_", "é", "λ", "✓", "🤖", "\"", "\\", "\n", "%",
    ];

    /// A message value drawn from [`Rng`], every size member consistent with its arrays.
    ///
    /// The cross-implementation tests draw the same values in C from the same
    /// seed, so the order of draws is part of the contract: members in order,
    /// arrays outermost first, a size member `rng.size()`.
    pub trait Random {
        /// Draws a value.
        fn random(rng: &mut Rng) -> Self;
    }

    /// SplitMix64: tiny, and identical in the C test harness.
    #[derive(Debug, Clone)]
    pub struct Rng(u64);

    impl Rng {
        /// A generator seeded with `seed`.
        pub fn new(seed: u64) -> Rng {
            Rng(seed)
        }
        /// The next 64 random bits.
        pub fn next_u64(&mut self) -> u64 {
            self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
            let mut z = self.0;
            z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
            z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
            z ^ (z >> 31)
        }
        /// An array length, 0..=3.
        pub fn size(&mut self) -> u64 {
            self.next_u64() % 4
        }
        /// Low 8 bits.
        pub fn i8(&mut self) -> i8 {
            self.next_u64() as i8
        }
        /// Low 16 bits.
        pub fn i16(&mut self) -> i16 {
            self.next_u64() as i16
        }
        /// Low 32 bits.
        pub fn i32(&mut self) -> i32 {
            self.next_u64() as i32
        }
        /// All 64 bits.
        pub fn i64(&mut self) -> i64 {
            self.next_u64() as i64
        }
        /// Low 8 bits.
        pub fn u8(&mut self) -> u8 {
            self.next_u64() as u8
        }
        /// Lowest bit.
        pub fn bool(&mut self) -> bool {
            self.next_u64() & 1 == 1
        }
        /// Any bit pattern but NaN (which would break `==`), replaced by 0.5.
        pub fn f32(&mut self) -> f32 {
            let v = f32::from_bits(self.next_u64() as u32);
            if v.is_nan() {
                0.5
            } else {
                v
            }
        }
        /// Any bit pattern but NaN, replaced by 0.5.
        pub fn f64(&mut self) -> f64 {
            let v = f64::from_bits(self.next_u64());
            if v.is_nan() {
                0.5
            } else {
                v
            }
        }
        /// 0..=5 pieces of [`STRING_PIECES`].
        pub fn string(&mut self) -> String {
            let n = self.next_u64() % 6;
            (0..n)
                .map(|_| STRING_PIECES[(self.next_u64() % STRING_PIECES.len() as u64) as usize])
                .collect()
        }
    }
}
