//! Weld equality constraints switched at run time, without a snap.
//!
//! A MuJoCo 2.2 weld between body 1 and body 2 stores in `eq_data`:
//! `[0..3]` an anchor point in body 2's frame, `[3..6]` the point of body 1's
//! frame that the anchor must coincide with, `[6..10]` the orientation of
//! body 2 relative to body 1 (`q1⁻¹ q2`, `[w x y z]`), `[10]` the torque
//! scale. The compiler fills the relative pose from the *reference*
//! configuration; a weld switched on later would pull the bodies back to that
//! pose. [`Model::activate_weld_in_place`] first rewrites it to the pose the
//! bodies have now, then sets `eq_active` (a model field in 2.2).

use nalgebra::{Quaternion, UnitQuaternion, Vector3};

use super::data::Data;
use super::error::MjError;
use super::model::{Model, EQ_DATA_LEN};
use super::sys;

fn unit_quat(q: [f64; 4]) -> UnitQuaternion<f64> {
    UnitQuaternion::from_quaternion(Quaternion::new(q[0], q[1], q[2], q[3]))
}

impl Model {
    /// The two bodies of weld `eq`, or an error if `eq` is not a weld.
    pub fn weld_bodies(&self, eq: usize) -> Result<(usize, usize), MjError> {
        let n = self.neq();
        if eq >= n {
            return Err(MjError::BadId {
                kind: "equality",
                id: eq,
                count: n,
            });
        }
        if self.eq_type()[eq] != sys::mjtEq__mjEQ_WELD as i32 {
            return Err(MjError::NotAWeld { id: eq });
        }
        let b1 = usize::try_from(self.eq_obj1id()[eq]).map_err(|_| MjError::NotAWeld { id: eq })?;
        let b2 = usize::try_from(self.eq_obj2id()[eq]).map_err(|_| MjError::NotAWeld { id: eq })?;
        Ok((b1, b2))
    }

    /// Whether equality `eq` is currently active (`false` for an unknown id).
    pub fn is_eq_active(&self, eq: usize) -> bool {
        self.eq_active().get(eq).is_some_and(|&a| a != 0)
    }

    /// The weld's relative pose `[relpos(3), relquat(4)]` that holds the bodies
    /// where `data` has them (positions from the last kinematics pass).
    pub fn weld_relpose_now(&self, data: &Data, eq: usize) -> Result<[f64; 7], MjError> {
        let (b1, b2) = self.weld_bodies(eq)?;
        let row = &self.eq_data()[eq * EQ_DATA_LEN..(eq + 1) * EQ_DATA_LEN];
        let anchor = Vector3::new(row[0], row[1], row[2]);
        let p1 = Vector3::from(data.xpos(b1)?);
        let p2 = Vector3::from(data.xpos(b2)?);
        let q1 = unit_quat(data.xquat(b1)?);
        let q2 = unit_quat(data.xquat(b2)?);
        let relpos = q1.inverse_transform_vector(&(p2 + q2.transform_vector(&anchor) - p1));
        let relq = (q1.inverse() * q2).into_inner();
        Ok([relpos.x, relpos.y, relpos.z, relq.w, relq.i, relq.j, relq.k])
    }

    /// Switches weld `eq` on, holding its bodies at their current relative pose.
    ///
    /// Runs `mj_kinematics` first so the pose is that of `data.qpos` (after a
    /// step the body poses lag `qpos` by one step), rewrites `eq_data[3..10]`,
    /// then activates. Needs `&mut Model` because 2.2 keeps `eq_active` there.
    pub fn activate_weld_in_place(&mut self, data: &mut Data, eq: usize) -> Result<(), MjError> {
        self.weld_bodies(eq)?;
        self.kinematics(data)?;
        let rel = self.weld_relpose_now(data, eq)?;
        self.eq_data_mut(eq)?[3..10].copy_from_slice(&rel);
        self.set_eq_active(eq, true)
    }
}
