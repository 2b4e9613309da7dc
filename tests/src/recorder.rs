//! [`Recorder`]: every message on a test's URL, recorded in a background
//! thread, to wait for what a test expects and to look back at all of it.

use crate::signing::{self, Addressee};
use std::collections::HashMap;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{Arc, Mutex};
use std::thread::JoinHandle;
use std::time::{Duration, Instant};
use tma_bus::Lcm;
use tma_lcmtypes::channels;
use tma_lcmtypes::tma::{ArmStatus, Heartbeat};
use tma_lcmtypes::Message;

/// One recorded message.
#[derive(Clone, Debug)]
pub struct Recorded {
    /// Channel name.
    pub channel: String,
    /// The raw bytes.
    pub data: Vec<u8>,
    /// When it arrived.
    pub at: Instant,
}

/// Records every message on a URL in a background thread.
pub struct Recorder {
    log: Arc<Mutex<Vec<Recorded>>>,
    lcm_url: String,
    stop: Arc<AtomicBool>,
    thread: Option<JoinHandle<()>>,
    publisher: tma_bus::Publisher,
}

impl Recorder {
    /// Starts recording on `url`.
    pub fn start(url: &str) -> Self {
        let mut lcm = Lcm::new(url).unwrap_or_else(|e| panic!("recorder: {e}"));
        let log: Arc<Mutex<Vec<Recorded>>> = Arc::default();
        let l = log.clone();
        let sub = lcm
            .subscribe_raw(".*", move |ch, data, _| {
                l.lock().expect("recorder lock").push(Recorded {
                    channel: ch.to_string(),
                    data: data.to_vec(),
                    at: Instant::now(),
                })
            })
            .expect("subscribe all");
        // Tests compare exact counts; recording must not drop under load.
        lcm.set_queue_capacity(sub, 0);
        let publisher = lcm.publisher();
        let stop = Arc::new(AtomicBool::new(false));
        let s = stop.clone();
        let thread = std::thread::spawn(move || {
            while !s.load(Ordering::Relaxed) {
                if lcm.handle_timeout(Duration::from_millis(20)).is_err() {
                    return;
                }
            }
        });
        Self {
            log,
            lcm_url: url.to_string(),
            stop,
            thread: Some(thread),
            publisher,
        }
    }

    /// The URL recorded.
    pub fn url(&self) -> &str {
        &self.lcm_url
    }

    /// Publishes on the recorded bus (typed). A command (`ARM_TRAJECTORY_*`,
    /// `GRIPPER_COMMAND_*`, `TMA_ESTOP`, `TMA_TASK_REQUEST`) not signed yet
    /// is signed with the test key for its addressee's session, as the
    /// cell's own senders do ([`crate::signing`]); [`Recorder::publish_unsigned`] does not.
    pub fn publish<M: Message>(&self, channel: &str, msg: &M) {
        let bytes = msg.encode().unwrap_or_else(|e| panic!("encode: {e}"));
        for b in signing::signed(channel, bytes, |a| self.sessions(a)) {
            self.publish_raw(channel, &b);
        }
    }

    /// Publishes `msg` as it is, signed or not.
    pub fn publish_unsigned<M: Message>(&self, channel: &str, msg: &M) {
        self.publisher
            .publish(channel, msg)
            .unwrap_or_else(|e| panic!("publish: {e}"))
    }

    /// The sessions a command to `a` names, waiting up to
    /// [`signing::SESSION_WAIT`] for one to be heard (none: empty).
    pub fn sessions(&self, a: &Addressee) -> Vec<i64> {
        signing::wait_for(|| {
            let found: Vec<i64> = match a {
                Addressee::Arm(arm) => self.bridge_session(arm).into_iter().collect(),
                Addressee::Bridges => {
                    let mut all: Vec<i64> = channels::ARMS
                        .iter()
                        .filter_map(|arm| self.bridge_session(arm))
                        .collect();
                    all.sort();
                    all.dedup();
                    all
                }
                Addressee::TaskPlanner => {
                    self.process_session("task-planner").into_iter().collect()
                }
            };
            Some(found).filter(|f| !f.is_empty())
        })
        .unwrap_or_default()
    }

    /// The latest session of `arm`'s bridge in its `ARM_STATUS_<ARM>`.
    pub fn bridge_session(&self, arm: &str) -> Option<i64> {
        let ch = channels::arm_status(arm);
        self.latest(|r| {
            (r.channel == ch)
                .then(|| ArmStatus::decode(&r.data).ok())
                .flatten()
                .map(|s| s.session)
                .filter(|s| *s != 0)
        })
    }

    /// The latest session of a process whose name contains `part`.
    pub fn process_session(&self, part: &str) -> Option<i64> {
        self.latest(|r| {
            (r.channel == channels::HEARTBEAT)
                .then(|| Heartbeat::decode(&r.data).ok())
                .flatten()
                .filter(|h| h.name.contains(part) && h.session != 0)
                .map(|h| h.session)
        })
    }

    /// The first `Some` of `f` over the recorded messages, newest first.
    pub fn latest<T>(&self, f: impl Fn(&Recorded) -> Option<T>) -> Option<T> {
        let log = self.log.lock().expect("recorder lock");
        log.iter().rev().find_map(f)
    }

    /// Publishes raw bytes on the recorded bus.
    pub fn publish_raw(&self, channel: &str, data: &[u8]) {
        self.publisher
            .publish_raw(channel, data)
            .unwrap_or_else(|e| panic!("publish: {e}"))
    }

    /// Every message of `channel` decoded as `M` so far (undecodable ones skipped).
    pub fn decoded<M: Message>(&self, channel: &str) -> Vec<M> {
        let log = self.log.lock().expect("recorder lock");
        log.iter()
            .filter(|r| r.channel == channel)
            .filter_map(|r| M::decode(&r.data).ok())
            .collect()
    }

    /// How many messages each channel carried so far.
    pub fn counts(&self) -> HashMap<String, usize> {
        let mut m = HashMap::new();
        for r in self.log.lock().expect("recorder lock").iter() {
            *m.entry(r.channel.clone()).or_insert(0) += 1;
        }
        m
    }

    /// How many messages `channel` carried so far.
    pub fn count(&self, channel: &str) -> usize {
        let log = self.log.lock().expect("recorder lock");
        log.iter().filter(|r| r.channel == channel).count()
    }

    /// Forgets everything recorded so far, to look only at what comes next.
    pub fn clear(&self) {
        self.log.lock().expect("recorder lock").clear();
    }

    /// A copy of everything recorded so far.
    pub fn all(&self) -> Vec<Recorded> {
        self.log.lock().expect("recorder lock").clone()
    }

    /// Waits until a message on `channel` decodes as `M` and satisfies `pred`
    /// (the first such one since the start, or since [`Recorder::clear`]);
    /// returns it. Each message is decoded and judged once, as it arrives.
    pub fn wait_for<M: Message>(
        &self,
        channel: &str,
        timeout: Duration,
        pred: impl Fn(&M) -> bool,
    ) -> Option<M> {
        let end = Instant::now() + timeout;
        let mut next = 0;
        loop {
            // Copy out what is new, so `pred` may look at the recorder itself.
            let fresh: Vec<Vec<u8>> = {
                let log = self.log.lock().expect("recorder lock");
                let new = log[next.min(log.len())..]
                    .iter()
                    .filter(|r| r.channel == channel)
                    .map(|r| r.data.clone())
                    .collect();
                next = log.len();
                new
            };
            if let Some(m) = fresh
                .iter()
                .filter_map(|d| M::decode(d).ok())
                .find(|m| pred(m))
            {
                return Some(m);
            }
            if Instant::now() >= end {
                return None;
            }
            std::thread::sleep(Duration::from_millis(10));
        }
    }

    /// Publishes `msg` on `out`, and again every `every` (the peer may not
    /// have subscribed yet, or may refuse it while busy), until a message on
    /// `channel` satisfies `pred` as in [`Recorder::wait_for`], or `timeout`.
    pub fn publish_until<M: Message, R: Message>(
        &self,
        out: &str,
        msg: &M,
        every: Duration,
        channel: &str,
        timeout: Duration,
        pred: impl Fn(&R) -> bool,
    ) -> Option<R> {
        let end = Instant::now() + timeout;
        loop {
            self.publish(out, msg);
            let left = end.saturating_duration_since(Instant::now());
            if let Some(r) = self.wait_for(channel, every.min(left), &pred) {
                return Some(r);
            }
            if Instant::now() >= end {
                return None;
            }
        }
    }

    /// Waits for a heartbeat of the process named `name` with state `state` (any state if `None`).
    pub fn wait_heartbeat(&self, name: &str, state: Option<&str>, timeout: Duration) -> bool {
        self.wait_for::<tma_lcmtypes::tma::Heartbeat>(
            tma_lcmtypes::channels::HEARTBEAT,
            timeout,
            |h| h.name == name && state.is_none_or(|s| h.state == s),
        )
        .is_some()
    }
}

impl Drop for Recorder {
    fn drop(&mut self) {
        self.stop.store(true, Ordering::Relaxed);
        if let Some(t) = self.thread.take() {
            let _ = t.join();
        }
    }
}
