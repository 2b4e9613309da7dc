//! [`Data`]: the simulation state of one model (`mjData`), one per thread.
//!
//! A `Data` is made for one [`Model`] (or copies of it) and remembers which,
//! so using it with another is an error rather than memory corruption. It
//! keeps the sizes it needs, so reading `qpos` or `xpos` needs no model.
//! After a MuJoCo error inside a call the `Data` is *poisoned* (MuJoCo's
//! stack marker may not have been restored) and refuses work until
//! [`Model::reset`].

use std::ptr::NonNull;

use super::contact::Contact;
use super::error::MjError;
use super::handlers::guarded;
use super::model::Model;
use super::raw::{count, slice, slice_mut};
use super::sys;

/// The simulation state (`mjData`); frees it on drop.
pub struct Data {
    ptr: NonNull<sys::mjData>,
    layout: u64,
    nq: usize,
    nv: usize,
    nu: usize,
    nbody: usize,
    nsite: usize,
    ngeom: usize,
    nm: usize,
    poisoned: bool,
}

// SAFETY: an mjData is plain heap memory owned by this value; it may move
// between threads. It is not `Sync`: every access goes through `&mut self` or
// reads through `&self` while no `&mut` exists.
unsafe impl Send for Data {}

impl Drop for Data {
    fn drop(&mut self) {
        // SAFETY: `ptr` came from mj_makeData and is freed once, here.
        unsafe { sys::mj_deleteData(self.ptr.as_ptr()) };
    }
}

impl Data {
    /// Allocates the state for `model` at its reference configuration (`qpos0`).
    pub fn new(model: &Model) -> Result<Self, MjError> {
        let ptr = guarded("mj_makeData", || {
            // SAFETY: `model` is a valid compiled model.
            unsafe { sys::mj_makeData(model.as_ptr()) }
        })?;
        let ptr = NonNull::new(ptr).ok_or(MjError::Engine {
            call: "mj_makeData",
            message: "allocation failed".into(),
        })?;
        let m = model.raw();
        Ok(Data {
            ptr,
            layout: model.layout(),
            nq: count(m.nq),
            nv: count(m.nv),
            nu: count(m.nu),
            nbody: count(m.nbody),
            nsite: count(m.nsite),
            ngeom: count(m.ngeom),
            nm: count(m.nM),
            poisoned: false,
        })
    }

    pub(crate) fn layout(&self) -> u64 {
        self.layout
    }
    pub(crate) fn is_poisoned(&self) -> bool {
        self.poisoned
    }
    pub(crate) fn set_poisoned(&mut self, p: bool) {
        self.poisoned = p;
    }
    pub(crate) fn as_mut_ptr(&mut self) -> *mut sys::mjData {
        self.ptr.as_ptr()
    }
    fn raw(&self) -> &sys::mjData {
        // SAFETY: valid for the life of `self`.
        unsafe { self.ptr.as_ref() }
    }

    /// Simulated time, seconds.
    pub fn time(&self) -> f64 {
        self.raw().time
    }

    /// Sets the simulated time, seconds (a rebuilt model continues the clock
    /// of the one it replaces).
    pub fn set_time(&mut self, time: f64) {
        // SAFETY: valid for the life of `self`; `&mut self` makes this the only reference.
        unsafe { self.ptr.as_mut().time = time };
    }

    /// Joint positions (`nq`).
    pub fn qpos(&self) -> &[f64] {
        // SAFETY: `qpos` holds `nq` values for the life of the data; `&self` excludes writers.
        unsafe { slice(self.raw().qpos, self.nq) }
    }
    /// Joint positions, writable (call [`Model::forward`] or step afterwards).
    pub fn qpos_mut(&mut self) -> &mut [f64] {
        let (p, n) = (self.raw().qpos, self.nq);
        // SAFETY: `nq` values; `&mut self` makes this the only reference.
        unsafe { slice_mut(p, n) }
    }
    /// Joint velocities (`nv`).
    pub fn qvel(&self) -> &[f64] {
        // SAFETY: `nv` values, read-only borrow.
        unsafe { slice(self.raw().qvel, self.nv) }
    }
    /// Joint velocities, writable.
    pub fn qvel_mut(&mut self) -> &mut [f64] {
        let (p, n) = (self.raw().qvel, self.nv);
        // SAFETY: `nv` values; exclusive borrow.
        unsafe { slice_mut(p, n) }
    }
    /// Actuator controls (`nu`).
    pub fn ctrl(&self) -> &[f64] {
        // SAFETY: `nu` values, read-only borrow.
        unsafe { slice(self.raw().ctrl, self.nu) }
    }
    /// Actuator controls, writable.
    pub fn ctrl_mut(&mut self) -> &mut [f64] {
        let (p, n) = (self.raw().ctrl, self.nu);
        // SAFETY: `nu` values; exclusive borrow.
        unsafe { slice_mut(p, n) }
    }
    /// Applied generalised forces (`nv`), added to the actuators' by MuJoCo.
    pub fn qfrc_applied_mut(&mut self) -> &mut [f64] {
        let (p, n) = (self.raw().qfrc_applied, self.nv);
        // SAFETY: `nv` values; exclusive borrow.
        unsafe { slice_mut(p, n) }
    }
    /// Applied generalised forces (`nv`), as last written.
    pub fn qfrc_applied(&self) -> &[f64] {
        // SAFETY: `nv` values, read-only borrow.
        unsafe { slice(self.raw().qfrc_applied, self.nv) }
    }
    /// Actuator forces in joint space (`nv`), as of the last forward pass.
    pub fn qfrc_actuator(&self) -> &[f64] {
        // SAFETY: `nv` values, read-only borrow.
        unsafe { slice(self.raw().qfrc_actuator, self.nv) }
    }
    /// Passive forces in joint space (`nv`): joint damping and springs, as of the last forward pass.
    pub fn qfrc_passive(&self) -> &[f64] {
        // SAFETY: `nv` values, read-only borrow.
        unsafe { slice(self.raw().qfrc_passive, self.nv) }
    }
    /// Bias forces C(q, q̇): gravity, Coriolis and centrifugal (`nv`), as of the last forward pass.
    pub fn qfrc_bias(&self) -> &[f64] {
        // SAFETY: `nv` values, read-only borrow.
        unsafe { slice(self.raw().qfrc_bias, self.nv) }
    }
    /// Joint-space inertia in MuJoCo's sparse layout (`nM`); index with `Model::dof_Madr`.
    pub fn qm(&self) -> &[f64] {
        // SAFETY: `nM` values, read-only borrow.
        unsafe { slice(self.raw().qM, self.nm) }
    }

    fn row<const W: usize>(
        p: *const f64,
        kind: &'static str,
        n: usize,
        id: usize,
    ) -> Result<[f64; W], MjError> {
        if id >= n {
            return Err(MjError::BadId { kind, id, count: n });
        }
        // SAFETY: the caller passes an array of `n * W` values owned by this
        // data; it is only read, under a shared borrow of the data.
        let all = unsafe { slice(p, n * W) };
        let mut out = [0.0; W];
        out.copy_from_slice(&all[id * W..(id + 1) * W]);
        Ok(out)
    }

    fn body_row<const W: usize>(&self, p: *const f64, body: usize) -> Result<[f64; W], MjError> {
        Self::row::<W>(p, "body", self.nbody, body)
    }

    /// World position of a site, metres, as of the last kinematics pass.
    pub fn site_xpos(&self, site: usize) -> Result<[f64; 3], MjError> {
        Self::row::<3>(self.raw().site_xpos, "site", self.nsite, site)
    }

    /// World position of a body frame, metres, as of the last kinematics pass.
    pub fn xpos(&self, body: usize) -> Result<[f64; 3], MjError> {
        self.body_row::<3>(self.raw().xpos, body)
    }
    /// World orientation of a body frame, unit quaternion `[w, x, y, z]`.
    pub fn xquat(&self, body: usize) -> Result<[f64; 4], MjError> {
        self.body_row::<4>(self.raw().xquat, body)
    }
    /// World rotation matrix of a body frame, row-major.
    pub fn xmat(&self, body: usize) -> Result<[f64; 9], MjError> {
        self.body_row::<9>(self.raw().xmat, body)
    }

    /// Rows of the last step's constraint problem (`nefc`).
    pub fn nefc(&self) -> usize {
        count(self.raw().nefc)
    }
    /// Iterations of the last constraint solve (`solver_iter`).
    pub fn solver_iter(&self) -> usize {
        count(self.raw().solver_iter)
    }
    /// World positions of every geom's centre, 3 per geom, m, as of the last kinematics pass.
    pub fn geom_xpos(&self) -> &[f64] {
        // SAFETY: `ngeom * 3` values, read-only borrow.
        unsafe { slice(self.raw().geom_xpos, self.ngeom * 3) }
    }
    /// World orientations of every geom, row-major 3 × 3 per geom, as of the last kinematics pass.
    pub fn geom_xmat(&self) -> &[f64] {
        // SAFETY: `ngeom * 9` values, read-only borrow.
        unsafe { slice(self.raw().geom_xmat, self.ngeom * 9) }
    }
    /// Number of contacts found by the last collision pass.
    pub fn ncon(&self) -> usize {
        count(self.raw().ncon)
    }
    /// The contacts of the last collision pass, as plain values (no allocation).
    pub fn contacts(&self) -> impl ExactSizeIterator<Item = Contact> + '_ {
        // SAFETY: `contact` holds at least `ncon` initialised entries after a
        // collision pass (`ncon` is 0 before any); read-only borrow.
        let raw = unsafe { slice(self.raw().contact, self.ncon()) };
        raw.iter().map(Contact::from_raw)
    }
    /// How often MuJoCo raised each warning kind (`mjNWARNING` counters) since the last reset.
    pub fn warning_counts(&self) -> [i32; sys::mjtWarning__mjNWARNING as usize] {
        let mut out = [0; sys::mjtWarning__mjNWARNING as usize];
        for (o, w) in out.iter_mut().zip(self.raw().warning.iter()) {
            *o = w.number;
        }
        out
    }
}
