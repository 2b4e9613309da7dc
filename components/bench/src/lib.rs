//! The project's benchmark registry.
//!
//! Every library crate exposes `pub fn benches() -> Vec<tma_bench::Bench>`;
//! the `tma bench` command gathers them and prints one table of medians.
//! A benchmark is a name and a closure that runs one repetition; the runner
//! warms up, then repeats until a time budget or a repetition count is spent,
//! and reports the median, so one noisy neighbour does not move the number.
#![warn(missing_docs)]

use std::time::{Duration, Instant};

/// One named measurement: `run` performs one repetition of the measured work.
pub struct Bench {
    /// Stable name, as used by `tma bench NAME` and in the README.
    pub name: &'static str,
    /// What is measured, in a line.
    pub what: &'static str,
    /// Performs one repetition. Set-up belongs outside the closure.
    pub run: Box<dyn FnMut() + Send>,
}

impl Bench {
    /// A benchmark named `name` that repeats `run`.
    pub fn new(name: &'static str, what: &'static str, run: impl FnMut() + Send + 'static) -> Self {
        Self {
            name,
            what,
            run: Box::new(run),
        }
    }
}

/// How long and how often to repeat a benchmark.
#[derive(Clone, Copy, Debug)]
pub struct Budget {
    /// Stop repeating after this much measured time...
    pub time: Duration,
    /// ...or after this many repetitions, whichever comes first.
    pub max_runs: usize,
    /// Always run at least this many (a slow benchmark still gets a median).
    pub min_runs: usize,
}

impl Default for Budget {
    fn default() -> Self {
        Self {
            time: Duration::from_millis(1500),
            max_runs: 100_000,
            min_runs: 5,
        }
    }
}

/// The result of one benchmark.
#[derive(Clone, Debug)]
pub struct Measurement {
    /// The benchmark's name.
    pub name: &'static str,
    /// What it measures.
    pub what: &'static str,
    /// Median wall time of one repetition, in microseconds.
    pub median_us: f64,
    /// 10th and 90th percentile, in microseconds.
    pub p10_us: f64,
    /// 90th percentile, in microseconds.
    pub p90_us: f64,
    /// Number of measured repetitions.
    pub runs: usize,
}

/// Runs one benchmark: one warm-up repetition, then repetitions until the budget is spent.
///
/// Very fast work is batched so that the clock's resolution does not dominate:
/// each sample times enough repetitions to last at least ~20 µs.
pub fn measure(bench: &mut Bench, budget: Budget) -> Measurement {
    (bench.run)();
    // Calibrate a batch size so one sample lasts at least 20 µs.
    let mut batch = 1usize;
    loop {
        let t = Instant::now();
        for _ in 0..batch {
            (bench.run)();
        }
        if t.elapsed() >= Duration::from_micros(20) || batch >= 1 << 20 {
            break;
        }
        batch *= 2;
    }
    let mut samples = Vec::new();
    let start = Instant::now();
    let mut runs = 0;
    while runs < budget.min_runs || (start.elapsed() < budget.time && runs < budget.max_runs) {
        let t = Instant::now();
        for _ in 0..batch {
            (bench.run)();
        }
        samples.push(t.elapsed().as_secs_f64() * 1e6 / batch as f64);
        runs += batch;
    }
    samples.sort_by(f64::total_cmp);
    let pct = |p: f64| samples[((samples.len() - 1) as f64 * p).round() as usize];
    Measurement {
        name: bench.name,
        what: bench.what,
        median_us: pct(0.5),
        p10_us: pct(0.1),
        p90_us: pct(0.9),
        runs,
    }
}

/// Median of a slice of samples (any unit); `None` when empty.
pub fn median(samples: &[f64]) -> Option<f64> {
    if samples.is_empty() {
        return None;
    }
    let mut s = samples.to_vec();
    s.sort_by(f64::total_cmp);
    let n = s.len();
    Some(if n % 2 == 1 {
        s[n / 2]
    } else {
        0.5 * (s[n / 2 - 1] + s[n / 2])
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::sync::atomic::{AtomicUsize, Ordering};
    use std::sync::Arc;

    #[test]
    fn measure_counts_runs_and_orders_percentiles() {
        let count = Arc::new(AtomicUsize::new(0));
        let c = count.clone();
        let mut b = Bench::new("sleepy", "sleeps 50 µs", move || {
            c.fetch_add(1, Ordering::Relaxed);
            std::thread::sleep(Duration::from_micros(50));
        });
        let m = measure(
            &mut b,
            Budget {
                time: Duration::from_millis(20),
                max_runs: 1000,
                min_runs: 5,
            },
        );
        assert!(m.runs >= 5);
        assert!(
            count.load(Ordering::Relaxed) > m.runs,
            "warm-up and calibration also ran"
        );
        assert!(m.p10_us <= m.median_us && m.median_us <= m.p90_us);
        assert!(
            m.median_us >= 50.0,
            "median {} below the sleep",
            m.median_us
        );
    }

    #[test]
    fn median_of_even_and_odd() {
        assert_eq!(median(&[3.0, 1.0, 2.0]), Some(2.0));
        assert_eq!(median(&[4.0, 1.0, 2.0, 3.0]), Some(2.5));
        assert_eq!(median(&[]), None);
    }
}
