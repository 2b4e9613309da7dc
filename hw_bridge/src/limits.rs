//! Joint limits of the KUKA LBR iiwa 14 R820, as `models/iiwa14.urdf` gives
//! them (position ±170/120/170/120/170/120/175°, velocity 85/85/100/75/130/
//! 135/135 °/s, acceleration 8/8/10/10/15/15/20 rad/s²).
//!
//! Kept here because `tma-cell`'s arm model was not committed when this crate
//! was written; when it is, [`JointLimits::from_slices`] takes its vectors and
//! this table becomes a test that both agree.

/// Joints per arm.
pub const DOF: usize = 7;

/// Position, velocity and acceleration limits of one arm's joints.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct JointLimits {
    /// Lower position limit per joint, rad.
    pub lower: [f64; DOF],
    /// Upper position limit per joint, rad.
    pub upper: [f64; DOF],
    /// Speed limit per joint, rad/s.
    pub velocity: [f64; DOF],
    /// Acceleration limit per joint, rad/s².
    pub acceleration: [f64; DOF],
}

const DEG: f64 = std::f64::consts::PI / 180.0;

impl JointLimits {
    /// The iiwa 14 R820's limits (module docs).
    pub fn iiwa14() -> JointLimits {
        let pos = [170.0, 120.0, 170.0, 120.0, 170.0, 120.0, 175.0].map(|d| d * DEG);
        JointLimits {
            lower: pos.map(|p| -p),
            upper: pos,
            velocity: [85.0, 85.0, 100.0, 75.0, 130.0, 135.0, 135.0].map(|d| d * DEG),
            acceleration: [8.0, 8.0, 10.0, 10.0, 15.0, 15.0, 20.0],
        }
    }

    /// Limits from per-joint vectors (e.g. another crate's arm model).
    pub fn from_slices(
        lower: [f64; DOF],
        upper: [f64; DOF],
        velocity: [f64; DOF],
        acceleration: [f64; DOF],
    ) -> JointLimits {
        JointLimits {
            lower,
            upper,
            velocity,
            acceleration,
        }
    }

    /// Narrows the position range by `margin` rad at both ends (drake-iiwa-driver
    /// clamps commands 1° inside the range, so a trajectory there would not be followed).
    pub fn with_position_margin(mut self, margin: f64) -> JointLimits {
        for j in 0..DOF {
            self.lower[j] += margin;
            self.upper[j] -= margin;
        }
        self
    }

    /// Scales the velocity limits (a slower, more careful bridge), keeping the rest.
    pub fn with_velocity_scale(mut self, scale: f64) -> JointLimits {
        for v in &mut self.velocity {
            *v *= scale;
        }
        self
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn iiwa14_matches_the_urdf_numbers() {
        let l = JointLimits::iiwa14();
        assert!((l.upper[0] - 2.9670597283903604).abs() < 1e-12);
        assert!((l.upper[6] - 3.0543261909900767).abs() < 1e-12);
        assert!((l.velocity[3] - 1.3089969389957472).abs() < 1e-12);
        assert!((l.velocity[5] - 2.356194490192345).abs() < 1e-12);
        assert_eq!(l.acceleration, [8.0, 8.0, 10.0, 10.0, 15.0, 15.0, 20.0]);
        assert!(l.lower.iter().zip(&l.upper).all(|(a, b)| a < b));
    }
}
