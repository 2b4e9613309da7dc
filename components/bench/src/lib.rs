//! The project's benchmark registry.
//!
//! Every library crate exposes `pub fn benches() -> Vec<tma_bench::Bench>`;
//! the `tma bench` command gathers them and prints one table of medians.
//! A benchmark is a name and a closure that runs one repetition; the runner
//! warms up, then repeats until a time budget or a repetition count is spent,
//! and reports the median, so one noisy neighbour does not move the number.
//!
//! A benchmark whose set-up fails (a model that does not load, no case to
//! measure) stays in the registry under its name ([`Bench::failed`],
//! [`Bench::from_setup`]) instead of vanishing: [`Bench::check`] gives its
//! [`SetupError`], and `tma bench` prints it naming the benchmark and exits
//! non-zero.
#![warn(missing_docs)]

use std::fmt;
use std::time::{Duration, Instant};

/// One named measurement: `run` performs one repetition of the measured work.
pub struct Bench {
    /// Stable name, as used by `tma bench NAME` and in the README.
    pub name: &'static str,
    /// What is measured, in a line.
    pub what: &'static str,
    /// Performs one repetition. Set-up belongs outside the closure.
    pub run: Box<dyn FnMut() + Send>,
    /// Why the set-up failed; `None` for a benchmark that can be measured.
    setup_error: Option<String>,
}

/// A benchmark that could not be set up: its name and why.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct SetupError {
    /// The benchmark.
    pub name: &'static str,
    /// Why its set-up failed.
    pub reason: String,
}

impl fmt::Display for SetupError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(
            f,
            "benchmark `{}` could not be set up: {}",
            self.name, self.reason
        )
    }
}

impl std::error::Error for SetupError {}

impl Bench {
    /// A benchmark named `name` that repeats `run`.
    pub fn new(name: &'static str, what: &'static str, run: impl FnMut() + Send + 'static) -> Self {
        Self {
            name,
            what,
            run: Box::new(run),
            setup_error: None,
        }
    }

    /// A benchmark whose set-up failed for `reason`: listed under its name,
    /// never measured (its `run` does nothing); [`Bench::check`] reports it.
    pub fn failed(name: &'static str, what: &'static str, reason: impl fmt::Display) -> Self {
        Self {
            name,
            what,
            run: Box::new(|| {}),
            setup_error: Some(reason.to_string()),
        }
    }

    /// [`Bench::new`] with the repetition a set-up produced, or
    /// [`Bench::failed`] with the set-up's error.
    pub fn from_setup<F, E>(name: &'static str, what: &'static str, setup: Result<F, E>) -> Self
    where
        F: FnMut() + Send + 'static,
        E: fmt::Display,
    {
        match setup {
            Ok(run) => Self::new(name, what, run),
            Err(e) => Self::failed(name, what, e),
        }
    }

    /// `Ok` when the benchmark can be measured; its [`SetupError`] otherwise
    /// (measure only benchmarks that pass).
    pub fn check(&self) -> Result<(), SetupError> {
        match &self.setup_error {
            None => Ok(()),
            Some(reason) => Err(SetupError {
                name: self.name,
                reason: reason.clone(),
            }),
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
    fn a_failed_set_up_keeps_its_name_and_says_why() {
        let ok = Bench::from_setup("ready", "ok", Ok::<_, String>(|| {}));
        assert_eq!(ok.check(), Ok(()));
        let bad = Bench::from_setup("no_cell", "needs the cell", Err::<fn(), _>("no models/"));
        assert_eq!(bad.name, "no_cell");
        let e = bad.check().unwrap_err();
        assert_eq!(
            e.to_string(),
            "benchmark `no_cell` could not be set up: no models/"
        );
        assert!(Bench::failed("x", "y", 3).check().is_err());
    }

    #[test]
    fn median_of_even_and_odd() {
        assert_eq!(median(&[3.0, 1.0, 2.0]), Some(2.0));
        assert_eq!(median(&[4.0, 1.0, 2.0, 3.0]), Some(2.5));
        assert_eq!(median(&[]), None);
    }
}
