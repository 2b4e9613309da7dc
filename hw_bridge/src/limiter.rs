//! [`StepLimiter`]: the last line of defence between anything the bridge
//! computes and the driver. Every setpoint is clamped into the joint range and
//! then to at most `max_step[j]` rad from the previous setpoint, in that order,
//! so the bound on the change per cycle holds for any input (NaN included)
//! and wins over the range when the two disagree.

use crate::limits::{JointLimits, DOF};

/// Clamps setpoints per cycle (see the module docs).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct StepLimiter {
    /// Largest change of a joint's setpoint from one command to the next, rad.
    pub max_step: [f64; DOF],
    lower: [f64; DOF],
    upper: [f64; DOF],
}

impl StepLimiter {
    /// A limiter allowing each joint its velocity limit times `cycle_s` per
    /// command (the driver's period, with whatever slack the caller adds).
    pub fn new(limits: &JointLimits, cycle_s: f64) -> StepLimiter {
        StepLimiter {
            max_step: limits.velocity.map(|v| (v * cycle_s).abs()),
            lower: limits.lower,
            upper: limits.upper,
        }
    }

    /// The setpoint to send after `last` when `target` is wanted.
    /// Returns whether any joint was clamped.
    pub fn limit(&self, last: &[f64; DOF], target: &[f64; DOF], out: &mut [f64; DOF]) -> bool {
        let mut clamped = false;
        for j in 0..DOF {
            let want = if target[j].is_nan() {
                last[j]
            } else {
                target[j]
            };
            let in_range = want.clamp(self.lower[j], self.upper[j]);
            let s = self.max_step[j];
            let v = in_range.clamp(last[j] - s, last[j] + s);
            // A NaN `last` would poison the clamp; hold it as is.
            out[j] = if v.is_nan() { last[j] } else { v };
            clamped |= out[j] != target[j];
        }
        clamped
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    fn any_value() -> impl Strategy<Value = f64> {
        prop_oneof![
            8 => -4.0..4.0f64,
            1 => Just(f64::NAN),
            1 => Just(f64::INFINITY),
            1 => Just(f64::NEG_INFINITY),
            1 => -1e9..1e9f64,
        ]
    }

    proptest! {
        #[test]
        fn never_moves_more_than_the_bound(
            last in proptest::array::uniform7(-3.0..3.0f64),
            target in proptest::array::uniform7(any_value()),
            cycle in 0.0001..0.05f64,
        ) {
            let l = StepLimiter::new(&JointLimits::iiwa14(), cycle);
            let mut out = [0.0; DOF];
            l.limit(&last, &target, &mut out);
            for j in 0..DOF {
                prop_assert!(out[j].is_finite());
                // last ± step is rounded to last's precision: a few ulps of last on top.
                let slack = 4.0 * f64::EPSILON * last[j].abs();
                prop_assert!((out[j] - last[j]).abs() <= l.max_step[j] * (1.0 + 1e-12) + slack, "joint {}: {} -> {}", j, last[j], out[j]);
            }
        }

        #[test]
        fn a_chain_of_random_targets_stays_bounded_and_in_range(
            start in proptest::array::uniform7(-2.0..2.0f64),
            targets in proptest::collection::vec(proptest::array::uniform7(any_value()), 1..50),
        ) {
            let lim = JointLimits::iiwa14();
            let l = StepLimiter::new(&lim, 0.005);
            let mut last = start;
            for t in &targets {
                let mut out = [0.0; DOF];
                l.limit(&last, t, &mut out);
                for j in 0..DOF {
                    let slack = 4.0 * f64::EPSILON * last[j].abs();
                    prop_assert!((out[j] - last[j]).abs() <= l.max_step[j] * (1.0 + 1e-12) + slack);
                    prop_assert!(out[j] >= lim.lower[j] && out[j] <= lim.upper[j]);
                }
                last = out;
            }
        }

        #[test]
        fn reachable_targets_pass_unchanged(
            last in proptest::array::uniform7(-1.5..1.5f64),
            frac in proptest::array::uniform7(-1.0..1.0f64),
        ) {
            let l = StepLimiter::new(&JointLimits::iiwa14(), 0.005);
            let target: [f64; DOF] = std::array::from_fn(|j| last[j] + frac[j] * l.max_step[j]);
            let mut out = [0.0; DOF];
            prop_assert!(!l.limit(&last, &target, &mut out));
            prop_assert_eq!(out, target);
        }
    }

    #[test]
    fn out_of_range_start_walks_back_in_by_steps() {
        let lim = JointLimits::iiwa14();
        let l = StepLimiter::new(&lim, 0.005);
        let mut last = lim.upper;
        last[0] += 0.1;
        let mut out = [0.0; DOF];
        l.limit(&last, &last.clone(), &mut out);
        assert!((last[0] - out[0] - l.max_step[0]).abs() < 1e-12);
    }
}
