//! An emulated Robotiq 3-finger gripper: a Modbus TCP server (functions 3, 4,
//! 16 on 8 registers from 0; anything else gets the matching exception) with
//! the register map of [`crate::robotiq`] and fingers that move over time.
//!
//! Model ([`GripperModel`]): `rACT` 0→1 starts an activation that takes
//! `activation_s` (`gIMC` 1, then 3); `rACT` = 0 resets. With `rGTO` the
//! three fingers move to `rPRA` at 50 + 200·`rSPA`/255 counts/s; closing past
//! `object_at` (a position count, i.e. the object's width) they stop on it
//! (`gDTx` = 2, `gSTA` = 2). `rGTO` without activation raises fault 0x07.
//! For tests of the client's recovery, every `exception_every`-th request is
//! answered with exception 6 (server busy) and every `drop_every`-th request
//! closes the connection unanswered.

use crate::modbus::{self, Request as Pdu, MBAP_LEN};
use crate::robotiq::{Finger, Request, Status, DT_AT_REQUEST, DT_CONTACT_CLOSING, REGISTERS};
use std::io::{Read, Write};
use std::net::{SocketAddr, TcpListener, TcpStream};
use std::sync::atomic::{AtomicBool, AtomicU64, Ordering};
use std::sync::{Arc, Mutex};
use std::thread::JoinHandle;
use std::time::{Duration, Instant};

/// Behaviour of the emulated gripper and server.
#[derive(Clone, Debug, PartialEq)]
pub struct EmuConfig {
    /// How long activation takes, s.
    pub activation_s: f64,
    /// Position count (0 open .. 255 closed) where an object stops closing fingers; `None`: no object.
    pub object_at: Option<u8>,
    /// Answer every n-th request with exception 6; 0 = never.
    pub exception_every: u64,
    /// Drop the connection at every n-th request; 0 = never.
    pub drop_every: u64,
}

impl Default for EmuConfig {
    fn default() -> Self {
        EmuConfig {
            activation_s: 0.5,
            object_at: None,
            exception_every: 0,
            drop_every: 0,
        }
    }
}

/// The gripper's state and motion.
#[derive(Clone, Debug)]
pub struct GripperModel {
    cfg: EmuConfig,
    out: [u16; REGISTERS],
    positions: [f64; 3],
    detection: [u8; 3],
    activating_for: Option<f64>,
    active: bool,
    fault: u8,
}

impl GripperModel {
    /// A gripper just powered on: not activated, fingers open.
    pub fn new(cfg: EmuConfig) -> GripperModel {
        GripperModel {
            cfg,
            out: [0; REGISTERS],
            positions: [0.0; 3],
            detection: [0; 3],
            activating_for: None,
            active: false,
            fault: 0,
        }
    }

    /// Function 16 on the output registers; `Err(exception code)` out of range.
    pub fn write(&mut self, addr: u16, values: &[u16]) -> Result<(), u8> {
        let end = addr as usize + values.len();
        if end > REGISTERS {
            return Err(modbus::EX_ILLEGAL_ADDRESS);
        }
        self.out[addr as usize..end].copy_from_slice(values);
        Ok(())
    }

    /// Function 3 (`holding`) or 4 on `count` registers from `addr`.
    pub fn read(&self, holding: bool, addr: u16, count: u16, out: &mut Vec<u16>) -> Result<(), u8> {
        let end = addr as usize + count as usize;
        if end > REGISTERS {
            return Err(modbus::EX_ILLEGAL_ADDRESS);
        }
        let regs = if holding {
            self.out
        } else {
            self.status().to_registers()
        };
        out.clear();
        out.extend_from_slice(&regs[addr as usize..end]);
        Ok(())
    }

    /// The input registers' meaning now.
    pub fn status(&self) -> Status {
        let r = Request::from_registers(&self.out);
        let go = r.activate && r.go && self.active;
        let finger = |k: usize| Finger {
            detection: if go { self.detection[k] } else { 0 },
            requested: r.position,
            position: self.positions[k].round().clamp(0.0, 255.0) as u8,
            current: if self.detection[k] == DT_CONTACT_CLOSING {
                r.force / 4
            } else {
                0
            },
        };
        let motion = if !go || self.detection.contains(&0) {
            0
        } else if self.detection.iter().all(|d| *d == DT_AT_REQUEST) {
            3
        } else if self.detection.iter().all(|d| *d == DT_CONTACT_CLOSING) {
            2
        } else {
            1
        };
        Status {
            activated: r.activate,
            mode: r.mode,
            go: r.activate && r.go,
            imc: if self.active {
                3
            } else if self.activating_for.is_some() {
                1
            } else {
                0
            },
            motion,
            fault: self.fault,
            fingers: [finger(0), finger(1), finger(2)],
            scissor: Finger::default(),
        }
    }

    /// Moves time on by `dt` s.
    pub fn advance(&mut self, dt: f64) {
        let r = Request::from_registers(&self.out);
        if !r.activate {
            self.active = false;
            self.activating_for = None;
            self.fault = if r.go { 0x07 } else { 0 };
            self.detection = [0; 3];
            return;
        }
        if !self.active {
            let t = self.activating_for.get_or_insert(0.0);
            *t += dt;
            if *t >= self.cfg.activation_s {
                self.active = true;
                self.activating_for = None;
                self.fault = 0;
            }
            return;
        }
        if !r.go {
            return;
        }
        let target = r.position as f64;
        let speed = 50.0 + 200.0 * r.speed as f64 / 255.0;
        for k in 0..3 {
            let p = self.positions[k];
            let stop_at = match self.cfg.object_at {
                Some(o) if target > o as f64 && p <= o as f64 => o as f64,
                _ => target,
            };
            let step = speed * dt;
            let next = if stop_at > p {
                (p + step).min(stop_at)
            } else {
                (p - step).max(stop_at)
            };
            self.positions[k] = next;
            self.detection[k] = if next != stop_at {
                0
            } else if stop_at != target {
                DT_CONTACT_CLOSING
            } else {
                DT_AT_REQUEST
            };
        }
    }
}

struct Shared {
    model: Mutex<(GripperModel, Instant)>,
    requests: AtomicU64,
    cfg: EmuConfig,
}

/// Binds `addr` (port 0 picks one) and serves on a thread until `stop`;
/// returns the bound address.
pub fn spawn(
    addr: &str,
    cfg: EmuConfig,
    stop: Arc<AtomicBool>,
) -> std::io::Result<(SocketAddr, JoinHandle<()>)> {
    let listener = TcpListener::bind(addr)?;
    let local = listener.local_addr()?;
    listener.set_nonblocking(true)?;
    let shared = Arc::new(Shared {
        model: Mutex::new((GripperModel::new(cfg.clone()), Instant::now())),
        requests: AtomicU64::new(0),
        cfg,
    });
    let h = std::thread::Builder::new()
        .name("robotiq-emu".into())
        .spawn(move || {
            while !stop.load(Ordering::Relaxed) {
                match listener.accept() {
                    Ok((s, peer)) => {
                        tracing::info!(%peer, "modbus client connected");
                        let shared = shared.clone();
                        let _ = std::thread::Builder::new()
                            .name("robotiq-emu-conn".into())
                            .spawn(move || serve_connection(s, &shared));
                    }
                    Err(e) if e.kind() == std::io::ErrorKind::WouldBlock => {
                        std::thread::sleep(Duration::from_millis(10));
                    }
                    Err(e) => {
                        tracing::warn!(error = %e, "accept failed");
                        std::thread::sleep(Duration::from_millis(50));
                    }
                }
            }
        })?;
    Ok((local, h))
}

fn serve_connection(mut s: TcpStream, shared: &Shared) {
    let _ = s.set_nonblocking(false);
    let _ = s.set_nodelay(true);
    let mut pdu = Vec::with_capacity(256);
    let mut resp = Vec::with_capacity(260);
    let mut regs = Vec::with_capacity(REGISTERS);
    loop {
        let mut head = [0u8; MBAP_LEN];
        if s.read_exact(&mut head).is_err() {
            return;
        }
        let Ok(h) = modbus::parse_header(&head) else {
            tracing::warn!("bad MBAP header; closing");
            return;
        };
        pdu.resize(h.pdu_len, 0);
        if s.read_exact(&mut pdu).is_err() {
            return;
        }
        let n = shared.requests.fetch_add(1, Ordering::Relaxed) + 1;
        if shared.cfg.drop_every > 0 && n.is_multiple_of(shared.cfg.drop_every) {
            tracing::info!(request = n, "dropping the connection (fault injection)");
            return;
        }
        let req = modbus::parse_request(&pdu);
        let fc = pdu.first().copied().unwrap_or(0);
        if shared.cfg.exception_every > 0 && n.is_multiple_of(shared.cfg.exception_every) {
            modbus::exception_response(h.tid, h.unit, fc, modbus::EX_DEVICE_BUSY, &mut resp);
        } else {
            let mut guard = shared.model.lock().unwrap_or_else(|p| p.into_inner());
            let (model, last) = &mut *guard;
            let now = Instant::now();
            model.advance(now.duration_since(*last).as_secs_f64());
            *last = now;
            let res = match &req {
                Pdu::Read { fc, addr, count } => model
                    .read(*fc == modbus::FC_READ_HOLDING, *addr, *count, &mut regs)
                    .map(|_| modbus::read_response(h.tid, h.unit, *fc, &regs, &mut resp)),
                Pdu::Write { addr, values } => model.write(*addr, values).map(|_| {
                    modbus::write_response(h.tid, h.unit, *addr, values.len() as u16, &mut resp)
                }),
                Pdu::Refuse { code, .. } => Err(*code),
            };
            if let Err(code) = res {
                modbus::exception_response(h.tid, h.unit, fc, code, &mut resp);
            }
        }
        if s.write_all(&resp).is_err() {
            return;
        }
    }
}

#[cfg(test)]
#[path = "robotiq_emu_tests.rs"]
mod tests;
