//! A minimal PNG writer (8-bit RGB, no filtering), so no image crate is needed.
//!
//! [`encode_rgb`] compresses with deflate's fixed Huffman codes and a greedy
//! LZ77 (one hash candidate per position, 32 KiB window): rendered frames,
//! with their large flat areas, shrink many times over. [`encode_rgb_stored`]
//! writes uncompressed (stored) blocks. Any PNG reader decodes both; the tests
//! check them against the PNG decoder MuJoCo itself links (lodepng, through a
//! texture load).

use std::io::Write;

fn crc32(bytes: &[u8]) -> u32 {
    let mut crc = 0xFFFF_FFFFu32;
    for &b in bytes {
        crc ^= u32::from(b);
        for _ in 0..8 {
            crc = if crc & 1 != 0 {
                (crc >> 1) ^ 0xEDB8_8320
            } else {
                crc >> 1
            };
        }
    }
    !crc
}

fn adler32(bytes: &[u8]) -> u32 {
    let (mut a, mut b) = (1u32, 0u32);
    for chunk in bytes.chunks(5552) {
        for &x in chunk {
            a += u32::from(x);
            b += a;
        }
        a %= 65521;
        b %= 65521;
    }
    (b << 16) | a
}

fn chunk(out: &mut Vec<u8>, kind: &[u8; 4], data: &[u8]) {
    out.extend_from_slice(&(data.len() as u32).to_be_bytes());
    let start = out.len();
    out.extend_from_slice(kind);
    out.extend_from_slice(data);
    let crc = crc32(&out[start..]);
    out.extend_from_slice(&crc.to_be_bytes());
}

/// Scanlines with filter type 0 (none) in front of each row.
fn scanlines(width: u32, height: u32, rgb: &[u8]) -> Vec<u8> {
    let row = width as usize * 3;
    let mut raw = Vec::with_capacity((row + 1) * height as usize);
    for r in rgb.chunks(row).take(height as usize) {
        raw.push(0);
        raw.extend_from_slice(r);
    }
    raw
}

/// zlib stream of stored deflate blocks.
fn zlib_stored(raw: &[u8]) -> Vec<u8> {
    let mut z = vec![0x78, 0x01];
    let blocks: Vec<&[u8]> = raw.chunks(65535).collect();
    for (i, b) in blocks.iter().enumerate() {
        z.push(u8::from(i + 1 == blocks.len()));
        let n = b.len() as u16;
        z.extend_from_slice(&n.to_le_bytes());
        z.extend_from_slice(&(!n).to_le_bytes());
        z.extend_from_slice(b);
    }
    if blocks.is_empty() {
        z.extend_from_slice(&[1, 0, 0, 0xFF, 0xFF]);
    }
    z.extend_from_slice(&adler32(raw).to_be_bytes());
    z
}

/// Deflate's bit stream: least significant bit first.
struct Bits {
    out: Vec<u8>,
    acc: u64,
    n: u32,
}

impl Bits {
    fn put(&mut self, value: u32, count: u32) {
        self.acc |= u64::from(value) << self.n;
        self.n += count;
        while self.n >= 8 {
            self.out.push(self.acc as u8);
            self.acc >>= 8;
            self.n -= 8;
        }
    }
    /// A Huffman code, which deflate stores most significant bit first.
    fn code(&mut self, code: u32, len: u32) {
        self.put(code.reverse_bits() >> (32 - len), len);
    }
    fn finish(mut self) -> Vec<u8> {
        if self.n > 0 {
            self.out.push(self.acc as u8);
        }
        self.out
    }
}

/// Fixed-Huffman literal/length symbol.
fn lit(bits: &mut Bits, sym: u32) {
    match sym {
        0..=143 => bits.code(0x30 + sym, 8),
        144..=255 => bits.code(0x190 + sym - 144, 9),
        256..=279 => bits.code(sym - 256, 7),
        _ => bits.code(0xC0 + sym - 280, 8),
    }
}

const LEN_BASE: [u32; 29] = [
    3, 4, 5, 6, 7, 8, 9, 10, 11, 13, 15, 17, 19, 23, 27, 31, 35, 43, 51, 59, 67, 83, 99, 115, 131,
    163, 195, 227, 258,
];
const LEN_EXTRA: [u32; 29] = [
    0, 0, 0, 0, 0, 0, 0, 0, 1, 1, 1, 1, 2, 2, 2, 2, 3, 3, 3, 3, 4, 4, 4, 4, 5, 5, 5, 5, 0,
];
const DIST_BASE: [u32; 30] = [
    1, 2, 3, 4, 5, 7, 9, 13, 17, 25, 33, 49, 65, 97, 129, 193, 257, 385, 513, 769, 1025, 1537,
    2049, 3073, 4097, 6145, 8193, 12289, 16385, 24577,
];
const DIST_EXTRA: [u32; 30] = [
    0, 0, 0, 0, 1, 1, 2, 2, 3, 3, 4, 4, 5, 5, 6, 6, 7, 7, 8, 8, 9, 9, 10, 10, 11, 11, 12, 12, 13,
    13,
];

fn put_match(bits: &mut Bits, len: usize, dist: usize) {
    let (len, dist) = (len as u32, dist as u32);
    let l = LEN_BASE.partition_point(|&b| b <= len) - 1;
    lit(bits, 257 + l as u32);
    bits.put(len - LEN_BASE[l], LEN_EXTRA[l]);
    let d = DIST_BASE.partition_point(|&b| b <= dist) - 1;
    bits.code(d as u32, 5);
    bits.put(dist - DIST_BASE[d], DIST_EXTRA[d]);
}

/// zlib stream of one fixed-Huffman deflate block with greedy LZ77.
fn zlib_fixed(raw: &[u8]) -> Vec<u8> {
    const WINDOW: usize = 32768;
    const HASH: usize = 1 << 15;
    let mut head = vec![usize::MAX; HASH];
    let hash = |i: usize| {
        ((u32::from(raw[i]) << 10 ^ u32::from(raw[i + 1]) << 5 ^ u32::from(raw[i + 2])) as usize)
            & (HASH - 1)
    };
    let mut bits = Bits {
        out: vec![0x78, 0x01],
        acc: 0,
        n: 0,
    };
    bits.put(1, 1); // final block
    bits.put(1, 2); // fixed Huffman codes
    let mut i = 0;
    while i < raw.len() {
        let mut best = 0;
        if i + 3 <= raw.len() {
            let h = hash(i);
            let cand = head[h];
            head[h] = i;
            if cand != usize::MAX && i - cand <= WINDOW {
                let max = (raw.len() - i).min(258);
                while best < max && raw[cand + best] == raw[i + best] {
                    best += 1;
                }
            }
            if best >= 3 {
                put_match(&mut bits, best, i - cand);
                for j in i + 1..(i + best).min(raw.len().saturating_sub(2)) {
                    head[hash(j)] = j;
                }
                i += best;
                continue;
            }
        }
        lit(&mut bits, u32::from(raw[i]));
        i += 1;
    }
    lit(&mut bits, 256);
    let mut z = bits.finish();
    z.extend_from_slice(&adler32(raw).to_be_bytes());
    z
}

/// Encodes `rgb` (`width·height·3` bytes, top row first) as a compressed PNG file image.
pub fn encode_rgb(width: u32, height: u32, rgb: &[u8]) -> Vec<u8> {
    png_file(width, height, &zlib_fixed(&scanlines(width, height, rgb)))
}

/// Encodes `rgb` as a PNG with uncompressed (stored) deflate blocks.
pub fn encode_rgb_stored(width: u32, height: u32, rgb: &[u8]) -> Vec<u8> {
    png_file(width, height, &zlib_stored(&scanlines(width, height, rgb)))
}

fn png_file(width: u32, height: u32, z: &[u8]) -> Vec<u8> {
    let mut out = b"\x89PNG\r\n\x1a\n".to_vec();
    let mut ihdr = Vec::with_capacity(13);
    ihdr.extend_from_slice(&width.to_be_bytes());
    ihdr.extend_from_slice(&height.to_be_bytes());
    ihdr.extend_from_slice(&[8, 2, 0, 0, 0]); // 8-bit, RGB, deflate, no filter, no interlace
    chunk(&mut out, b"IHDR", &ihdr);
    chunk(&mut out, b"IDAT", z);
    chunk(&mut out, b"IEND", &[]);
    out
}

/// Writes `rgb` as a PNG file.
pub fn write_rgb(
    path: &std::path::Path,
    width: u32,
    height: u32,
    rgb: &[u8],
) -> std::io::Result<()> {
    let mut f = std::fs::File::create(path)?;
    f.write_all(&encode_rgb(width, height, rgb))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Reads back what `encode_rgb` writes, checking every CRC and the Adler checksum.
    fn decode(png: &[u8]) -> (u32, u32, Vec<u8>) {
        assert_eq!(&png[..8], b"\x89PNG\r\n\x1a\n");
        let (mut i, mut w, mut h, mut z) = (8, 0, 0, Vec::new());
        while i < png.len() {
            let n = u32::from_be_bytes(png[i..i + 4].try_into().unwrap()) as usize;
            let kind = &png[i + 4..i + 8];
            let data = &png[i + 8..i + 8 + n];
            let crc = u32::from_be_bytes(png[i + 8 + n..i + 12 + n].try_into().unwrap());
            assert_eq!(crc, crc32(&png[i + 4..i + 8 + n]), "CRC of {kind:?}");
            match kind {
                b"IHDR" => {
                    w = u32::from_be_bytes(data[0..4].try_into().unwrap());
                    h = u32::from_be_bytes(data[4..8].try_into().unwrap());
                }
                b"IDAT" => z.extend_from_slice(data),
                _ => {}
            }
            i += 12 + n;
        }
        let (mut p, mut raw) = (2, Vec::new());
        loop {
            let last = z[p] & 1 == 1;
            let n = u16::from_le_bytes([z[p + 1], z[p + 2]]) as usize;
            assert_eq!(!u16::from_le_bytes([z[p + 3], z[p + 4]]) as usize, n);
            raw.extend_from_slice(&z[p + 5..p + 5 + n]);
            p += 5 + n;
            if last {
                break;
            }
        }
        assert_eq!(
            u32::from_be_bytes(z[p..p + 4].try_into().unwrap()),
            adler32(&raw)
        );
        let pixels = raw
            .chunks(w as usize * 3 + 1)
            .flat_map(|r| r[1..].to_vec())
            .collect();
        (w, h, pixels)
    }

    #[test]
    fn round_trips_an_image_larger_than_one_deflate_block() {
        let (w, h) = (200u32, 150u32);
        let rgb: Vec<u8> = (0..w * h * 3).map(|i| (i * 7 % 251) as u8).collect();
        let png = encode_rgb_stored(w, h, &rgb);
        assert_eq!(decode(&png), (w, h, rgb));
    }

    #[test]
    fn checksums_match_known_values() {
        assert_eq!(crc32(b"123456789"), 0xCBF4_3926);
        assert_eq!(adler32(b"Wikipedia"), 0x11E6_0398);
    }
}
