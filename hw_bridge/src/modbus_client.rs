//! [`ModbusClient`]: a Modbus TCP client over `std::net`, blocking with
//! timeouts. Any I/O or framing error drops the connection (the stream may be
//! out of step) and the next call reconnects, so a gripper power cycle or a
//! cable pulled and put back costs only the calls in between. Exceptions
//! keep the connection: the server answered in step.

use crate::error::{Error, Result};
use crate::modbus::{self, Header, MBAP_LEN};
use std::io::{Read, Write};
use std::net::{SocketAddr, TcpStream, ToSocketAddrs};
use std::time::Duration;

/// One server's client (see the module docs).
pub struct ModbusClient {
    addr: String,
    unit: u8,
    timeout: Duration,
    stream: Option<TcpStream>,
    tid: u16,
    buf: Vec<u8>,
    reconnects: u64,
}

impl ModbusClient {
    /// A client of `addr` (`host:port`) and `unit`; connects on first use.
    pub fn new(addr: &str, unit: u8, timeout: Duration) -> ModbusClient {
        ModbusClient {
            addr: addr.to_string(),
            unit,
            timeout,
            stream: None,
            tid: 0,
            buf: Vec::with_capacity(260),
            reconnects: 0,
        }
    }

    /// The server address.
    pub fn addr(&self) -> &str {
        &self.addr
    }

    /// True while a connection is open.
    pub fn connected(&self) -> bool {
        self.stream.is_some()
    }

    /// Connections opened so far (1 after the first, more after drops).
    pub fn connections(&self) -> u64 {
        self.reconnects
    }

    fn io(&self, op: &'static str, source: std::io::Error) -> Error {
        Error::ModbusIo {
            op,
            addr: self.addr.clone(),
            source,
        }
    }

    fn connect(&mut self) -> Result<&mut TcpStream> {
        if self.stream.is_none() {
            let addrs: Vec<SocketAddr> = self
                .addr
                .to_socket_addrs()
                .map_err(|e| self.io("resolve", e))?
                .collect();
            let mut last = std::io::Error::new(std::io::ErrorKind::NotFound, "no address");
            for a in addrs {
                match TcpStream::connect_timeout(&a, self.timeout) {
                    Ok(s) => {
                        s.set_read_timeout(Some(self.timeout))
                            .map_err(|e| self.io("configure", e))?;
                        s.set_write_timeout(Some(self.timeout))
                            .map_err(|e| self.io("configure", e))?;
                        let _ = s.set_nodelay(true);
                        self.stream = Some(s);
                        self.reconnects += 1;
                        break;
                    }
                    Err(e) => last = e,
                }
            }
            if self.stream.is_none() {
                return Err(self.io("connect", last));
            }
        }
        self.stream.as_mut().ok_or_else(|| Error::ModbusFrame {
            reason: "no stream".into(),
        })
    }

    /// Sends the request in `self.buf` and reads one response frame into it;
    /// returns the header. Drops the connection on any failure.
    fn exchange(&mut self) -> Result<Header> {
        let res = self.exchange_inner();
        if let Err(e) = &res {
            if !matches!(e, Error::ModbusException { .. }) {
                self.stream = None;
            }
        }
        res
    }

    fn exchange_inner(&mut self) -> Result<Header> {
        let mut req = std::mem::take(&mut self.buf);
        let res = (|| {
            let s = self.connect()?;
            let r = s.write_all(&req);
            r.map_err(|e| self.io("write", e))?;
            let mut head = [0u8; MBAP_LEN];
            let s = self.connect()?;
            let r = s.read_exact(&mut head);
            r.map_err(|e| self.io("read", e))?;
            let h = modbus::parse_header(&head)?;
            req.clear();
            req.resize(h.pdu_len, 0);
            let s = self.connect()?;
            let r = s.read_exact(&mut req);
            r.map_err(|e| self.io("read", e))?;
            if h.unit != self.unit {
                return Err(Error::ModbusFrame {
                    reason: format!("unit {} answers unit {}", h.unit, self.unit),
                });
            }
            Ok(h)
        })();
        self.buf = req;
        res
    }

    fn next_tid(&mut self) -> u16 {
        self.tid = self.tid.wrapping_add(1);
        self.tid
    }

    /// Function 16: writes `regs` from register `addr`.
    pub fn write_registers(&mut self, addr: u16, regs: &[u16]) -> Result<()> {
        let tid = self.next_tid();
        modbus::write_request(tid, self.unit, addr, regs, &mut self.buf);
        let h = self.exchange()?;
        let res = modbus::parse_write_response(&h, &self.buf, tid, addr, regs.len() as u16);
        self.after(res)
    }

    /// Function 4: reads `out.len()` input registers from `addr`.
    pub fn read_input_registers(&mut self, addr: u16, out: &mut [u16]) -> Result<()> {
        self.read(modbus::FC_READ_INPUT, addr, out)
    }

    /// Function 3: reads `out.len()` holding registers from `addr`.
    pub fn read_holding_registers(&mut self, addr: u16, out: &mut [u16]) -> Result<()> {
        self.read(modbus::FC_READ_HOLDING, addr, out)
    }

    fn read(&mut self, fc: u8, addr: u16, out: &mut [u16]) -> Result<()> {
        let tid = self.next_tid();
        modbus::read_request(tid, self.unit, fc, addr, out.len() as u16, &mut self.buf);
        let h = self.exchange()?;
        let res = modbus::parse_read_response(&h, &self.buf, tid, fc, out);
        self.after(res)
    }

    fn after(&mut self, res: Result<()>) -> Result<()> {
        if matches!(res, Err(Error::ModbusFrame { .. })) {
            self.stream = None;
        }
        res
    }

    /// Closes the connection (the next call reconnects).
    pub fn disconnect(&mut self) {
        self.stream = None;
    }
}
