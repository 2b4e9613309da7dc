//! The joint servo of each arm joint, in one of two [`Drive`]s, both with
//! gravity compensation from MuJoCo's `qfrc_bias` (2.2 has no `gravcomp`).
//!
//! **Position servo** (what `tma-cell` generates): a `<general>` actuator with
//! `biastype="affine"`, `gainprm="kp"`, `biasprm="0 -kp -kv"` is the PD itself
//! (MuJoCo's implicit integrator treats its damping implicitly). A servo
//! without damping of its own (`biasprm="0 -kp 0"`) has it in its joint's
//! `damping`, which MuJoCo's Euler integrator treats implicitly (what
//! `tma-cell` generates, `tma_cell::mjcf`): then `kv` is the joint's damping.
//! The servo sets `ctrl = q*` (clamped to `ctrlrange`) and adds, through
//! `qfrc_applied`, `c_j(q, q̇) + kv·q̇*_j + M_jj·q̈*_j`: gravity/Coriolis
//! compensation and the velocity and acceleration feed-forward that a pure
//! position servo lacks.
//!
//! **Torque motor** (`<general>` with no bias): the PD is computed here,
//!
//! τ_j = c_j(q, q̇) + M_jj · (q̈*_j + ω² (q*_j − q_j) + 2ζω (q̇*_j − q̇_j))
//!
//! `c = qfrc_bias` compensates gravity (and Coriolis), which 2.2 cannot do
//! with `gravcomp`; `M_jj` is the diagonal of the joint-space inertia
//! (armature included), so one natural frequency ω and damping ratio ζ suit
//! every joint from the heavy shoulder to the light wrist; `q̈*` is the
//! trajectory's acceleration as a feed-forward. The torque is sent to the
//! joint's `<general>` motor as `ctrl = τ / gain`, clamped to its `ctrlrange`.
//! Explicit in time: keep ω·dt well below 1 (the default, 12 Hz, is 0.15 at
//! 2 ms and 0.38 at 5 ms).

/// How an arm joint's actuator turns commands into torque.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Drive {
    /// `ctrl` is a torque: τ = `gain` · ctrl.
    Torque {
        /// `gainprm[0] · gear[0]`.
        gain: f64,
    },
    /// `ctrl` is a position target: τ = kp (ctrl − q) − kv q̇.
    Position {
        /// Stiffness, N·m/rad.
        kp: f64,
        /// Damping, N·m·s/rad: the actuator's, or when it has none its joint's.
        kv: f64,
    },
}

impl Drive {
    /// Recognises the actuator's kind from its parameters; `Err` says why it is neither.
    pub fn of_actuator(model: &crate::mujoco::Model, a: usize) -> Result<Drive, String> {
        let gain = model.actuator_gainprm()[10 * a];
        let bias = &model.actuator_biasprm()[10 * a..10 * a + 3];
        let gear = model.actuator_gear()[6 * a];
        if model.actuator_dyntype()[a] != 0 || model.actuator_gaintype()[a] != 0 || gain == 0.0 {
            return Err("needs fixed gain and no activation dynamics".into());
        }
        match model.actuator_biastype()[a] {
            0 => Ok(Drive::Torque { gain: gain * gear }),
            1 if gear == 1.0 && bias[0] == 0.0 && bias[1] == -gain && bias[2] <= 0.0 => {
                let kv = if bias[2] < 0.0 {
                    -bias[2]
                } else {
                    // The damping lives in the joint (implicit under Euler).
                    let joint = model.actuator_trnid()[2 * a].max(0) as usize;
                    let dof = model
                        .jnt_dofadr()
                        .get(joint)
                        .map_or(0, |&d| d.max(0) as usize);
                    model.dof_damping().get(dof).copied().unwrap_or(0.0)
                };
                Ok(Drive::Position { kp: gain, kv })
            }
            _ => Err("is neither a torque motor (no bias) nor a position servo \
                      (affine bias \"0 -kp -kv\" with gainprm kp, gear 1)"
                .into()),
        }
    }
}

/// Feed-forward generalised force for a position-servoed joint (see the module doc).
pub fn position_feedforward(
    kv: f64,
    target: super::trajectory::Setpoint,
    inertia: f64,
    bias: f64,
) -> f64 {
    bias + kv * target.qd + inertia * target.qdd
}

/// Servo tuning of torque-motor joints (position servos carry their own gains).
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
    target: super::trajectory::Setpoint,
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
    use crate::physics::trajectory::Setpoint;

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
