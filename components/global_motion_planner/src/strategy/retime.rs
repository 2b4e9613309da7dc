//! Cutting planned trajectories at a time and re-timing the cut so motion
//! stops and starts at rest — what the hybrid strategy needs to stop both
//! arms at the safe point and finish from there.
//!
//! * [`prefix`] / [`suffix`]: exact pieces of a trajectory (a cubic Hermite
//!   segment restricted to a sub-interval is the Hermite segment of its end
//!   values, so the cut is exact); a trajectory run backwards is
//!   [`JointTrajectory::reversed`].
//! * [`stop_together`]: several trajectories followed on `[0, s]` under one
//!   common time warp `g` that ends at rest: `g(t) = t` until `t₀`, then
//!   `g' = 1 − (t − t₀)/D` falls linearly to 0, `g(t₀ + D) = s`. Because the
//!   warp is shared, the arms pass through exactly the configuration pairs of
//!   the original timing, so a collision check of the originals on `[0, s]`
//!   still holds.
//! * [`start_from`]: one trajectory from rest at `s` to its end, `g'` rising
//!   linearly from 0 to 1 over `D`.
//!
//! `D` is chosen from the joint speeds at `s` and the cell's scaled
//! acceleration limits. The warped part is resampled every [`WARP_STEP_S`]
//! (positions and velocities exact at the samples, Hermite in between); the
//! strategies verify the resulting plan again, so the resampling cannot hide
//! a collision.

use tma_cell::trajectory::{JointTrajectory, TrajectorySample};
use tma_cell::{Arm, Cell, DOF};

/// Resampling step of warped parts, s.
pub const WARP_STEP_S: f64 = 0.02;

/// The trajectory on `[start, s]` (exact), shifted to start at 0.
pub fn prefix(t: &JointTrajectory, s: f64) -> JointTrajectory {
    window(t, t.start_time(), s).shifted(-t.start_time())
}

/// The trajectory on `[s, end]` (exact), shifted to start at 0.
pub fn suffix(t: &JointTrajectory, s: f64) -> JointTrajectory {
    window(t, s, t.end_time()).shifted(-s.max(t.start_time()))
}

/// The exact restriction of `t` to `[a, b]` (clamped to its span), in `t`'s time.
pub fn window(t: &JointTrajectory, a: f64, b: f64) -> JointTrajectory {
    let (a, b) = (a.max(t.start_time()), b.min(t.end_time()));
    let at = |x: f64| {
        let (q, qd) = t.sample(x);
        TrajectorySample { t: x, q, qd }
    };
    if b <= a {
        return JointTrajectory::hold(t.position(a), 0.0).shifted(a);
    }
    let mut out = vec![at(a)];
    out.extend(
        t.samples()
            .iter()
            .filter(|s| s.t > a + 1e-9 && s.t < b - 1e-9)
            .copied(),
    );
    out.push(at(b));
    JointTrajectory::new(out)
        .unwrap_or_else(|_| JointTrajectory::hold(t.position(a), 0.0).shifted(a))
}

/// Time to bring joint speeds `qd` of `arm` to rest (or up from rest) with a
/// linear warp, s: twice the time at the scaled acceleration limits (the
/// path's own curvature uses part of the budget).
pub fn ramp_time(cell: &Cell, arm: &Arm, qd: &[f64; DOF]) -> f64 {
    let scale = cell.config.acceleration_scaling;
    (0..DOF)
        .map(|k| 2.0 * qd[k].abs() / (arm.model.joints[k].acceleration * scale))
        .fold(0.0, f64::max)
}

/// A time warp `g` from plan time to original trajectory time, piecewise:
/// identity-with-shift, and one linear-`g'` ramp.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Warp {
    /// Plan time where the ramp starts.
    pub t0: f64,
    /// Ramp length, s.
    pub d: f64,
    /// Original time at `t0`.
    pub g0: f64,
    /// `true`: `g'` falls 1 → 0 (stopping); `false`: rises 0 → 1 (starting).
    pub stopping: bool,
}

impl Warp {
    /// `(g(t), g'(t))` on the ramp and around it.
    pub fn eval(&self, t: f64) -> (f64, f64) {
        let u = (t - self.t0).clamp(0.0, self.d);
        if self.stopping {
            if t <= self.t0 {
                return (self.g0 + (t - self.t0), 1.0);
            }
            (self.g0 + u - u * u / (2.0 * self.d), 1.0 - u / self.d)
        } else {
            if t >= self.t0 + self.d {
                return (self.g0 + self.d / 2.0 + (t - self.t0 - self.d), 1.0);
            }
            (self.g0 + u * u / (2.0 * self.d), u / self.d)
        }
    }

    /// Plan time at which the original time `tau` is reached.
    pub fn inverse(&self, tau: f64) -> f64 {
        let x = tau - self.g0;
        if self.stopping {
            if x <= 0.0 {
                return self.t0 + x;
            }
            // u − u²/2D = x  →  u = D − sqrt(D² − 2Dx)
            let disc = (self.d * self.d - 2.0 * self.d * x).max(0.0);
            self.t0 + self.d - disc.sqrt()
        } else {
            if x >= self.d / 2.0 {
                return self.t0 + self.d + (x - self.d / 2.0);
            }
            self.t0 + (2.0 * self.d * x.max(0.0)).sqrt()
        }
    }
}

/// Samples `t ∘ g` on `[a, b]` (plan time) every [`WARP_STEP_S`].
fn resample(t: &JointTrajectory, w: &Warp, a: f64, b: f64) -> Vec<TrajectorySample> {
    let n = (((b - a) / WARP_STEP_S).ceil() as usize).max(4);
    (0..=n)
        .map(|i| {
            let x = a + (b - a) * i as f64 / n as f64;
            let (g, gd) = w.eval(x);
            let (q, qd) = t.sample(g);
            TrajectorySample {
                t: x,
                q,
                qd: qd.map(|v| v * gd),
            }
        })
        .collect()
}

/// Joins exact samples before, resampled ramp, and exact samples after.
fn join(parts: Vec<Vec<TrajectorySample>>, fallback: &JointTrajectory) -> JointTrajectory {
    let mut out: Vec<TrajectorySample> = Vec::new();
    for p in parts {
        for s in p {
            if out.last().is_none_or(|l| s.t > l.t + 1e-9) {
                out.push(s);
            }
        }
    }
    JointTrajectory::new(out).unwrap_or_else(|_| fallback.clone())
}

/// Follows every trajectory of `trajs` (arm, trajectory from t = 0 at rest)
/// on `[0, s]` under one warp that ends at rest. Returns the warped
/// trajectories (from 0) and the warp.
pub fn stop_together(
    cell: &Cell,
    trajs: &[(&Arm, &JointTrajectory)],
    s: f64,
) -> (Vec<JointTrajectory>, Warp) {
    let d = trajs
        .iter()
        .map(|(arm, t)| ramp_time(cell, arm, &t.sample(s).1))
        .fold(0.0, f64::max);
    let d = if d <= 1e-9 { 0.0 } else { d.min(2.0 * s) };
    let t0 = s - d / 2.0;
    let w = Warp {
        t0,
        d,
        g0: t0,
        stopping: true,
    };
    let out = trajs
        .iter()
        .map(|(_, t)| {
            if d == 0.0 {
                return prefix(t, s);
            }
            let head = prefix(t, t0).samples().to_vec();
            join(vec![head, resample(t, &w, t0, t0 + d)], t)
        })
        .collect();
    (out, w)
}

/// `t` from rest at its time `s` to its end, from plan time 0. Returns the
/// trajectory and the warp (`g(0) = s`).
pub fn start_from(cell: &Cell, arm: &Arm, t: &JointTrajectory, s: f64) -> (JointTrajectory, Warp) {
    let rest = (t.end_time() - s).max(0.0);
    let d = ramp_time(cell, arm, &t.sample(s).1);
    let d = if d <= 1e-9 { 0.0 } else { d.min(2.0 * rest) };
    let w = Warp {
        t0: 0.0,
        d,
        g0: s,
        stopping: false,
    };
    if d == 0.0 {
        return (suffix(t, s), w);
    }
    let ramp = resample(t, &w, 0.0, d);
    let tail = suffix(t, s + d / 2.0).shifted(d).samples().to_vec();
    (join(vec![ramp, tail], t), w)
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::path::Path;

    fn cell() -> Cell {
        match Cell::load(Path::new(env!("CARGO_MANIFEST_DIR")).join("../../models")) {
            Ok(c) => c,
            Err(e) => panic!("committed cell does not load: {e}"),
        }
    }

    /// A rest-to-rest move of the first arm from home, and its arm.
    fn motion(cell: &Cell) -> JointTrajectory {
        let arm = &cell.arms[0];
        let mut q = arm.home;
        q[0] += 0.6;
        q[1] += 0.4;
        let (vs, acc) = (
            cell.config.velocity_scaling,
            cell.config.acceleration_scaling,
        );
        arm.point_to_point(&arm.home, &q, vs, acc)
            .then(&arm.point_to_point(&q, &arm.home, vs, acc))
    }

    fn gap(a: &[f64; DOF], b: &[f64; DOF]) -> f64 {
        a.iter()
            .zip(b)
            .map(|(x, y)| (x - y).abs())
            .fold(0.0, f64::max)
    }

    #[test]
    fn warps_invert_and_cuts_are_exact() {
        let cell = cell();
        let t = motion(&cell);
        let s = 0.4 * t.duration();
        for stopping in [true, false] {
            let w = Warp {
                t0: 1.0,
                d: 2.0,
                g0: 3.0,
                stopping,
            };
            for i in 0..50 {
                let x = i as f64 * 0.1;
                let back = w.inverse(w.eval(x).0);
                // Constant (not invertible) once stopped / before starting.
                let flat = if stopping { x > w.t0 + w.d } else { x < w.t0 };
                assert!(
                    flat || (back - x).abs() < 1e-9,
                    "stopping {stopping}: {x} → {back}"
                );
            }
        }
        let (p, q) = (prefix(&t, s), suffix(&t, s));
        for i in 0..=100 {
            let x = t.duration() * i as f64 / 100.0;
            let cut = if x <= s {
                p.position(x)
            } else {
                q.position(x - s)
            };
            assert!(gap(&cut, &t.position(x)) < 1e-12, "at {x}");
        }
        let r = t.reversed();
        assert!(gap(&r.position(0.3), &t.position(t.end_time() - 0.3)) < 1e-12);
    }

    #[test]
    fn stopping_and_starting_follow_the_path_and_rest_at_the_cut() {
        let cell = cell();
        let arm = &cell.arms[0];
        let t = motion(&cell);
        let s = 0.3 * t.duration();
        assert!(
            t.sample(s).1.iter().any(|v| v.abs() > 1e-3),
            "the cut must be mid-motion"
        );
        let (stopped, w) = stop_together(&cell, &[(arm, &t)], s);
        let st = &stopped[0];
        assert!(
            gap(&st.end(), &t.position(s)) < 1e-9,
            "ends where the original is at s"
        );
        assert!(
            st.sample(st.end_time()).1.iter().all(|v| v.abs() < 1e-9),
            "ends at rest"
        );
        assert!(st.end_time() > s, "stopping costs time");
        for sample in st.samples() {
            assert!(
                gap(&sample.q, &t.position(w.eval(sample.t).0)) < 1e-9,
                "on the path at {}",
                sample.t
            );
        }
        let (started, w) = start_from(&cell, arm, &t, s);
        assert!(gap(&started.start(), &t.position(s)) < 1e-9);
        assert!(
            started.sample(0.0).1.iter().all(|v| v.abs() < 1e-9),
            "starts at rest"
        );
        assert!(gap(&started.end(), &t.end()) < 1e-9);
        for sample in started.samples() {
            assert!(
                gap(&sample.q, &t.position(w.eval(sample.t).0)) < 1e-9,
                "on the path at {}",
                sample.t
            );
        }
        // Velocities stay within the original's (the warp only slows down).
        let vmax = |x: &JointTrajectory| {
            x.segment_speed_bounds()
                .iter()
                .flatten()
                .fold(0.0f64, |m, v| m.max(*v))
        };
        assert!(vmax(st) <= vmax(&t) * 1.05 && vmax(&started) <= vmax(&t) * 1.05);
    }
}
