//! [`JointLimits`]: the position, velocity and acceleration limits the
//! bridge enforces, taken from `tma-cell`'s arm model of the project's
//! `models/iiwa14.urdf` (position ±170/120/170/120/170/120/175°, velocity
//! 85/85/100/75/130/135/135 °/s, acceleration 8/8/10/10/15/15/20 rad/s²), so
//! the planners and the bridge agree by construction.

use std::path::Path;
use std::sync::OnceLock;
use tma_cell::ArmModel;

/// Joints per arm.
pub const DOF: usize = tma_cell::DOF;

/// The project's iiwa 14 URDF, embedded so the bridge needs no files to start.
const IIWA14_URDF: &str = include_str!("../../../models/iiwa14.urdf");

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

impl JointLimits {
    /// The limits of an arm model.
    pub fn from_model(m: &ArmModel) -> JointLimits {
        JointLimits {
            lower: std::array::from_fn(|k| m.joints[k].lower),
            upper: std::array::from_fn(|k| m.joints[k].upper),
            velocity: m.velocity_limits(),
            acceleration: m.acceleration_limits(),
        }
    }

    /// The limits in a URDF file (`--urdf`).
    pub fn load(path: &Path) -> tma_cell::Result<JointLimits> {
        ArmModel::load(path).map(|m| JointLimits::from_model(&m))
    }

    /// The iiwa 14 R820's limits from the embedded `models/iiwa14.urdf`.
    pub fn iiwa14() -> JointLimits {
        static LIMITS: OnceLock<JointLimits> = OnceLock::new();
        *LIMITS.get_or_init(|| {
            let m = ArmModel::parse(IIWA14_URDF, Path::new("models/iiwa14.urdf"));
            // Compiled in and checked by this module's test: not outside input.
            JointLimits::from_model(&m.expect("models/iiwa14.urdf parses (tested)"))
        })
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
    fn iiwa14_comes_from_the_urdf() {
        let l = JointLimits::iiwa14();
        assert!((l.upper[0] - 2.9670597283903604).abs() < 1e-12);
        assert!((l.upper[6] - 3.0543261909900767).abs() < 1e-12);
        assert!((l.velocity[3] - 1.3089969389957472).abs() < 1e-12);
        assert!((l.velocity[5] - 2.356194490192345).abs() < 1e-12);
        assert_eq!(l.acceleration, [8.0, 8.0, 10.0, 10.0, 15.0, 15.0, 20.0]);
        assert!(l.lower.iter().zip(&l.upper).all(|(a, b)| a < b));
        let file = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../models/iiwa14.urdf");
        assert_eq!(JointLimits::load(&file).unwrap(), l);
        let narrow = l.with_position_margin(0.1).with_velocity_scale(0.5);
        assert!((narrow.upper[0] - (l.upper[0] - 0.1)).abs() < 1e-12);
        assert!((narrow.velocity[0] - l.velocity[0] * 0.5).abs() < 1e-12);
    }
}
