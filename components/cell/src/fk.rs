//! Forward kinematics: every link frame and the TCP of one arm.
//!
//! Frames are computed in the arm's base frame by [`ArmModel::fk`] and in the
//! world by [`crate::Arm::fk`]; both return all [`FrameId::COUNT`] frames,
//! because the collision model needs them all and computing them together costs
//! no more than computing the TCP alone.

use crate::arm_model::{ArmModel, FrameId, JointVector, DOF};
use crate::frame::Frame;

/// All frames of one arm at one configuration, indexed by [`FrameId`].
#[derive(Clone, Copy, Debug, Default)]
pub struct ArmFrames(pub [Frame; FrameId::COUNT]);

impl ArmFrames {
    /// One frame.
    pub fn get(&self, id: FrameId) -> &Frame {
        &self.0[id.0]
    }

    /// The tool centre point.
    pub fn tcp(&self) -> &Frame {
        &self.0[FrameId::TCP.0]
    }

    /// The flange (gripper palm) frame.
    pub fn flange(&self) -> &Frame {
        &self.0[FrameId::PALM.0]
    }
}

impl ArmModel {
    /// Frames of all links, the palm and the TCP for joint angles `q`, relative to
    /// `base` (pass [`Frame::IDENTITY`] for the arm's own base frame).
    pub fn fk(&self, base: &Frame, q: &JointVector) -> ArmFrames {
        let mut out = [Frame::IDENTITY; FrameId::COUNT];
        out[0] = *base;
        let mut f = *base;
        for k in 0..DOF {
            f = f.compose(&self.joints[k].origin).rotated_z(q[k]);
            out[k + 1] = f;
        }
        out[FrameId::PALM.0] = f.compose(&self.flange);
        out[FrameId::TCP.0] = out[FrameId::PALM.0].compose(&self.tool);
        ArmFrames(out)
    }

    /// The TCP alone, relative to `base`.
    pub fn fk_tcp(&self, base: &Frame, q: &JointVector) -> Frame {
        *self.fk(base, q).tcp()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::Vector3;
    use std::path::Path;

    fn model() -> Option<ArmModel> {
        ArmModel::load(&Path::new(env!("CARGO_MANIFEST_DIR")).join("../../models/iiwa14.urdf")).ok()
    }

    #[test]
    fn zero_configuration_stands_straight_up() {
        let Some(m) = model() else {
            panic!("model does not load")
        };
        let f = m.fk(&Frame::IDENTITY, &[0.0; DOF]);
        let z = |id: usize| f.0[id].p;
        assert!(
            (z(2) - Vector3::new(0.0, 0.0, 0.36)).norm() < 1e-12,
            "shoulder {:?}",
            z(2)
        );
        assert!(
            (z(4) - Vector3::new(0.0, 0.0, 0.78)).norm() < 1e-12,
            "elbow {:?}",
            z(4)
        );
        assert!(
            (z(6) - Vector3::new(0.0, 0.0, 1.18)).norm() < 1e-12,
            "wrist {:?}",
            z(6)
        );
        assert!((f.flange().p - Vector3::new(0.0, 0.0, 1.306)).norm() < 1e-12);
        assert!((f.tcp().p - Vector3::new(0.0, 0.0, 1.496)).norm() < 1e-12);
        assert!((f.tcp().z_axis() - Vector3::z()).norm() < 1e-12);
    }

    #[test]
    fn joint2_tilts_the_upper_arm_towards_base_x() {
        let Some(m) = model() else {
            panic!("model does not load")
        };
        let f = m.fk(&Frame::IDENTITY, &[0.0, 0.5, 0.0, 0.0, 0.0, 0.0, 0.0]);
        let elbow = f.0[4].p - f.0[2].p;
        assert!((elbow - 0.42 * Vector3::new(0.5f64.sin(), 0.0, 0.5f64.cos())).norm() < 1e-12);
    }

    #[test]
    fn base_frame_moves_everything_rigidly() {
        let Some(m) = model() else {
            panic!("model does not load")
        };
        let q = [0.3, -0.4, 0.5, -1.2, 0.7, 0.9, -0.3];
        let base = Frame::from_xyz_rpy([0.5, -0.2, 0.1], [0.0, 0.0, 2.0]);
        let local = m.fk(&Frame::IDENTITY, &q);
        let world = m.fk(&base, &q);
        for k in 0..FrameId::COUNT {
            let (dp, da) = base.compose(&local.0[k]).error_to(&world.0[k]);
            assert!(dp < 1e-12 && da < 1e-12);
        }
    }
}
