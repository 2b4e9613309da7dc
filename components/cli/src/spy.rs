//! `tma spy`: a terminal spy on the bus: every channel (type, count, rate,
//! undecodable), then every process by its latest heartbeat (state, and
//! what it could not decode or refused).

use std::collections::BTreeMap;
use std::sync::mpsc::Receiver;
use std::time::{Duration, Instant};
use tma_bus::spy::{format_table, Spy};
use tma_bus::{Lcm, Received};
use tma_lcmtypes::{channels, tma::Heartbeat};

/// The latest heartbeat of each process heard.
#[derive(Default)]
struct Processes(BTreeMap<String, Heartbeat>);

impl Processes {
    fn take(&mut self, inbox: &Receiver<Received<Heartbeat>>) {
        for h in inbox.try_iter() {
            self.0.insert(h.msg.name.clone(), h.msg);
        }
    }

    fn table(&self) -> String {
        let mut out = format!(
            "{:<28} {:<36} {:>11} {:>8}\n",
            "process", "state", "undecodable", "refused"
        );
        for (name, h) in &self.0 {
            let state: String = h.state.chars().take(36).collect();
            out += &format!(
                "{name:<28} {state:<36} {:>11} {:>8}\n",
                h.undecodable, h.refused
            );
        }
        out
    }
}

/// Flags of `tma spy`.
#[derive(clap::Args)]
pub struct Args {
    /// LCM URL [default: $LCM_DEFAULT_URL, else udpm://239.255.76.67:7667?ttl=0]
    #[arg(long)]
    lcm_url: Option<String>,
    /// Print the table once after --duration seconds and exit (for scripts)
    #[arg(long)]
    once: bool,
    /// Seconds to listen with --once
    #[arg(long, default_value_t = 2.0)]
    duration: f64,
    /// With --once: one JSON object per channel instead of the table
    #[arg(long)]
    json: bool,
}

/// Listens and prints the live table (or once).
pub fn run(args: Args) -> anyhow::Result<()> {
    let url = args.lcm_url.unwrap_or_else(tma_bus::url_from_env);
    let mut lcm = Lcm::new(&url)?;
    let spy = Spy::attach(&mut lcm)?;
    let (_, beats) = lcm.inbox::<Heartbeat>(channels::HEARTBEAT)?;
    let mut procs = Processes::default();
    if args.once {
        if !(args.duration.is_finite() && args.duration >= 0.0) {
            anyhow::bail!(
                "--duration must be a non-negative number of seconds, got {}",
                args.duration
            );
        }
        let d = Duration::from_secs_f64(args.duration);
        lcm.handle_for(d)?;
        procs.take(&beats);
        let rows = spy.table(Some(d));
        if args.json {
            for r in rows {
                println!(
                    "{}",
                    serde_json::json!({"channel": r.channel, "type": r.type_name, "count": r.count, "hz": r.hz, "undecodable": r.undecodable})
                );
            }
            for (name, h) in &procs.0 {
                println!(
                    "{}",
                    serde_json::json!({"process": name, "state": h.state, "undecodable": h.undecodable, "refused": h.refused})
                );
            }
        } else {
            print!("{}\n{}", format_table(&rows), procs.table());
        }
        return Ok(());
    }
    let mut last = Instant::now() - Duration::from_secs(1);
    loop {
        lcm.handle_timeout(Duration::from_millis(50))?;
        if last.elapsed() >= Duration::from_millis(500) {
            last = Instant::now();
            procs.take(&beats);
            // Clear the screen and home the cursor, then redraw.
            print!(
                "\x1b[2J\x1b[H{url}\n\n{}\n{}",
                format_table(&spy.table(None)),
                procs.table()
            );
        }
    }
}
