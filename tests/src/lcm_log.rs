//! Reading LCM log files (what `lcm-logger` writes, `lcm-logplayer` reads),
//! so a test can hold a recording to what was on the bus.
//!
//! The format (LCM's `eventlog.c`), every number big-endian: per event the
//! sync word `0xEDA1DA01`, u64 event number, u64 timestamp (µs), u32 channel
//! length, u32 data length, the channel, the data.

use crate::processes::Processes;
use crate::recorder::Recorder;
use std::path::Path;
use std::time::{Duration, Instant};

/// Starts `lcm-logger` on `url` into `path` as `logger` among `procs`, and
/// returns once it records: a heartbeat published on `probe` (a channel of
/// the caller's, to leave out of what it compares) reached the file, which
/// the logger flushes every 100 ms.
pub fn start_logger(procs: &mut Processes, bus: &Recorder, url: &str, path: &Path, probe: &str) {
    let file = path.display().to_string();
    procs.spawn_program(
        "logger",
        "lcm-logger",
        &["-f", &format!("--lcm-url={url}"), &file],
    );
    let beat = tma_lcmtypes::tma::Heartbeat {
        name: "probe".into(),
        ..Default::default()
    };
    let end = Instant::now() + Duration::from_secs(20);
    while !read(path).is_ok_and(|ev| ev.iter().any(|e| e.channel == probe)) {
        assert!(
            Instant::now() < end,
            "lcm-logger never logged: {}",
            procs.stderr_of("logger")
        );
        bus.publish(probe, &beat);
        std::thread::sleep(Duration::from_millis(100));
    }
}

/// One logged message.
#[derive(Clone, Debug, PartialEq)]
pub struct LogEvent {
    /// Event number as the logger counted it.
    pub number: u64,
    /// When the logger received it, µs since the epoch.
    pub utime: i64,
    /// Channel name.
    pub channel: String,
    /// The message bytes.
    pub data: Vec<u8>,
}

const SYNC: u32 = 0xEDA1_DA01;

/// Every event of the log at `path`; an error names the byte offset of a bad event.
pub fn read(path: &Path) -> Result<Vec<LogEvent>, String> {
    let bytes = std::fs::read(path).map_err(|e| format!("{}: {e}", path.display()))?;
    let mut events = Vec::new();
    let mut at = 0usize;
    let bad = |at: usize, what: &str| format!("{}: event at byte {at}: {what}", path.display());
    while at < bytes.len() {
        let header = bytes
            .get(at..at + 28)
            .ok_or_else(|| bad(at, "truncated header"))?;
        let u32_at = |i: usize| u32::from_be_bytes(header[i..i + 4].try_into().expect("4 bytes"));
        let u64_at = |i: usize| u64::from_be_bytes(header[i..i + 8].try_into().expect("8 bytes"));
        if u32_at(0) != SYNC {
            return Err(bad(at, "no sync word 0xEDA1DA01"));
        }
        let (channel_len, data_len) = (u32_at(20) as usize, u32_at(24) as usize);
        let body = bytes
            .get(at + 28..at + 28 + channel_len + data_len)
            .ok_or_else(|| bad(at, "truncated channel or data"))?;
        let channel = String::from_utf8(body[..channel_len].to_vec())
            .map_err(|_| bad(at, "channel is not UTF-8"))?;
        events.push(LogEvent {
            number: u64_at(4),
            utime: u64_at(12) as i64,
            channel,
            data: body[channel_len..].to_vec(),
        });
        at += 28 + channel_len + data_len;
    }
    Ok(events)
}
