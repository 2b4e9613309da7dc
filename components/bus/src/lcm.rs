//! The safe LCM handle: open a URL, publish typed messages, subscribe typed
//! handlers or inboxes, handle with a timeout, poll on the file descriptor.
//!
//! Bytes that do not decode as the subscribed type are counted per channel
//! ([`Lcm::stats`]) and logged with the channel name; they never panic and
//! never stop the loop.

use crate::ffi;
use crate::stats::Stats;
use std::collections::HashMap;
use std::ffi::{c_char, c_void, CStr, CString};
use std::os::fd::RawFd;
use std::panic::{catch_unwind, AssertUnwindSafe};
use std::ptr::NonNull;
use std::sync::mpsc;
use std::sync::Arc;
use std::time::Duration;
use tma_lcmtypes::Message;

/// The URL used when neither `--lcm-url` nor `LCM_DEFAULT_URL` is given: local only.
pub const DEFAULT_URL: &str = "udpm://239.255.76.67:7667?ttl=0";

/// LCM's limit on channel names.
pub const MAX_CHANNEL_LEN: usize = 63;

/// The URL to open when none is given: `LCM_DEFAULT_URL`, else [`DEFAULT_URL`].
pub fn url_from_env() -> String {
    std::env::var("LCM_DEFAULT_URL")
        .ok()
        .filter(|u| !u.trim().is_empty())
        .unwrap_or_else(|| DEFAULT_URL.to_string())
}

/// What went wrong talking to LCM.
#[derive(Debug, thiserror::Error)]
pub enum BusError {
    /// `lcm_create` refused the URL.
    #[error("cannot open LCM at {url:?}: check the URL's provider and options; for udpm:// a multicast route must exist (`ip route add 224.0.0.0/4 dev lo`)")]
    Open {
        /// The URL given.
        url: String,
    },
    /// A channel name LCM cannot carry.
    #[error("channel name {channel:?}: {reason}")]
    Channel {
        /// The name given.
        channel: String,
        /// What is wrong with it.
        reason: &'static str,
    },
    /// `lcm_publish` failed.
    #[error("publishing on {channel} over {url} failed")]
    Publish {
        /// The channel.
        channel: String,
        /// The URL of the handle.
        url: String,
    },
    /// The message is inconsistent (an array's length disagrees with its size field, …).
    #[error("not publishing {type_name} on {channel}: {source}")]
    Encode {
        /// The channel.
        channel: String,
        /// The message type.
        type_name: &'static str,
        /// What the encoder refused.
        source: tma_lcmtypes::EncodeError,
    },
    /// `lcm_subscribe` failed (e.g. a regex LCM cannot compile).
    #[error("subscribing to {pattern:?} failed (LCM takes a POSIX regular expression, matched against the whole channel name)")]
    Subscribe {
        /// The channel or pattern.
        pattern: String,
    },
    /// `lcm_handle_timeout` reported an error (e.g. the end of a replayed log file).
    #[error("receiving on {url} failed (for file:// this is the end of the log)")]
    Handle {
        /// The URL of the handle.
        url: String,
    },
}

struct Raw(NonNull<ffi::lcm_t>);

// SAFETY: LCM's C core guards its internal state with its own mutexes;
// `lcm_publish` may be called from any thread while another thread is in
// `lcm_handle`. `lcm_handle` and subscription changes stay on the owner of
// the `Lcm` (they take `&mut self`).
unsafe impl Send for Raw {}
// SAFETY: see above; the only `&self` operation reachable from a shared
// `Publisher` is `lcm_publish`, which is thread-safe.
unsafe impl Sync for Raw {}

/// How long [`Lcm::handle_pending`] keeps dispatching once it has handled
/// [`PENDING_MIN`] messages.
pub const PENDING_BUDGET: Duration = Duration::from_millis(5);

/// The messages [`Lcm::handle_pending`] handles (if waiting) whatever the
/// time: one slow handler cannot cut a drain to a single message.
pub const PENDING_MIN: usize = 32;

impl Drop for Raw {
    fn drop(&mut self) {
        // SAFETY: the pointer came from `lcm_create` and is destroyed once,
        // after every `Lcm`/`Publisher` holding it is gone.
        unsafe { ffi::lcm_destroy(self.0.as_ptr()) }
    }
}

/// A cloneable, thread-safe handle that can only publish.
///
/// Heartbeat threads and worker threads get one of these while the owning
/// [`Lcm`] keeps receiving.
#[derive(Clone)]
pub struct Publisher {
    raw: Arc<Raw>,
    url: Arc<str>,
}

impl Publisher {
    /// Encodes `msg` and publishes it on `channel`.
    pub fn publish<M: Message>(&self, channel: &str, msg: &M) -> Result<(), BusError> {
        let bytes = msg.encode().map_err(|source| BusError::Encode {
            channel: channel.to_string(),
            type_name: M::TYPE_NAME,
            source,
        })?;
        self.publish_raw(channel, &bytes)
    }

    /// Publishes raw bytes (already encoded, or deliberately not, in tests).
    pub fn publish_raw(&self, channel: &str, data: &[u8]) -> Result<(), BusError> {
        let c = channel_cstring(channel)?;
        // SAFETY: `raw` is a live lcm_t; `c` and `data` outlive the call,
        // which copies the bytes before returning.
        let rc = unsafe {
            ffi::lcm_publish(
                self.raw.0.as_ptr(),
                c.as_ptr(),
                data.as_ptr() as *const c_void,
                data.len() as u32,
            )
        };
        if rc == 0 {
            Ok(())
        } else {
            Err(BusError::Publish {
                channel: channel.to_string(),
                url: self.url.to_string(),
            })
        }
    }

    /// The URL this handle was opened with.
    pub fn url(&self) -> &str {
        &self.url
    }
}

/// Identifies a subscription for [`Lcm::unsubscribe`].
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct SubscriptionId(u64);

/// One received message, decoded.
#[derive(Clone, Debug)]
pub struct Received<M> {
    /// The channel it arrived on (useful with pattern subscriptions).
    pub channel: String,
    /// When LCM received it, µs since the epoch.
    pub recv_utime: i64,
    /// The message.
    pub msg: M,
}

/// Messages LCM may queue per subscription before it drops new ones.
/// LCM's own default, 30, is about 1 ms of a simulation at 50× real time
/// (its `ARM_STATUS` alone is 400 messages per simulated second), so a
/// subscriber that paused for a millisecond lost messages.
pub const QUEUE_CAPACITY: usize = 10_000;

type RawHandler = Box<dyn FnMut(&str, &[u8], i64) + Send>;

struct Subscription {
    raw: *mut ffi::lcm_subscription_t,
    // Boxed twice so the pointer given to C stays put while the map moves.
    handler: *mut RawHandler,
}

// SAFETY: the subscription pointer is only touched by the owning `Lcm`
// (`&mut self`), and the handler it points to is `Send`.
unsafe impl Send for Subscription {}

/// An open LCM instance: publishes, subscribes and receives.
///
/// Not `Sync`: receiving (`handle*`) and (un)subscribing need `&mut self`;
/// hand a [`Publisher`] to other threads instead.
pub struct Lcm {
    publisher: Publisher,
    subs: HashMap<SubscriptionId, Subscription>,
    next_id: u64,
    stats: Arc<Stats>,
}

impl Lcm {
    /// Opens `url` (`udpm://…`, `memq://`, `file://PATH?mode=r|w&speed=…`).
    pub fn new(url: &str) -> Result<Self, BusError> {
        let c = CString::new(url).map_err(|_| BusError::Open {
            url: url.to_string(),
        })?;
        // SAFETY: `c` is a valid NUL-terminated string for the call.
        let ptr = unsafe { ffi::lcm_create(c.as_ptr()) };
        let raw = NonNull::new(ptr).ok_or_else(|| BusError::Open {
            url: url.to_string(),
        })?;
        Ok(Self {
            publisher: Publisher {
                raw: Arc::new(Raw(raw)),
                url: url.into(),
            },
            subs: HashMap::new(),
            next_id: 0,
            stats: Arc::new(Stats::default()),
        })
    }

    /// Opens the URL from `LCM_DEFAULT_URL`, or the local default.
    pub fn from_env() -> Result<Self, BusError> {
        Self::new(&url_from_env())
    }

    /// A thread-safe publishing handle sharing this instance.
    pub fn publisher(&self) -> Publisher {
        self.publisher.clone()
    }

    /// The URL this instance was opened with.
    pub fn url(&self) -> &str {
        self.publisher.url()
    }

    /// Encodes `msg` and publishes it on `channel`.
    pub fn publish<M: Message>(&self, channel: &str, msg: &M) -> Result<(), BusError> {
        self.publisher.publish(channel, msg)
    }

    /// Publishes raw bytes.
    pub fn publish_raw(&self, channel: &str, data: &[u8]) -> Result<(), BusError> {
        self.publisher.publish_raw(channel, data)
    }

    /// Per-channel receive counts and undecodable counts.
    pub fn stats(&self) -> Arc<Stats> {
        self.stats.clone()
    }

    /// Calls `handler(channel, bytes, recv_utime)` for every message on
    /// channels matching `pattern` (a channel name or a POSIX regex over the
    /// whole name, as LCM takes it).
    pub fn subscribe_raw(
        &mut self,
        pattern: &str,
        handler: impl FnMut(&str, &[u8], i64) + Send + 'static,
    ) -> Result<SubscriptionId, BusError> {
        let c = CString::new(pattern).map_err(|_| BusError::Channel {
            channel: pattern.to_string(),
            reason: "contains a NUL byte",
        })?;
        let stats = self.stats.clone();
        let mut handler = handler;
        let wrapped: RawHandler = Box::new(move |ch: &str, data: &[u8], t: i64| {
            stats.received(ch);
            handler(ch, data, t)
        });
        let boxed: *mut RawHandler = Box::into_raw(Box::new(wrapped));
        // SAFETY: the lcm_t is live; `boxed` stays valid until unsubscribe
        // or drop, which unsubscribe from C before freeing it.
        let raw = unsafe {
            ffi::lcm_subscribe(
                self.publisher.raw.0.as_ptr(),
                c.as_ptr(),
                Some(trampoline),
                boxed as *mut c_void,
            )
        };
        if raw.is_null() {
            // SAFETY: C did not keep the pointer; we still own the box.
            drop(unsafe { Box::from_raw(boxed) });
            return Err(BusError::Subscribe {
                pattern: pattern.to_string(),
            });
        }
        // SAFETY: `raw` is the live subscription just returned by lcm_subscribe.
        unsafe { ffi::lcm_subscription_set_queue_capacity(raw, QUEUE_CAPACITY as i32) };
        let id = SubscriptionId(self.next_id);
        self.next_id += 1;
        self.subs.insert(
            id,
            Subscription {
                raw,
                handler: boxed,
            },
        );
        Ok(id)
    }

    /// Calls `handler` with every message of type `M` on channels matching
    /// `pattern`. Bytes that do not decode as `M` are counted and logged.
    pub fn subscribe<M: Message + 'static>(
        &mut self,
        pattern: &str,
        mut handler: impl FnMut(Received<M>) + Send + 'static,
    ) -> Result<SubscriptionId, BusError> {
        let stats = self.stats.clone();
        self.subscribe_raw(pattern, move |ch, data, t| match M::decode(data) {
            Ok(msg) => handler(Received {
                channel: ch.to_string(),
                recv_utime: t,
                msg,
            }),
            Err(e) => stats.undecodable(ch, M::TYPE_NAME, &e),
        })
    }

    /// Like [`Lcm::subscribe`], but queues decoded messages in an inbox the
    /// caller drains after [`Lcm::handle_timeout`].
    pub fn inbox<M: Message + Send + 'static>(
        &mut self,
        pattern: &str,
    ) -> Result<(SubscriptionId, mpsc::Receiver<Received<M>>), BusError> {
        let (tx, rx) = mpsc::channel();
        let id = self.subscribe::<M>(pattern, move |r| {
            // The receiver may be gone; dropping the message is then right.
            let _ = tx.send(r);
        })?;
        Ok((id, rx))
    }

    /// How many received messages LCM may hold for subscription `id` before
    /// it drops new ones; 0 means no limit (for record-everything
    /// subscribers whose handlers are cheap). Unknown ids are ignored.
    pub fn set_queue_capacity(&mut self, id: SubscriptionId, messages: usize) {
        if let Some(sub) = self.subs.get(&id) {
            let n = messages.min(i32::MAX as usize) as i32;
            // SAFETY: `sub.raw` is a live subscription of this lcm_t.
            unsafe { ffi::lcm_subscription_set_queue_capacity(sub.raw, n) };
        }
    }

    /// Removes a subscription; its handler is dropped. Unknown ids are ignored.
    pub fn unsubscribe(&mut self, id: SubscriptionId) {
        if let Some(sub) = self.subs.remove(&id) {
            self.release(sub);
        }
    }

    fn release(&mut self, sub: Subscription) {
        // SAFETY: `sub.raw` belongs to this lcm_t and is unsubscribed once;
        // after that C no longer calls the handler, so freeing it is sound.
        unsafe {
            ffi::lcm_unsubscribe(self.publisher.raw.0.as_ptr(), sub.raw);
            drop(Box::from_raw(sub.handler));
        }
    }

    /// Waits up to `timeout` for one message and dispatches it.
    /// Returns whether a message was handled.
    pub fn handle_timeout(&mut self, timeout: Duration) -> Result<bool, BusError> {
        let ms = timeout.as_millis().min(i32::MAX as u128) as i32;
        // SAFETY: the lcm_t is live and only this `&mut self` dispatches.
        let rc = unsafe { ffi::lcm_handle_timeout(self.publisher.raw.0.as_ptr(), ms) };
        match rc {
            0 => Ok(false),
            r if r > 0 => Ok(true),
            // A signal (SIGINT/SIGTERM on the way to a clean stop) interrupted the wait.
            _ if std::io::Error::last_os_error().kind() == std::io::ErrorKind::Interrupted => {
                Ok(false)
            }
            _ => Err(BusError::Handle {
                url: self.url().to_string(),
            }),
        }
    }

    /// Dispatches the messages already waiting, the first [`PENDING_MIN`]
    /// of them and then more for up to [`PENDING_BUDGET`], and returns how
    /// many: a sender faster than the handlers (a sim bridge racing at
    /// `--speed max`) cannot hold the caller here.
    pub fn handle_pending(&mut self) -> Result<usize, BusError> {
        let end = std::time::Instant::now() + PENDING_BUDGET;
        let mut n = 0;
        while (n < PENDING_MIN || std::time::Instant::now() < end)
            && self.handle_timeout(Duration::ZERO)?
        {
            n += 1;
        }
        Ok(n)
    }

    /// Keeps handling until `deadline_after` has passed; returns how many were handled.
    pub fn handle_for(&mut self, deadline_after: Duration) -> Result<usize, BusError> {
        let end = std::time::Instant::now() + deadline_after;
        let mut n = 0;
        loop {
            let left = end.saturating_duration_since(std::time::Instant::now());
            if left.is_zero() {
                return Ok(n);
            }
            if self.handle_timeout(left.min(Duration::from_millis(50)))? {
                n += 1;
            }
        }
    }

    /// The file descriptor that becomes readable when a message waits, for poll loops.
    pub fn fileno(&self) -> RawFd {
        // SAFETY: the lcm_t is live.
        unsafe { ffi::lcm_get_fileno(self.publisher.raw.0.as_ptr()) }
    }
}

impl Drop for Lcm {
    fn drop(&mut self) {
        let subs: Vec<_> = self.subs.drain().map(|(_, s)| s).collect();
        for s in subs {
            self.release(s);
        }
    }
}

unsafe extern "C" fn trampoline(
    rbuf: *const ffi::lcm_recv_buf_t,
    channel: *const c_char,
    user: *mut c_void,
) {
    if rbuf.is_null() || channel.is_null() || user.is_null() {
        return;
    }
    // SAFETY: LCM passes the user pointer given at subscribe time (a live
    // `RawHandler` box) and a receive buffer valid for this call.
    let (handler, rbuf) = unsafe { (&mut *(user as *mut RawHandler), &*rbuf) };
    let data: &[u8] = if rbuf.data.is_null() || rbuf.data_size == 0 {
        &[]
    } else {
        // SAFETY: `data` points to `data_size` bytes owned by LCM for this call.
        unsafe { std::slice::from_raw_parts(rbuf.data as *const u8, rbuf.data_size as usize) }
    };
    // SAFETY: LCM passes a NUL-terminated channel name.
    let ch = unsafe { CStr::from_ptr(channel) }.to_string_lossy();
    let t = rbuf.recv_utime;
    // A panicking handler must not unwind into C; it is logged and the loop goes on.
    if catch_unwind(AssertUnwindSafe(|| handler(&ch, data, t))).is_err() {
        tracing::error!(channel = %ch, "a message handler panicked; message dropped");
    }
}

fn channel_cstring(channel: &str) -> Result<CString, BusError> {
    let bad = |reason| BusError::Channel {
        channel: channel.to_string(),
        reason,
    };
    if channel.is_empty() {
        return Err(bad("is empty"));
    }
    if channel.len() > MAX_CHANNEL_LEN {
        return Err(bad("is longer than LCM's 63 characters"));
    }
    CString::new(channel).map_err(|_| bad("contains a NUL byte"))
}

#[cfg(test)]
#[path = "lcm_tests.rs"]
mod tests;
