//! Per-channel receive and undecodable counts, shared by every subscription of one [`crate::Lcm`].

use std::collections::BTreeMap;
use std::sync::Mutex;
use tma_lcmtypes::DecodeError;

/// Counts for one channel.
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct ChannelCounts {
    /// Messages that arrived (once per subscription that matched).
    pub received: u64,
    /// Messages that did not decode as the subscribed type.
    pub undecodable: u64,
    /// The last decode error, with the type it was decoded as.
    pub last_error: Option<String>,
}

/// Receive statistics by channel name.
#[derive(Debug, Default)]
pub struct Stats {
    by_channel: Mutex<BTreeMap<String, ChannelCounts>>,
}

/// Undecodable messages logged per channel before logging thins out.
const LOG_FIRST: u64 = 5;

impl Stats {
    pub(crate) fn received(&self, channel: &str) {
        self.with(channel, |c| c.received += 1);
    }

    pub(crate) fn undecodable(&self, channel: &str, type_name: &str, err: &DecodeError) {
        let n = self.with(channel, |c| {
            c.undecodable += 1;
            c.last_error = Some(format!("as {type_name}: {err}"));
            c.undecodable
        });
        // `n % 1000`: `is_multiple_of` is newer than the workspace's rust-version (1.80).
        #[allow(clippy::manual_is_multiple_of)]
        let every_thousandth = n % 1000 == 0;
        if n <= LOG_FIRST || every_thousandth {
            tracing::warn!(channel, type_name, count = n, error = %err, "undecodable message dropped");
        }
    }

    fn with<R>(&self, channel: &str, f: impl FnOnce(&mut ChannelCounts) -> R) -> R {
        // A poisoned lock only means a handler panicked mid-count; the counts stay usable.
        let mut map = self.by_channel.lock().unwrap_or_else(|p| p.into_inner());
        f(map.entry(channel.to_string()).or_default())
    }

    /// Undecodable messages over every channel.
    pub fn undecodable_total(&self) -> u64 {
        let map = self.by_channel.lock().unwrap_or_else(|p| p.into_inner());
        map.values().map(|c| c.undecodable).sum()
    }

    /// The counts of one channel (zero when nothing arrived).
    pub fn channel(&self, channel: &str) -> ChannelCounts {
        let map = self.by_channel.lock().unwrap_or_else(|p| p.into_inner());
        map.get(channel).cloned().unwrap_or_default()
    }

    /// A copy of every channel's counts, sorted by channel name.
    pub fn snapshot(&self) -> BTreeMap<String, ChannelCounts> {
        self.by_channel
            .lock()
            .unwrap_or_else(|p| p.into_inner())
            .clone()
    }

    /// Undecodable messages over all channels.
    pub fn total_undecodable(&self) -> u64 {
        self.snapshot().values().map(|c| c.undecodable).sum()
    }
}
