//! `tma spy`: a terminal spy on the bus.

use std::time::{Duration, Instant};
use tma_bus::spy::{format_table, Spy};
use tma_bus::Lcm;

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
    if args.once {
        if !(args.duration.is_finite() && args.duration >= 0.0) {
            anyhow::bail!(
                "--duration must be a non-negative number of seconds, got {}",
                args.duration
            );
        }
        let d = Duration::from_secs_f64(args.duration);
        lcm.handle_for(d)?;
        let rows = spy.table(Some(d));
        if args.json {
            for r in rows {
                println!(
                    "{}",
                    serde_json::json!({"channel": r.channel, "type": r.type_name, "count": r.count, "hz": r.hz, "undecodable": r.undecodable})
                );
            }
        } else {
            print!("{}", format_table(&rows));
        }
        return Ok(());
    }
    let mut last = Instant::now() - Duration::from_secs(1);
    loop {
        lcm.handle_timeout(Duration::from_millis(50))?;
        if last.elapsed() >= Duration::from_millis(500) {
            last = Instant::now();
            // Clear the screen and home the cursor, then redraw.
            print!("\x1b[2J\x1b[H{url}\n\n{}", format_table(&spy.table(None)));
        }
    }
}
