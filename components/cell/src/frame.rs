//! [`Frame`]: a rigid transform stored as a rotation matrix and a translation.
//!
//! Forward kinematics composes many transforms whose rotations are mostly signed
//! permutations followed by a rotation about z; a plain 3×3 matrix makes that a
//! handful of multiply-adds, cheaper than quaternions, and it hands the link axes
//! (its columns) straight to IK and collision code. Convert to and from
//! nalgebra's [`Isometry3`] at the API boundary.

use nalgebra::{Isometry3, Matrix3, Rotation3, Translation3, UnitQuaternion, Vector3};

/// A rigid transform: `x ↦ r·x + p`. `r` is orthonormal with determinant +1.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Frame {
    /// Rotation; its columns are the frame's x, y, z axes in the parent frame.
    pub r: Matrix3<f64>,
    /// Origin in the parent frame, metres.
    pub p: Vector3<f64>,
}

impl Default for Frame {
    fn default() -> Self {
        Self::IDENTITY
    }
}

impl Frame {
    /// The identity transform.
    pub const IDENTITY: Frame = Frame {
        r: Matrix3::new(1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0),
        p: Vector3::new(0.0, 0.0, 0.0),
    };

    /// A frame from its rotation and origin.
    pub fn new(r: Matrix3<f64>, p: Vector3<f64>) -> Self {
        Self { r, p }
    }

    /// URDF `<origin xyz rpy>`: `R = Rz(yaw)·Ry(pitch)·Rx(roll)`.
    pub fn from_xyz_rpy(xyz: [f64; 3], rpy: [f64; 3]) -> Self {
        let r = Rotation3::from_euler_angles(rpy[0], rpy[1], rpy[2]).into_inner();
        Self {
            r,
            p: Vector3::from(xyz),
        }
    }

    /// A pure rotation about z by `angle` radians.
    pub fn rot_z(angle: f64) -> Self {
        let (s, c) = angle.sin_cos();
        Self {
            r: Matrix3::new(c, -s, 0.0, s, c, 0.0, 0.0, 0.0, 1.0),
            p: Vector3::zeros(),
        }
    }

    /// `self · other` (apply `other` first).
    #[inline]
    pub fn compose(&self, other: &Frame) -> Frame {
        Frame {
            r: self.r * other.r,
            p: self.r * other.p + self.p,
        }
    }

    /// `self · Rz(angle)`: rotates the frame about its own z axis. Only the x and
    /// y columns change, which is what makes revolute FK cheap.
    #[inline]
    pub fn rotated_z(&self, angle: f64) -> Frame {
        let (s, c) = angle.sin_cos();
        let x = self.r.column(0).into_owned();
        let y = self.r.column(1).into_owned();
        let mut r = self.r;
        r.set_column(0, &(x * c + y * s));
        r.set_column(1, &(y * c - x * s));
        Frame { r, p: self.p }
    }

    /// The inverse transform.
    pub fn inverse(&self) -> Frame {
        let rt = self.r.transpose();
        Frame {
            r: rt,
            p: -(rt * self.p),
        }
    }

    /// Maps a point from this frame to the parent frame.
    #[inline]
    pub fn point(&self, x: &Vector3<f64>) -> Vector3<f64> {
        self.r * x + self.p
    }

    /// The frame's x axis in the parent frame.
    pub fn x_axis(&self) -> Vector3<f64> {
        self.r.column(0).into_owned()
    }

    /// The frame's z axis in the parent frame.
    pub fn z_axis(&self) -> Vector3<f64> {
        self.r.column(2).into_owned()
    }

    /// As a nalgebra isometry.
    pub fn to_isometry(&self) -> Isometry3<f64> {
        let rot = UnitQuaternion::from_rotation_matrix(&Rotation3::from_matrix_unchecked(self.r));
        Isometry3::from_parts(Translation3::from(self.p), rot)
    }

    /// From a nalgebra isometry.
    pub fn from_isometry(iso: &Isometry3<f64>) -> Frame {
        Frame {
            r: iso.rotation.to_rotation_matrix().into_inner(),
            p: iso.translation.vector,
        }
    }

    /// Position error (metres) and rotation error (radians, angle of `self⁻¹·other`).
    pub fn error_to(&self, other: &Frame) -> (f64, f64) {
        let dp = (self.p - other.p).norm();
        let rel = self.r.transpose() * other.r;
        let cos = ((rel.trace() - 1.0) * 0.5).clamp(-1.0, 1.0);
        // acos loses precision near 0; use the skew part for small angles.
        let skew = Vector3::new(
            rel[(2, 1)] - rel[(1, 2)],
            rel[(0, 2)] - rel[(2, 0)],
            rel[(1, 0)] - rel[(0, 1)],
        );
        let angle = (0.5 * skew.norm()).atan2(cos);
        (dp, angle)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rotated_z_equals_composition_with_rot_z() {
        let f = Frame::from_xyz_rpy([0.1, -0.2, 0.3], [0.4, -1.1, 2.0]);
        let a = f.rotated_z(0.7);
        let b = f.compose(&Frame::rot_z(0.7));
        let (dp, da) = a.error_to(&b);
        assert!(dp < 1e-15 && da < 1e-12, "{dp} {da}");
    }

    #[test]
    fn inverse_and_isometry_round_trip() {
        let f = Frame::from_xyz_rpy([1.0, 2.0, 3.0], [0.3, 0.2, -0.1]);
        let id = f.compose(&f.inverse());
        let (dp, da) = id.error_to(&Frame::IDENTITY);
        assert!(dp < 1e-12 && da < 1e-12);
        let back = Frame::from_isometry(&f.to_isometry());
        let (dp, da) = back.error_to(&f);
        assert!(dp < 1e-12 && da < 1e-12);
    }

    #[test]
    fn error_to_measures_small_angles_precisely() {
        let f = Frame::IDENTITY;
        let g = Frame::rot_z(1e-7);
        let (_, a) = f.error_to(&g);
        assert!((a - 1e-7).abs() < 1e-15, "{a}");
    }
}
