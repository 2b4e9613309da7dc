//! The simulation calls, in MuJoCo's argument order: `model.step(&mut data)`.
//!
//! Each call checks that `data` belongs to `model` and is not poisoned, runs
//! inside the error guard, and poisons `data` if MuJoCo raised an error.

use super::data::Data;
use super::error::MjError;
use super::handlers::guarded;
use super::model::Model;
use super::sys;

impl Model {
    /// Checks that `data` was made for this model and is not poisoned.
    pub(crate) fn check(&self, data: &Data) -> Result<(), MjError> {
        if data.layout() != self.layout() {
            Err(MjError::ModelMismatch)
        } else if data.is_poisoned() {
            Err(MjError::Poisoned)
        } else {
            Ok(())
        }
    }

    fn run(
        &self,
        data: &mut Data,
        call: &'static str,
        f: unsafe extern "C-unwind" fn(*const sys::mjModel, *mut sys::mjData),
    ) -> Result<(), MjError> {
        self.check(data)?;
        let (m, d) = (self.as_ptr(), data.as_mut_ptr());
        // SAFETY: `m` and `d` are valid, `d` was made for a model of `m`'s sizes
        // (checked above) and is exclusively borrowed for the call.
        let r = guarded(call, || unsafe { f(m, d) });
        if r.is_err() {
            data.set_poisoned(true);
        }
        r
    }

    /// Advances the simulation by one timestep (`mj_step`).
    pub fn step(&self, data: &mut Data) -> Result<(), MjError> {
        self.run(data, "mj_step", sys::mj_step)
    }

    /// First half of a step (`mj_step1`): kinematics, inertia, bias forces and
    /// collisions at the current state, so controls can be computed from them.
    pub fn step1(&self, data: &mut Data) -> Result<(), MjError> {
        self.run(data, "mj_step1", sys::mj_step1)
    }

    /// Second half of a step (`mj_step2`): actuation, constraints, integration
    /// (Euler or implicit; RK4 falls back to Euler here).
    pub fn step2(&self, data: &mut Data) -> Result<(), MjError> {
        self.run(data, "mj_step2", sys::mj_step2)
    }

    /// Computes everything derived from the state without integrating (`mj_forward`).
    pub fn forward(&self, data: &mut Data) -> Result<(), MjError> {
        self.run(data, "mj_forward", sys::mj_forward)
    }

    /// Body poses from `qpos` only (`mj_kinematics`).
    pub fn kinematics(&self, data: &mut Data) -> Result<(), MjError> {
        self.run(data, "mj_kinematics", sys::mj_kinematics)
    }

    /// The dense joint-space inertia (row-major nv × nv, armature included) of
    /// the last position pass (`mj_fullM` of `data.qM`).
    pub fn full_inertia(&self, data: &Data) -> Result<Vec<f64>, MjError> {
        self.check(data)?;
        let nv = self.nv();
        let mut out = vec![0.0; nv * nv];
        let (m, qm) = (self.as_ptr(), data.qm().as_ptr());
        // SAFETY: `out` holds nv * nv values and `qm` the model's nM values of a
        // matching data (checked above); mj_fullM only reads `m` and `qm`.
        guarded("mj_fullM", || unsafe {
            sys::mj_fullM(m, out.as_mut_ptr(), qm)
        })?;
        Ok(out)
    }

    /// Resets `data` to the reference state (`mj_resetData`) and clears its poison.
    pub fn reset(&self, data: &mut Data) -> Result<(), MjError> {
        if data.layout() != self.layout() {
            return Err(MjError::ModelMismatch);
        }
        let (m, d) = (self.as_ptr(), data.as_mut_ptr());
        // SAFETY: matching model and data, exclusively borrowed; mj_resetData
        // rewrites the whole state including the stack marker.
        guarded("mj_resetData", || unsafe { sys::mj_resetData(m, d) })?;
        data.set_poisoned(false);
        Ok(())
    }
}
