//! [`Model`]: a compiled `mjModel`, loaded from an MJCF file or string.
//!
//! A `Model` is read-only through `&self` and may be shared between threads
//! (`Send + Sync`; put it in an `Arc`). MuJoCo 2.2 keeps `eq_active` in
//! `mjModel`, so switching an equality constraint on or off — a grasp weld —
//! needs `&mut Model`: whoever grasps owns the model (the physics cell does)
//! and nothing shares it meanwhile. These mutators never change a size, so
//! every [`Data`](super::Data) made for the model stays valid.

use std::ffi::{CStr, CString};
use std::os::raw::c_char;
use std::path::Path;
use std::ptr::NonNull;
use std::sync::atomic::{AtomicU64, Ordering};

use super::error::MjError;
use super::handlers::{guarded, guarded_exclusive, init};
use super::objtype::ObjType;
use super::raw::{count, slice, slice_mut};
use super::sys;

/// Number of `eq_data` values per equality constraint in MuJoCo 2.2 (`mjNEQDATA`).
pub const EQ_DATA_LEN: usize = sys::mjNEQDATA as usize;

static NEXT_LAYOUT: AtomicU64 = AtomicU64::new(1);

/// A compiled MuJoCo model (`mjModel`); frees it on drop.
pub struct Model {
    ptr: NonNull<sys::mjModel>,
    /// Identifies the sizes: copies share it; a [`Data`](super::Data) remembers the one it was made for.
    layout: u64,
}

// SAFETY: an mjModel is plain heap memory owned by this value; through `&self`
// it is only read (MuJoCo's functions take `const mjModel*`), and the few
// mutators take `&mut self`, so Rust's borrow rules exclude concurrent access.
unsafe impl Send for Model {}
// SAFETY: see above — shared access is read-only.
unsafe impl Sync for Model {}

impl Drop for Model {
    fn drop(&mut self) {
        // SAFETY: `ptr` came from mj_loadXML/mj_copyModel and is freed once, here.
        unsafe { sys::mj_deleteModel(self.ptr.as_ptr()) };
    }
}

impl std::fmt::Debug for Model {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Model")
            .field("nq", &self.nq())
            .field("nv", &self.nv())
            .field("nu", &self.nu())
            .field("nbody", &self.nbody())
            .field("timestep", &self.timestep())
            .finish()
    }
}

/// `model.<field>` as a slice of `rows * width`.
macro_rules! model_array {
    ($(#[$doc:meta])* $name:ident: $t:ty, $rows:ident, $width:expr) => {
        $(#[$doc])*
        pub fn $name(&self) -> &[$t] {
            let m = self.raw();
            // SAFETY: MuJoCo allocates `$rows x $width` elements for this field,
            // alive as long as the model; `&self` excludes writers.
            unsafe { slice(m.$name, count(m.$rows) * $width) }
        }
    };
}

impl Model {
    fn load(file: &CStr, vfs: *const sys::mjVFS, source_name: String) -> Result<Self, MjError> {
        let mut err = [0 as c_char; 1000];
        let ptr = guarded_exclusive("mj_loadXML", || {
            // SAFETY: `file` is NUL-terminated, `vfs` is null or a valid VFS, and
            // `err` is a writable buffer of the stated size.
            unsafe { sys::mj_loadXML(file.as_ptr(), vfs, err.as_mut_ptr(), err.len() as i32) }
        })?;
        match NonNull::new(ptr) {
            Some(ptr) => {
                let model = Model {
                    ptr,
                    layout: NEXT_LAYOUT.fetch_add(1, Ordering::Relaxed),
                };
                if err[0] != 0 {
                    // SAFETY: MuJoCo NUL-terminates the message within the buffer.
                    let w = unsafe { CStr::from_ptr(err.as_ptr()) };
                    tracing::warn!(target: "mujoco", "{source_name}: {}", w.to_string_lossy());
                }
                Ok(model)
            }
            None => {
                // SAFETY: MuJoCo NUL-terminates the message within the buffer.
                let msg = unsafe { CStr::from_ptr(err.as_ptr()) }
                    .to_string_lossy()
                    .trim()
                    .to_string();
                Err(MjError::Load {
                    source_name,
                    message: msg,
                })
            }
        }
    }

    /// Loads and compiles an MJCF (or URDF) file; relative assets resolve against its folder.
    pub fn from_xml_file(path: impl AsRef<Path>) -> Result<Self, MjError> {
        init()?;
        let path = path.as_ref();
        let name = path.display().to_string();
        let c = CString::new(path.as_os_str().as_encoded_bytes())
            .map_err(|_| MjError::Nul { what: "path" })?;
        Self::load(&c, std::ptr::null(), name)
    }

    /// Compiles an MJCF given as text (through MuJoCo's virtual file system).
    pub fn from_xml_str(xml: &str) -> Result<Self, MjError> {
        init()?;
        if xml.as_bytes().contains(&0) {
            return Err(MjError::Nul { what: "XML text" });
        }
        let vfs = Vfs::with_file(c"model.xml", xml.as_bytes())?;
        Self::load(c"model.xml", vfs.as_ptr(), "<string>".into())
    }

    /// A deep copy (`mj_copyModel`); `Data` made for either works with both.
    pub fn try_clone(&self) -> Result<Self, MjError> {
        let ptr = guarded("mj_copyModel", || {
            // SAFETY: a null destination asks MuJoCo to allocate; the source is valid.
            unsafe { sys::mj_copyModel(std::ptr::null_mut(), self.ptr.as_ptr()) }
        })?;
        let ptr = NonNull::new(ptr).ok_or(MjError::Engine {
            call: "mj_copyModel",
            message: "allocation failed".into(),
        })?;
        Ok(Model {
            ptr,
            layout: self.layout,
        })
    }

    pub(crate) fn raw(&self) -> &sys::mjModel {
        // SAFETY: `ptr` is valid for the life of `self`.
        unsafe { self.ptr.as_ref() }
    }

    fn raw_mut(&mut self) -> &mut sys::mjModel {
        // SAFETY: `ptr` is valid and `&mut self` makes this the only reference.
        unsafe { self.ptr.as_mut() }
    }

    /// Sets the offscreen framebuffer size the renderer will allocate
    /// (`vis.global.offwidth/offheight`), pixels.
    pub fn set_offscreen_size(&mut self, width: u32, height: u32) {
        let g = &mut self.raw_mut().vis.global;
        g.offwidth = i32::try_from(width).unwrap_or(i32::MAX);
        g.offheight = i32::try_from(height).unwrap_or(i32::MAX);
    }

    /// Centre (m) and extent (m) of the model, as MuJoCo's statistics give them.
    pub fn extent(&self) -> ([f64; 3], f64) {
        let s = &self.raw().stat;
        (s.center, s.extent)
    }

    pub(crate) fn as_ptr(&self) -> *const sys::mjModel {
        self.ptr.as_ptr()
    }

    pub(crate) fn layout(&self) -> u64 {
        self.layout
    }

    /// Number of position coordinates.
    pub fn nq(&self) -> usize {
        count(self.raw().nq)
    }
    /// Number of degrees of freedom.
    pub fn nv(&self) -> usize {
        count(self.raw().nv)
    }
    /// Number of actuators.
    pub fn nu(&self) -> usize {
        count(self.raw().nu)
    }
    /// Number of bodies, the world (id 0) included.
    pub fn nbody(&self) -> usize {
        count(self.raw().nbody)
    }
    /// Number of joints.
    pub fn njnt(&self) -> usize {
        count(self.raw().njnt)
    }
    /// Number of geoms.
    pub fn ngeom(&self) -> usize {
        count(self.raw().ngeom)
    }
    /// Number of equality constraints.
    pub fn neq(&self) -> usize {
        count(self.raw().neq)
    }
    /// Physics timestep, seconds.
    pub fn timestep(&self) -> f64 {
        self.raw().opt.timestep
    }
    /// Integrator (`mjtIntegrator`: 0 Euler, 1 RK4, 2 implicit).
    pub fn integrator(&self) -> i32 {
        self.raw().opt.integrator
    }
    /// Constraint solver (`mjtSolver`: 0 PGS, 1 CG, 2 Newton).
    pub fn solver(&self) -> i32 {
        self.raw().opt.solver
    }
    /// Chooses the constraint solver (`mjtSolver`) from the next `mj_step1` on
    /// (whether the step projects `efc_AR` for the dual PGS is decided there).
    pub fn set_solver(&mut self, solver: i32) -> Result<(), MjError> {
        if !(0..=2).contains(&solver) {
            return Err(MjError::BadId {
                kind: "solver",
                id: solver.max(0) as usize,
                count: 3,
            });
        }
        self.raw_mut().opt.solver = solver;
        Ok(())
    }

    /// Number of predefined geom pairs (`<pair>`).
    pub fn npair(&self) -> usize {
        count(self.raw().npair)
    }
    /// Number of mocap bodies.
    pub fn nmocap(&self) -> usize {
        count(self.raw().nmocap)
    }
    /// Collision mode (`mjtCollision`: 0 all, 1 predefined pairs only, 2 dynamic only).
    pub fn collision_mode(&self) -> i32 {
        self.raw().opt.collision
    }
    /// `opt.disableflags` (`mjtDisableBit`s).
    pub fn disableflags(&self) -> i32 {
        self.raw().opt.disableflags
    }
    /// Sets `opt.disableflags` from the next computation on (sizes do not change).
    pub fn set_disableflags(&mut self, flags: i32) {
        self.raw_mut().opt.disableflags = flags;
    }
    /// `opt.enableflags` (`mjtEnableBit`s).
    pub fn enableflags(&self) -> i32 {
        self.raw().opt.enableflags
    }
    /// The contact margin that overrides every geom's with `mjENBL_OVERRIDE`, m.
    pub fn o_margin(&self) -> f64 {
        self.raw().opt.o_margin
    }

    /// The id of the named object, `None` when there is no such name.
    pub fn name_to_id(&self, kind: ObjType, name: &str) -> Option<usize> {
        let c = CString::new(name).ok()?;
        let id = guarded("mj_name2id", || {
            // SAFETY: valid model, a valid object type, a NUL-terminated name.
            unsafe { sys::mj_name2id(self.as_ptr(), kind.raw(), c.as_ptr()) }
        })
        .ok()?;
        usize::try_from(id).ok()
    }

    /// The name of an object; `None` when it has none or the id is out of range.
    pub fn id_to_name(&self, kind: ObjType, id: usize) -> Option<&str> {
        if id >= self.count_of(kind) {
            return None;
        }
        let id = i32::try_from(id).ok()?;
        let p = guarded("mj_id2name", || {
            // SAFETY: valid model and type, id checked in range.
            unsafe { sys::mj_id2name(self.as_ptr(), kind.raw(), id) }
        })
        .ok()?;
        if p.is_null() {
            return None;
        }
        // SAFETY: MuJoCo returns a pointer into the model's NUL-separated name
        // buffer, alive as long as the model.
        let s = unsafe { CStr::from_ptr(p) }.to_str().ok()?;
        (!s.is_empty()).then_some(s)
    }

    /// How many objects of a kind the model has.
    pub fn count_of(&self, kind: ObjType) -> usize {
        let m = self.raw();
        count(match kind {
            ObjType::Body => m.nbody,
            ObjType::Joint => m.njnt,
            ObjType::Geom => m.ngeom,
            ObjType::Site => m.nsite,
            ObjType::Actuator => m.nu,
            ObjType::Equality => m.neq,
        })
    }

    /// Like [`Model::name_to_id`], as an error naming what is missing.
    pub fn require(&self, kind: ObjType, name: &str) -> Result<usize, MjError> {
        self.name_to_id(kind, name)
            .ok_or_else(|| MjError::MissingName {
                kind: kind.label(),
                name: name.into(),
            })
    }

    model_array!(/// Parent body of each body (`body_parentid`).
        body_parentid: i32, nbody, 1);
    model_array!(/// Number of joints of each body.
        body_jntnum: i32, nbody, 1);
    model_array!(/// First joint of each body, -1 when none.
        body_jntadr: i32, nbody, 1);
    model_array!(/// Mass of each body, kg.
        body_mass: f64, nbody, 1);
    model_array!(/// Joint type (`mjtJoint`: 0 free, 1 ball, 2 slide, 3 hinge).
        jnt_type: i32, njnt, 1);
    model_array!(/// First `qpos` index of each joint.
        jnt_qposadr: i32, njnt, 1);
    model_array!(/// First `qvel` index of each joint.
        jnt_dofadr: i32, njnt, 1);
    model_array!(/// Body of each joint.
        jnt_bodyid: i32, njnt, 1);
    model_array!(/// Whether each joint is limited.
        jnt_limited: u8, njnt, 1);
    model_array!(/// Joint limits, `[lo, hi]` per joint (radians for hinges).
        jnt_range: f64, njnt, 2);
    model_array!(/// Body of each geom.
        geom_bodyid: i32, ngeom, 1);
    model_array!(/// Contact type bits of each geom (`geom_contype`).
        geom_contype: i32, ngeom, 1);
    model_array!(/// Contact affinity bits of each geom (`geom_conaffinity`): two geoms
        /// are tested for contact when either's type meets the other's affinity.
        geom_conaffinity: i32, ngeom, 1);
    model_array!(/// Geometric type of each geom (`mjtGeom`: 0 plane, 2 sphere, 3 capsule, 6 box, …).
        geom_type: i32, ngeom, 1);
    model_array!(/// Size parameters of each geom, 3 per geom (box: half sizes; capsule: radius, half length).
        geom_size: f64, ngeom, 3);
    model_array!(/// Radius of each geom's bounding sphere about its centre, m (0 for planes).
        geom_rbound: f64, ngeom, 1);
    model_array!(/// Contact margin of each geom, m.
        geom_margin: f64, ngeom, 1);
    model_array!(/// Position of each geom's centre in its body's frame, m.
        geom_pos: f64, ngeom, 3);
    model_array!(/// Position of each body's frame in its parent's, m.
        body_pos: f64, nbody, 3);
    model_array!(/// Id of the body each body is welded to (0: the world, static).
        body_weldid: i32, nbody, 1);
    model_array!(/// Anchor of each joint in its body's frame, m.
        jnt_pos: f64, njnt, 3);
    model_array!(/// Reference configuration (`qpos0`).
        qpos0: f64, nq, 1);
    model_array!(/// Excluded body pairs as MuJoCo's signatures `((b1 + 1) << 16) + b2 + 1`, b1 < b2.
        exclude_signature: i32, nexclude, 1);
    model_array!(#[allow(non_snake_case)] /// Address of each dof's diagonal entry in `qM`.
        dof_Madr: i32, nv, 1);
    model_array!(/// Damping of each dof, N·m·s/rad or N·s/m (`dof_damping`).
        dof_damping: f64, nv, 1);
    model_array!(/// Transmission type of each actuator (`mjtTrn`: 0 joint).
        actuator_trntype: i32, nu, 1);
    model_array!(/// Transmission target ids, two per actuator.
        actuator_trnid: i32, nu, 2);
    model_array!(/// Dynamics type of each actuator (`mjtDyn`: 0 none).
        actuator_dyntype: i32, nu, 1);
    model_array!(/// Gain type of each actuator (`mjtGain`: 0 fixed).
        actuator_gaintype: i32, nu, 1);
    model_array!(/// Bias type of each actuator (`mjtBias`: 0 none).
        actuator_biastype: i32, nu, 1);
    model_array!(/// Gain parameters, `mjNGAIN` per actuator.
        actuator_gainprm: f64, nu, sys::mjNGAIN as usize);
    model_array!(
        /// Bias parameters, `mjNBIAS` per actuator.
        actuator_biasprm: f64,
        nu,
        sys::mjNBIAS as usize
    );
    model_array!(
        /// Texture pixels, RGB bytes of every texture back to back.
        tex_rgb: u8,
        ntexdata,
        1
    );
    model_array!(/// Actuator gear, 6 per actuator.
        actuator_gear: f64, nu, 6);
    model_array!(/// Whether each actuator's control is clamped.
        actuator_ctrllimited: u8, nu, 1);
    model_array!(/// Control range, `[lo, hi]` per actuator.
        actuator_ctrlrange: f64, nu, 2);
    model_array!(/// Equality type (`mjtEq`: 0 connect, 1 weld, 2 joint, 3 tendon).
        eq_type: i32, neq, 1);
    model_array!(/// First object of each equality.
        eq_obj1id: i32, neq, 1);
    model_array!(/// Second object of each equality.
        eq_obj2id: i32, neq, 1);
    model_array!(/// Whether each equality is active (2.2: a model field).
        eq_active: u8, neq, 1);
    model_array!(/// Equality data, [`EQ_DATA_LEN`] per equality.
        eq_data: f64, neq, EQ_DATA_LEN);

    fn check_eq(&self, eq: usize) -> Result<(), MjError> {
        let n = self.neq();
        if eq < n {
            Ok(())
        } else {
            Err(MjError::BadId {
                kind: "equality",
                id: eq,
                count: n,
            })
        }
    }

    /// Switches equality `eq` on or off (MuJoCo 2.2: `mjModel.eq_active`).
    pub fn set_eq_active(&mut self, eq: usize, active: bool) -> Result<(), MjError> {
        self.check_eq(eq)?;
        let n = self.neq();
        let m = self.raw_mut();
        // SAFETY: `eq_active` has `neq` elements; `&mut self` excludes other references.
        let active_flags = unsafe { slice_mut(m.eq_active, n) };
        active_flags[eq] = u8::from(active);
        Ok(())
    }

    /// Sets a geom's contact type and affinity bits (which pairs the next
    /// collision pass tests; sizes do not change, so every `Data` stays valid).
    pub fn set_geom_collision_bits(
        &mut self,
        geom: usize,
        contype: i32,
        conaffinity: i32,
    ) -> Result<(), MjError> {
        let n = self.ngeom();
        if geom >= n {
            return Err(MjError::BadId {
                kind: "geom",
                id: geom,
                count: n,
            });
        }
        let m = self.raw_mut();
        // SAFETY: both arrays have `ngeom` elements; `&mut self` excludes other references.
        unsafe {
            slice_mut(m.geom_contype, n)[geom] = contype;
            slice_mut(m.geom_conaffinity, n)[geom] = conaffinity;
        }
        Ok(())
    }

    /// Every geom's affinity bits for rewriting in place (which pairs the next
    /// collision pass tests, as [`Model::set_geom_collision_bits`]; sizes do not change).
    pub fn geom_conaffinity_mut(&mut self) -> &mut [i32] {
        let n = self.ngeom();
        let m = self.raw_mut();
        // SAFETY: `geom_conaffinity` has `ngeom` elements; `&mut self` excludes other references.
        unsafe { slice_mut(m.geom_conaffinity, n) }
    }

    /// The data of equality `eq` for rewriting (e.g. a weld's relative pose).
    pub fn eq_data_mut(&mut self, eq: usize) -> Result<&mut [f64; EQ_DATA_LEN], MjError> {
        self.check_eq(eq)?;
        let n = self.neq() * EQ_DATA_LEN;
        let m = self.raw_mut();
        // SAFETY: `eq_data` has `neq * mjNEQDATA` elements; `&mut self` excludes others.
        let all = unsafe { slice_mut(m.eq_data, n) };
        let row = &mut all[eq * EQ_DATA_LEN..(eq + 1) * EQ_DATA_LEN];
        row.try_into().map_err(|_| MjError::BadId {
            kind: "equality",
            id: eq,
            count: self.neq(),
        })
    }
}

/// A heap-allocated MuJoCo virtual file system holding one file (for loading from text).
struct Vfs(NonNull<sys::mjVFS>);

impl Vfs {
    fn with_file(name: &CStr, bytes: &[u8]) -> Result<Self, MjError> {
        let layout = std::alloc::Layout::new::<sys::mjVFS>();
        // SAFETY: the layout has non-zero size; an all-zero mjVFS is valid (ints,
        // char arrays and null pointers), and mj_defaultVFS initialises it anyway.
        let raw = unsafe { std::alloc::alloc_zeroed(layout) } as *mut sys::mjVFS;
        let ptr = NonNull::new(raw).ok_or(MjError::Engine {
            call: "mjVFS",
            message: "allocation failed".into(),
        })?;
        let vfs = Vfs(ptr);
        let size = i32::try_from(bytes.len()).map_err(|_| MjError::Load {
            source_name: "<string>".into(),
            message: "XML text larger than 2 GiB".into(),
        })?;
        let rc = guarded("mj_makeEmptyFileVFS", || {
            // SAFETY: `vfs` is valid zeroed memory of the right type; `name` is NUL-terminated.
            unsafe {
                sys::mj_defaultVFS(vfs.0.as_ptr());
                sys::mj_makeEmptyFileVFS(vfs.0.as_ptr(), name.as_ptr(), size)
            }
        })?;
        if rc != 0 {
            return Err(MjError::Load {
                source_name: "<string>".into(),
                message: format!("mj_makeEmptyFileVFS failed ({rc})"),
            });
        }
        // SAFETY: after a successful mj_makeEmptyFileVFS on an empty VFS the file is
        // entry 0, with `size` writable bytes at filedata[0].
        unsafe {
            let v = vfs.0.as_ptr();
            let dst = (*v).filedata[0] as *mut u8;
            if !bytes.is_empty() {
                std::ptr::copy_nonoverlapping(bytes.as_ptr(), dst, bytes.len());
            }
        }
        Ok(vfs)
    }

    fn as_ptr(&self) -> *const sys::mjVFS {
        self.0.as_ptr()
    }
}

impl Drop for Vfs {
    fn drop(&mut self) {
        // SAFETY: frees the file buffers MuJoCo allocated, then our own allocation
        // with the layout it was made with.
        unsafe {
            sys::mj_deleteVFS(self.0.as_ptr());
            std::alloc::dealloc(
                self.0.as_ptr() as *mut u8,
                std::alloc::Layout::new::<sys::mjVFS>(),
            );
        }
    }
}
