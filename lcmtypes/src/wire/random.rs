//! Deterministic random values of every message type ([`Random`], drawn
//! from [`Rng`]), for the cross-implementation tests here and other crates'
//! tests (feature `random`).

use crate::error::{DecodeError, EncodeError};
use crate::message::Message;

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
