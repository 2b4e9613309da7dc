//! The component runtime every TMA process shares: common flags, logging,
//! a `TMA_HEARTBEAT` every 0.2 s, and clean shutdown on SIGINT/SIGTERM.
//!
//! A process builds its library object, then hands it bus traffic from
//! [`Component::spin`]; the same library runs in-process without any of this.

use crate::lcm::{url_from_env, BusError, Lcm, Publisher};
use std::sync::atomic::{AtomicBool, AtomicI64, Ordering};
use std::sync::{Arc, Mutex, Once};
use std::thread::JoinHandle;
use std::time::{Duration, Instant, SystemTime, UNIX_EPOCH};
use tma_lcmtypes::channels;
use tma_lcmtypes::tma::Heartbeat;

/// How often every process says it is alive.
pub const HEARTBEAT_PERIOD: Duration = Duration::from_millis(200);

/// Flags every process takes.
#[derive(clap::Args, Clone, Debug, Default)]
pub struct CommonArgs {
    /// LCM URL [default: $LCM_DEFAULT_URL, else udpm://239.255.76.67:7667?ttl=0]
    #[arg(long)]
    pub lcm_url: Option<String>,
    /// Process name in heartbeats and logs [default: the program's own]
    #[arg(long)]
    pub name: Option<String>,
    /// Log filter (tracing env-filter syntax), overridden by RUST_LOG
    #[arg(long, default_value = "info")]
    pub log: String,
}

impl CommonArgs {
    /// The LCM URL to open: the flag, else the environment, else the default.
    pub fn url(&self) -> String {
        self.lcm_url.clone().unwrap_or_else(url_from_env)
    }
}

/// Microseconds since the epoch, as every message's `utime`.
pub fn now_utime() -> i64 {
    SystemTime::now()
        .duration_since(UNIX_EPOCH)
        .map(|d| d.as_micros() as i64)
        .unwrap_or(0)
}

/// Fills `buf` from the operating system's random source.
pub fn os_random(buf: &mut [u8]) -> std::io::Result<()> {
    use std::io::Read;
    std::fs::File::open("/dev/urandom")?.read_exact(buf)
}

/// A fresh boot nonce: positive, never 0 (0 is "no session").
pub fn new_session() -> i64 {
    let mut b = [0u8; 8];
    if os_random(&mut b).is_err() {
        // No /dev/urandom: time and pid still differ between boots.
        b = (now_utime() ^ (i64::from(std::process::id()) << 40)).to_le_bytes();
    }
    (i64::from_le_bytes(b) & i64::MAX).max(1)
}

/// Starts `tracing` output to stderr once per process.
pub fn init_logging(filter: &str) {
    static ONCE: Once = Once::new();
    ONCE.call_once(|| {
        let filter = tracing_subscriber::EnvFilter::try_from_default_env()
            .or_else(|_| tracing_subscriber::EnvFilter::try_new(filter))
            .unwrap_or_else(|_| tracing_subscriber::EnvFilter::new("info"));
        let _ = tracing_subscriber::fmt()
            .with_env_filter(filter)
            .with_writer(std::io::stderr)
            .with_target(false)
            .try_init();
    });
}

/// A running process on the bus: its LCM handle, heartbeat and shutdown flag.
pub struct Component {
    /// The process's LCM instance.
    pub lcm: Lcm,
    name: String,
    session: i64,
    refused: Arc<AtomicI64>,
    state: Arc<Mutex<String>>,
    stop: Arc<AtomicBool>,
    heartbeat: Option<JoinHandle<()>>,
    started: Instant,
}

impl Component {
    /// Initialises logging, opens the bus, installs SIGINT/SIGTERM handlers
    /// (a second Ctrl-C exits at once) and starts the heartbeat.
    pub fn start(args: &CommonArgs, default_name: &str) -> Result<Self, BusError> {
        init_logging(&args.log);
        let name = args
            .name
            .clone()
            .unwrap_or_else(|| default_name.to_string());
        let lcm = Lcm::new(&args.url())?;
        let stop = Arc::new(AtomicBool::new(false));
        for sig in [signal_hook::consts::SIGINT, signal_hook::consts::SIGTERM] {
            // Registration fails only for forbidden signals; these are not.
            let _ = signal_hook::flag::register_conditional_shutdown(sig, 130, stop.clone());
            let _ = signal_hook::flag::register(sig, stop.clone());
        }
        let state = Arc::new(Mutex::new("starting".to_string()));
        let started = Instant::now();
        let session = new_session();
        let refused = Arc::new(AtomicI64::new(0));
        let heartbeat = Some(spawn_heartbeat(
            lcm.publisher(),
            Identity {
                name: name.clone(),
                session,
                stats: lcm.stats(),
                refused: refused.clone(),
            },
            state.clone(),
            stop.clone(),
            started,
        ));
        tracing::info!(name = %name, url = %lcm.url(), session, "started");
        Ok(Self {
            lcm,
            name,
            session,
            refused,
            state,
            stop,
            heartbeat,
            started,
        })
    }

    /// The process name.
    pub fn name(&self) -> &str {
        &self.name
    }

    /// This run's session: a random nonce drawn at start, in every heartbeat;
    /// authenticated commands to this process must name it.
    pub fn session(&self) -> i64 {
        self.session
    }

    /// The count of refused commands the heartbeat reports: whoever checks
    /// commands (`tma_auth::Verifier::share_count`) adds to it.
    pub fn refused_counter(&self) -> Arc<AtomicI64> {
        self.refused.clone()
    }

    /// Sets the state carried by the next heartbeats (`ready`, `planning`, …).
    pub fn set_state(&self, state: &str) {
        *self.state.lock().unwrap_or_else(|p| p.into_inner()) = state.to_string();
    }

    /// True once SIGINT/SIGTERM arrived or [`Component::request_stop`] was called.
    pub fn should_stop(&self) -> bool {
        self.stop.load(Ordering::Relaxed)
    }

    /// Asks the loop to end, as a signal would.
    pub fn request_stop(&self) {
        self.stop.store(true, Ordering::Relaxed)
    }

    /// The shared stop flag, for worker threads.
    pub fn stop_flag(&self) -> Arc<AtomicBool> {
        self.stop.clone()
    }

    /// Seconds since start.
    pub fn uptime_s(&self) -> f64 {
        self.started.elapsed().as_secs_f64()
    }

    /// Dispatches bus messages until asked to stop; `tick` runs between waits
    /// of at most `step` (for timeouts and periodic work).
    pub fn spin(
        &mut self,
        step: Duration,
        mut tick: impl FnMut(&Component),
    ) -> Result<(), BusError> {
        self.set_state("ready");
        while !self.should_stop() {
            self.lcm.handle_timeout(step)?;
            tick(self);
        }
        tracing::info!(name = %self.name, "stopping");
        Ok(())
    }
}

impl Drop for Component {
    fn drop(&mut self) {
        self.set_state("stopped");
        self.stop.store(true, Ordering::Relaxed);
        if let Some(h) = self.heartbeat.take() {
            let _ = h.join();
        }
    }
}

/// What every heartbeat of a process says besides its state.
struct Identity {
    name: String,
    session: i64,
    stats: Arc<crate::stats::Stats>,
    refused: Arc<AtomicI64>,
}

fn heartbeat(who: &Identity, state: &str, started: Instant) -> Heartbeat {
    Heartbeat {
        utime: now_utime(),
        name: who.name.clone(),
        state: state.to_string(),
        pid: std::process::id() as i32,
        uptime_s: started.elapsed().as_secs_f64(),
        session: who.session,
        undecodable: who.stats.undecodable_total() as i64,
        refused: who.refused.load(Ordering::Relaxed),
    }
}

fn spawn_heartbeat(
    publisher: Publisher,
    name: Identity,
    state: Arc<Mutex<String>>,
    stop: Arc<AtomicBool>,
    started: Instant,
) -> JoinHandle<()> {
    std::thread::spawn(move || {
        let mut next = Instant::now();
        loop {
            let stopping = stop.load(Ordering::Relaxed);
            let now_state = if stopping {
                "stopped".to_string()
            } else {
                state.lock().unwrap_or_else(|p| p.into_inner()).clone()
            };
            if let Err(e) =
                publisher.publish(channels::HEARTBEAT, &heartbeat(&name, &now_state, started))
            {
                tracing::warn!(error = %e, "heartbeat not sent");
            }
            if stopping {
                return;
            }
            next += HEARTBEAT_PERIOD;
            while Instant::now() < next {
                if stop.load(Ordering::Relaxed) {
                    break;
                }
                std::thread::sleep(Duration::from_millis(10));
            }
        }
    })
}
