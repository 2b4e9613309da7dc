//! How fast the bridge clock (simulated time) runs against the wall clock: [`Speed`] and [`Pacer`].
//!
//! * `Speed::Factor(f)`: the simulated time follows `f` × the wall clock
//!   (1.0 = real time, as on the cell). When the physics falls more than
//!   [`MAX_LAG_S`] of simulated time behind (an overloaded machine), the lag is
//!   dropped (the clock runs slow meanwhile) instead of being caught up in a burst.
//! * `Speed::Max`: while some arm moves along a trajectory, as fast as the
//!   physics goes; otherwise (every arm idle, holding, or waiting for a
//!   trajectory's start time, or a gripper command the plan announces
//!   being due: `awaited.rs`) in real time, so a planner waiting to send the
//!   next command does not see the clock race away from it.

use std::time::{Duration, Instant};

/// The most simulated time the `Factor` pace lets the physics fall behind, s.
pub const MAX_LAG_S: f64 = 0.1;

/// How fast simulated time runs.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Speed {
    /// This many simulated seconds per wall second (positive).
    Factor(f64),
    /// As fast as the physics goes while an arm moves; real time otherwise.
    Max,
}

impl std::str::FromStr for Speed {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        if s == "max" {
            return Ok(Speed::Max);
        }
        match s.parse::<f64>() {
            Ok(f) if f.is_finite() && f > 0.0 => Ok(Speed::Factor(f)),
            _ => Err(format!(
                "{s:?}: expected `max` or a positive factor such as 1.0"
            )),
        }
    }
}

/// What the loop should do next.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Pace {
    /// Step the physics now.
    Step,
    /// Nothing is due for this long (wall time).
    Wait(Duration),
}

/// Maps wall time to the simulated time that should have been reached.
#[derive(Debug, Clone)]
pub struct Pacer {
    speed: Speed,
    wall0: Instant,
    sim0: f64,
    racing: bool,
    /// How many times the `Factor` pace dropped a lag.
    pub lags_dropped: u64,
}

impl Pacer {
    /// A pace starting at simulated time `sim_now`, wall time `wall`.
    pub fn new(speed: Speed, sim_now: f64, wall: Instant) -> Self {
        Pacer {
            speed,
            wall0: wall,
            sim0: sim_now,
            racing: false,
            lags_dropped: 0,
        }
    }

    /// Whether to step now, given the simulated time, the timestep, and
    /// whether an arm is moving (see the module doc).
    pub fn pace(&mut self, wall: Instant, sim_now: f64, dt: f64, busy: bool) -> Pace {
        let factor = match self.speed {
            Speed::Factor(f) => f,
            Speed::Max if busy => {
                self.racing = true;
                return Pace::Step;
            }
            Speed::Max => {
                if self.racing {
                    self.racing = false;
                    self.rebase(sim_now, wall);
                }
                1.0
            }
        };
        let target = self.sim0 + factor * wall.saturating_duration_since(self.wall0).as_secs_f64();
        if target - sim_now > MAX_LAG_S {
            self.lags_dropped += 1;
            self.rebase(sim_now, wall);
            return Pace::Step;
        }
        // Step when the step's end is due.
        let ahead = sim_now + dt - target;
        if ahead <= 0.0 {
            Pace::Step
        } else {
            Pace::Wait(Duration::from_secs_f64(ahead / factor))
        }
    }

    fn rebase(&mut self, sim_now: f64, wall: Instant) {
        self.sim0 = sim_now;
        self.wall0 = wall;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn speeds_parse_and_bad_ones_are_refused() {
        assert_eq!("max".parse::<Speed>(), Ok(Speed::Max));
        assert_eq!("1.0".parse::<Speed>(), Ok(Speed::Factor(1.0)));
        assert_eq!("2.5".parse::<Speed>(), Ok(Speed::Factor(2.5)));
        for bad in ["0", "-1", "nan", "fast", "inf"] {
            assert!(bad.parse::<Speed>().is_err(), "{bad}");
        }
    }

    #[test]
    fn real_time_waits_until_the_step_is_due() {
        let t0 = Instant::now();
        let mut p = Pacer::new(Speed::Factor(1.0), 0.0, t0);
        match p.pace(t0, 0.0, 0.002, false) {
            Pace::Wait(d) => assert!((d.as_secs_f64() - 0.002).abs() < 1e-9),
            other => panic!("{other:?}"),
        }
        assert_eq!(
            p.pace(t0 + Duration::from_millis(3), 0.0, 0.002, false),
            Pace::Step
        );
        let mut half = Pacer::new(Speed::Factor(0.5), 0.0, t0);
        match half.pace(t0, 0.0, 0.002, false) {
            Pace::Wait(d) => assert!((d.as_secs_f64() - 0.004).abs() < 1e-9),
            other => panic!("{other:?}"),
        }
    }

    #[test]
    fn max_races_only_while_busy_and_then_continues_from_where_it_got() {
        let t0 = Instant::now();
        let mut p = Pacer::new(Speed::Max, 0.0, t0);
        assert_eq!(p.pace(t0, 0.0, 0.002, true), Pace::Step);
        // Raced to 5 s of simulated time in 10 ms of wall time; now idle:
        let t1 = t0 + Duration::from_millis(10);
        assert!(matches!(p.pace(t1, 5.0, 0.002, false), Pace::Wait(_)));
        assert_eq!(
            p.pace(t1 + Duration::from_millis(2), 5.0, 0.002, false),
            Pace::Step
        );
    }

    #[test]
    fn a_large_lag_is_dropped_not_caught_up() {
        let t0 = Instant::now();
        let mut p = Pacer::new(Speed::Factor(1.0), 0.0, t0);
        let late = t0 + Duration::from_secs(1);
        assert_eq!(p.pace(late, 0.0, 0.002, false), Pace::Step);
        assert_eq!(p.lags_dropped, 1);
        assert!(matches!(p.pace(late, 0.002, 0.002, false), Pace::Wait(_)));
    }
}
