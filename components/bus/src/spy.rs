//! A terminal spy's model: per channel, the detected type, count, rate and
//! undecodable count, for `tma spy` and for tests that check bus traffic.
//!
//! The type is found from the first 8 bytes (the fingerprint) against every
//! generated type; bytes with an unknown fingerprint or that fail to decode
//! as the type their fingerprint names are undecodable.

use crate::lcm::{BusError, Lcm, SubscriptionId};
use std::collections::{BTreeMap, VecDeque};
use std::sync::{Arc, Mutex};
use std::time::{Duration, Instant};

/// How far back the live rate looks.
const RATE_WINDOW: Duration = Duration::from_secs(2);

/// What the spy knows about one channel.
#[derive(Clone, Debug, PartialEq)]
pub struct ChannelActivity {
    /// Channel name.
    pub channel: String,
    /// The type its messages decode as (`package.name`), or `?` when none does.
    pub type_name: String,
    /// Messages seen.
    pub count: u64,
    /// Messages per second over the last two seconds.
    pub hz: f64,
    /// Messages that did not decode as any known type.
    pub undecodable: u64,
}

#[derive(Default)]
struct Entry {
    type_name: Option<&'static str>,
    count: u64,
    undecodable: u64,
    recent: VecDeque<Instant>,
}

/// Watches every channel of one LCM instance.
pub struct Spy {
    entries: Arc<Mutex<BTreeMap<String, Entry>>>,
    sub: SubscriptionId,
}

impl Spy {
    /// Subscribes to every channel on `lcm`.
    pub fn attach(lcm: &mut Lcm) -> Result<Self, BusError> {
        let entries: Arc<Mutex<BTreeMap<String, Entry>>> = Arc::default();
        let e = entries.clone();
        let sub = lcm.subscribe_raw(".*", move |channel, data, _| {
            let decoded = tma_lcmtypes::type_of(data).filter(|t| (t.describe)(data).is_ok());
            let mut map = e.lock().unwrap_or_else(|p| p.into_inner());
            let entry = map.entry(channel.to_string()).or_default();
            entry.count += 1;
            match decoded {
                Some(t) => entry.type_name = Some(t.name),
                None => entry.undecodable += 1,
            }
            let now = Instant::now();
            entry.recent.push_back(now);
            while entry
                .recent
                .front()
                .is_some_and(|t| now.duration_since(*t) > RATE_WINDOW)
            {
                entry.recent.pop_front();
            }
        })?;
        // Counting is cheap; a spy that drops under load would misreport the bus.
        lcm.set_queue_capacity(sub, 0);
        Ok(Self { entries, sub })
    }

    /// Stops watching.
    pub fn detach(self, lcm: &mut Lcm) {
        lcm.unsubscribe(self.sub);
    }

    /// The table now, sorted by channel. With `over`, rates are count / `over`
    /// (a whole fixed-length run); otherwise over the last two seconds.
    pub fn table(&self, over: Option<Duration>) -> Vec<ChannelActivity> {
        let now = Instant::now();
        let map = self.entries.lock().unwrap_or_else(|p| p.into_inner());
        map.iter()
            .map(|(channel, e)| {
                let hz = match over {
                    Some(d) if d > Duration::ZERO => e.count as f64 / d.as_secs_f64(),
                    _ => {
                        let n = e
                            .recent
                            .iter()
                            .filter(|t| now.duration_since(**t) <= RATE_WINDOW)
                            .count();
                        n as f64 / RATE_WINDOW.as_secs_f64()
                    }
                };
                ChannelActivity {
                    channel: channel.clone(),
                    type_name: e.type_name.unwrap_or("?").to_string(),
                    count: e.count,
                    hz,
                    undecodable: e.undecodable,
                }
            })
            .collect()
    }
}

/// Formats a spy table for a terminal.
pub fn format_table(rows: &[ChannelActivity]) -> String {
    let cw = rows
        .iter()
        .map(|r| r.channel.len())
        .max()
        .unwrap_or(7)
        .max(7);
    let tw = rows
        .iter()
        .map(|r| r.type_name.len())
        .max()
        .unwrap_or(4)
        .max(4);
    let mut out = format!(
        "{:<cw$}  {:<tw$}  {:>8}  {:>8}  {:>11}\n",
        "channel", "type", "count", "Hz", "undecodable"
    );
    for r in rows {
        out += &format!(
            "{:<cw$}  {:<tw$}  {:>8}  {:>8.1}  {:>11}\n",
            r.channel, r.type_name, r.count, r.hz, r.undecodable
        );
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use tma_lcmtypes::tma::Heartbeat;

    #[test]
    fn spy_names_types_and_counts_garbage() {
        let mut lcm = Lcm::new("memq://").unwrap();
        let spy = Spy::attach(&mut lcm).unwrap();
        let hb = Heartbeat {
            name: "x".into(),
            ..Default::default()
        };
        for _ in 0..3 {
            lcm.publish("TMA_HEARTBEAT", &hb).unwrap();
        }
        lcm.publish_raw("JUNK", b"\x01\x02").unwrap();
        lcm.handle_pending().unwrap();
        let t = spy.table(Some(Duration::from_secs(1)));
        assert_eq!(t.len(), 2);
        assert_eq!(t[0].channel, "JUNK");
        assert_eq!((t[0].type_name.as_str(), t[0].undecodable), ("?", 1));
        assert_eq!(t[1].type_name, "tma.heartbeat_t");
        assert_eq!((t[1].count, t[1].undecodable), (3, 0));
        assert!((t[1].hz - 3.0).abs() < 1e-9);
        let text = format_table(&t);
        assert!(text.contains("TMA_HEARTBEAT") && text.contains("tma.heartbeat_t"));
    }
}
