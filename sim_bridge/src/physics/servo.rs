//! The joint servo: PD on each arm joint, scaled by its inertia, plus MuJoCo's bias forces.
//!
//! τ_j = c_j(q, q̇) + M_jj · (q̈*_j + ω² (q*_j − q_j) + 2ζω (q̇*_j − q̇_j))
//!
//! `c = qfrc_bias` compensates gravity (and Coriolis), which 2.2 cannot do
//! with `gravcomp`; `M_jj` is the diagonal of the joint-space inertia
//! (armature included), so one natural frequency ω and damping ratio ζ suit
//! every joint from the heavy shoulder to the light wrist; `q̈*` is the
//! trajectory's acceleration as a feed-forward. The torque is sent to the
//! joint's `<general>` motor as `ctrl = τ / gain`, clamped to its `ctrlrange`.
//! Explicit in time: keep ω·dt well below 1 (the default, 12 Hz at 2 ms, is 0.15).

/// Servo tuning.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ServoGains {
    /// Closed-loop natural frequency, Hz.
    pub natural_frequency_hz: f64,
    /// Damping ratio (1 = critically damped).
    pub damping_ratio: f64,
}

impl Default for ServoGains {
    fn default() -> Self {
        ServoGains {
            natural_frequency_hz: 12.0,
            damping_ratio: 1.0,
        }
    }
}

impl ServoGains {
    /// `(kp, kd)` per unit inertia: ω², 2ζω.
    pub fn per_unit_inertia(&self) -> (f64, f64) {
        let w = 2.0 * std::f64::consts::PI * self.natural_frequency_hz;
        (w * w, 2.0 * self.damping_ratio * w)
    }
}

/// One joint's motor command from its state, setpoint, inertia and bias force.
#[allow(clippy::too_many_arguments)]
pub fn joint_ctrl(
    kp: f64,
    kd: f64,
    q: f64,
    qd: f64,
    target: super::Setpoint,
    inertia: f64,
    bias: f64,
    gain: f64,
    range: Option<(f64, f64)>,
) -> f64 {
    let tau = bias + inertia * (target.qdd + kp * (target.q - q) + kd * (target.qd - qd));
    let ctrl = tau / gain;
    match range {
        Some((lo, hi)) => ctrl.clamp(lo, hi),
        None => ctrl,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::physics::Setpoint;

    #[test]
    fn at_the_setpoint_only_the_bias_is_sent_and_the_range_clamps() {
        let sp = Setpoint {
            q: 0.3,
            qd: 0.0,
            qdd: 0.0,
        };
        assert_eq!(
            joint_ctrl(100.0, 20.0, 0.3, 0.0, sp, 2.0, 7.0, 1.0, None),
            7.0
        );
        assert_eq!(
            joint_ctrl(100.0, 20.0, 0.3, 0.0, sp, 2.0, 7.0, 2.0, None),
            3.5
        );
        let far = Setpoint {
            q: 10.0,
            qd: 0.0,
            qdd: 0.0,
        };
        assert_eq!(
            joint_ctrl(
                100.0,
                20.0,
                0.0,
                0.0,
                far,
                2.0,
                0.0,
                1.0,
                Some((-50.0, 50.0))
            ),
            50.0
        );
        let (kp, kd) = ServoGains {
            natural_frequency_hz: 1.0,
            damping_ratio: 1.0,
        }
        .per_unit_inertia();
        assert!((kp - (2.0 * std::f64::consts::PI).powi(2)).abs() < 1e-12);
        assert!((kd - 4.0 * std::f64::consts::PI).abs() < 1e-12);
    }
}
