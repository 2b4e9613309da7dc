//! Modbus TCP framing, pure: the MBAP header (transaction id, protocol 0,
//! length, unit id) and the PDUs of the three functions the Robotiq gripper
//! needs — 3 (read holding registers), 4 (read input registers), 16 (write
//! multiple registers) — with exception responses (function | 0x80, code).
//! [`crate::modbus_client`] and [`crate::robotiq_emu`] put these on sockets.

use crate::error::{Error, Result};

/// Read holding registers.
pub const FC_READ_HOLDING: u8 = 3;
/// Read input registers.
pub const FC_READ_INPUT: u8 = 4;
/// Write multiple registers.
pub const FC_WRITE_MULTIPLE: u8 = 16;
/// Most registers one read may ask for.
pub const MAX_READ: u16 = 125;
/// Most registers one write may carry.
pub const MAX_WRITE: u16 = 123;
/// Bytes of the MBAP header.
pub const MBAP_LEN: usize = 7;

/// Exception: the function is not supported.
pub const EX_ILLEGAL_FUNCTION: u8 = 1;
/// Exception: the address range is not there.
pub const EX_ILLEGAL_ADDRESS: u8 = 2;
/// Exception: a count or value is out of range.
pub const EX_ILLEGAL_VALUE: u8 = 3;
/// Exception: the device failed doing it.
pub const EX_DEVICE_FAILURE: u8 = 4;
/// Exception: the device is busy; retry later.
pub const EX_DEVICE_BUSY: u8 = 6;

/// The specification's name of an exception code.
pub fn exception_name(code: u8) -> &'static str {
    match code {
        1 => "illegal function",
        2 => "illegal data address",
        3 => "illegal data value",
        4 => "server device failure",
        5 => "acknowledge",
        6 => "server device busy",
        8 => "memory parity error",
        0x0A => "gateway path unavailable",
        0x0B => "gateway target device failed to respond",
        _ => "unknown exception",
    }
}

/// A parsed MBAP header.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Header {
    /// Transaction id, echoed by the server.
    pub tid: u16,
    /// Unit (slave) id.
    pub unit: u8,
    /// Bytes of PDU that follow the header.
    pub pdu_len: usize,
}

fn frame_err(reason: String) -> Error {
    Error::ModbusFrame { reason }
}

/// Parses the 7 header bytes; the protocol id must be 0 and the PDU 1..=253 bytes.
pub fn parse_header(b: &[u8; MBAP_LEN]) -> Result<Header> {
    let proto = u16::from_be_bytes([b[2], b[3]]);
    if proto != 0 {
        return Err(frame_err(format!("protocol id {proto}, not 0 (Modbus)")));
    }
    let len = u16::from_be_bytes([b[4], b[5]]) as usize;
    if !(2..=254).contains(&len) {
        return Err(frame_err(format!("MBAP length {len} outside 2..=254")));
    }
    Ok(Header {
        tid: u16::from_be_bytes([b[0], b[1]]),
        unit: b[6],
        pdu_len: len - 1,
    })
}

fn begin(tid: u16, unit: u8, out: &mut Vec<u8>) {
    out.clear();
    out.extend_from_slice(&tid.to_be_bytes());
    out.extend_from_slice(&[0, 0, 0, 0, unit]);
}

fn finish(out: &mut [u8]) {
    let len = (out.len() - 6) as u16;
    out[4..6].copy_from_slice(&len.to_be_bytes());
}

/// A read request (function 3 or 4) for `count` registers from `addr`.
pub fn read_request(tid: u16, unit: u8, fc: u8, addr: u16, count: u16, out: &mut Vec<u8>) {
    begin(tid, unit, out);
    out.push(fc);
    out.extend_from_slice(&addr.to_be_bytes());
    out.extend_from_slice(&count.to_be_bytes());
    finish(out);
}

/// A function-16 request writing `regs` from `addr`.
pub fn write_request(tid: u16, unit: u8, addr: u16, regs: &[u16], out: &mut Vec<u8>) {
    begin(tid, unit, out);
    out.push(FC_WRITE_MULTIPLE);
    out.extend_from_slice(&addr.to_be_bytes());
    out.extend_from_slice(&(regs.len() as u16).to_be_bytes());
    out.push((regs.len() * 2) as u8);
    for r in regs {
        out.extend_from_slice(&r.to_be_bytes());
    }
    finish(out);
}

fn check_reply(h: &Header, pdu: &[u8], tid: u16, fc: u8) -> Result<()> {
    if h.tid != tid {
        return Err(frame_err(format!("transaction id {} answers {tid}", h.tid)));
    }
    match pdu.first() {
        Some(&f) if f == fc => Ok(()),
        Some(&f) if f == fc | 0x80 => {
            let code = pdu.get(1).copied().unwrap_or(0);
            Err(Error::ModbusException {
                function: fc,
                code,
                name: exception_name(code),
            })
        }
        Some(&f) => Err(frame_err(format!("function {f} answers {fc}"))),
        None => Err(frame_err("empty PDU".into())),
    }
}

/// Checks a read response and copies its registers into `out` (its length is the count asked).
pub fn parse_read_response(
    h: &Header,
    pdu: &[u8],
    tid: u16,
    fc: u8,
    out: &mut [u16],
) -> Result<()> {
    check_reply(h, pdu, tid, fc)?;
    let n = out.len();
    if pdu.len() != 2 + 2 * n || pdu[1] as usize != 2 * n {
        return Err(frame_err(format!(
            "read response of {} bytes (byte count {}) for {n} registers",
            pdu.len(),
            pdu.get(1).copied().unwrap_or(0)
        )));
    }
    for (k, r) in out.iter_mut().enumerate() {
        *r = u16::from_be_bytes([pdu[2 + 2 * k], pdu[3 + 2 * k]]);
    }
    Ok(())
}

/// Checks a write response: it echoes the address and count.
pub fn parse_write_response(h: &Header, pdu: &[u8], tid: u16, addr: u16, count: u16) -> Result<()> {
    check_reply(h, pdu, tid, FC_WRITE_MULTIPLE)?;
    if pdu.len() != 5 {
        return Err(frame_err(format!(
            "write response of {} bytes, not 5",
            pdu.len()
        )));
    }
    let (a, c) = (
        u16::from_be_bytes([pdu[1], pdu[2]]),
        u16::from_be_bytes([pdu[3], pdu[4]]),
    );
    if (a, c) != (addr, count) {
        return Err(frame_err(format!(
            "write response echoes {c} registers at {a}, sent {count} at {addr}"
        )));
    }
    Ok(())
}

/// A request as a server sees it.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum Request {
    /// Function 3 or 4.
    Read {
        /// The function.
        fc: u8,
        /// First register.
        addr: u16,
        /// How many.
        count: u16,
    },
    /// Function 16.
    Write {
        /// First register.
        addr: u16,
        /// The values.
        values: Vec<u16>,
    },
    /// Anything else, or a malformed PDU: answer with this exception.
    Refuse {
        /// The function asked for.
        fc: u8,
        /// The exception code to answer.
        code: u8,
    },
}

/// Parses a request PDU (server side).
pub fn parse_request(pdu: &[u8]) -> Request {
    let fc = pdu.first().copied().unwrap_or(0);
    let u16_at = |i: usize| pdu.get(i..i + 2).map(|b| u16::from_be_bytes([b[0], b[1]]));
    let bad = Request::Refuse {
        fc,
        code: EX_ILLEGAL_VALUE,
    };
    match fc {
        FC_READ_HOLDING | FC_READ_INPUT => match (u16_at(1), u16_at(3), pdu.len()) {
            (Some(addr), Some(count), 5) if (1..=MAX_READ).contains(&count) => {
                Request::Read { fc, addr, count }
            }
            _ => bad,
        },
        FC_WRITE_MULTIPLE => match (u16_at(1), u16_at(3), pdu.get(5)) {
            (Some(addr), Some(count), Some(&bytes))
                if (1..=MAX_WRITE).contains(&count)
                    && bytes as usize == 2 * count as usize
                    && pdu.len() == 6 + bytes as usize =>
            {
                let values = (0..count as usize)
                    .filter_map(|k| u16_at(6 + 2 * k))
                    .collect();
                Request::Write { addr, values }
            }
            _ => bad,
        },
        _ => Request::Refuse {
            fc,
            code: EX_ILLEGAL_FUNCTION,
        },
    }
}

/// An exception response.
pub fn exception_response(tid: u16, unit: u8, fc: u8, code: u8, out: &mut Vec<u8>) {
    begin(tid, unit, out);
    out.push(fc | 0x80);
    out.push(code);
    finish(out);
}

/// A read response carrying `regs`.
pub fn read_response(tid: u16, unit: u8, fc: u8, regs: &[u16], out: &mut Vec<u8>) {
    begin(tid, unit, out);
    out.push(fc);
    out.push((regs.len() * 2) as u8);
    for r in regs {
        out.extend_from_slice(&r.to_be_bytes());
    }
    finish(out);
}

/// A write response echoing address and count.
pub fn write_response(tid: u16, unit: u8, addr: u16, count: u16, out: &mut Vec<u8>) {
    begin(tid, unit, out);
    out.push(FC_WRITE_MULTIPLE);
    out.extend_from_slice(&addr.to_be_bytes());
    out.extend_from_slice(&count.to_be_bytes());
    finish(out);
}

/// Splits a whole frame into its header and PDU (for tests and servers reading frames whole).
pub fn split_frame(frame: &[u8]) -> Result<(Header, &[u8])> {
    let head: &[u8; MBAP_LEN] = frame
        .get(..MBAP_LEN)
        .and_then(|h| h.try_into().ok())
        .ok_or_else(|| {
            frame_err(format!(
                "{} bytes, shorter than the MBAP header",
                frame.len()
            ))
        })?;
    let h = parse_header(head)?;
    let pdu = &frame[MBAP_LEN..];
    if pdu.len() != h.pdu_len {
        return Err(frame_err(format!(
            "{} PDU bytes, header says {}",
            pdu.len(),
            h.pdu_len
        )));
    }
    Ok((h, pdu))
}

#[cfg(test)]
#[path = "modbus_tests.rs"]
mod tests;
