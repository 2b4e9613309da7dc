//! [`Renderer`]: MuJoCo's own renderer (`mjr_*`, `mjv_*`) offscreen, into RGB images.

use std::alloc::{alloc_zeroed, dealloc, Layout};
use std::ptr::NonNull;

use super::egl::EglContext;
use super::error::RenderError;
use super::image::Image;
use crate::mujoco::handlers::guarded;
use crate::mujoco::{sys, Data, Model};

/// A free camera looking at `lookat` from `distance` m, at `azimuth`/`elevation` degrees.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Camera {
    /// Point looked at, world frame, m.
    pub lookat: [f64; 3],
    /// Distance from it, m.
    pub distance: f64,
    /// Azimuth, degrees (0 looks along +x).
    pub azimuth: f64,
    /// Elevation, degrees (negative looks down).
    pub elevation: f64,
}

impl Camera {
    /// A three-quarter view of the whole model, from its statistics.
    pub fn overview(model: &Model) -> Self {
        let (center, extent) = model.extent();
        Camera {
            lookat: center,
            distance: 1.6 * extent,
            azimuth: 120.0,
            elevation: -30.0,
        }
    }
}

/// A zero-initialised heap value of a MuJoCo plain-data struct (they are too big for the stack).
struct Zeroed<T>(NonNull<T>);

impl<T> Zeroed<T> {
    fn new() -> Result<Self, RenderError> {
        let layout = Layout::new::<T>();
        // SAFETY: non-zero size (MuJoCo structs); all-zero is a valid bit pattern
        // for these C structs (numbers, arrays, null pointers); the mj*_default
        // functions then initialise them.
        let p = unsafe { alloc_zeroed(layout) } as *mut T;
        NonNull::new(p).map(Zeroed).ok_or(RenderError::Alloc)
    }
    fn ptr(&self) -> *mut T {
        self.0.as_ptr()
    }
}

impl<T> Drop for Zeroed<T> {
    fn drop(&mut self) {
        // SAFETY: allocated in `new` with this layout, freed once.
        unsafe { dealloc(self.0.as_ptr() as *mut u8, Layout::new::<T>()) };
    }
}

/// Renders a model's state offscreen. Bound to the thread that made it (GL context).
pub struct Renderer {
    // Field order is drop order: MuJoCo's GL resources before the context.
    scene: Zeroed<sys::mjvScene>,
    context: Zeroed<sys::mjrContext>,
    option: sys::mjvOption,
    /// The camera used by [`Renderer::render`].
    pub camera: Camera,
    width: u32,
    height: u32,
    _egl: EglContext,
}

impl Drop for Renderer {
    fn drop(&mut self) {
        // SAFETY: scene and context were made by mjv_makeScene / mjr_makeContext
        // with the GL context (still alive, dropped after this) current.
        unsafe {
            sys::mjr_freeContext(self.context.ptr());
            sys::mjv_freeScene(self.scene.ptr());
        }
    }
}

impl Renderer {
    /// A `width`×`height` renderer for `model` (any model of the same kind: meshes
    /// and textures are uploaded from it). Needs EGL with desktop OpenGL (Mesa).
    pub fn new(model: &Model, width: u32, height: u32) -> Result<Self, RenderError> {
        let egl = EglContext::new()?;
        // The offscreen buffer size is read from the model: set it on a copy.
        let mut sized = model.try_clone()?;
        sized.set_offscreen_size(width, height);
        let scene = Zeroed::<sys::mjvScene>::new()?;
        let context = Zeroed::<sys::mjrContext>::new()?;
        let mut option = sys::mjvOption::default();
        guarded("mjr_makeContext", || {
            // SAFETY: valid zeroed structs, initialised by the default functions
            // before use; a GL context is current on this thread.
            unsafe {
                sys::mjv_defaultOption(&mut option);
                sys::mjv_defaultScene(scene.ptr());
                sys::mjv_makeScene(sized.as_ptr(), scene.ptr(), 2000);
                sys::mjr_defaultContext(context.ptr());
                sys::mjr_makeContext(
                    sized.as_ptr(),
                    context.ptr(),
                    sys::mjtFontScale__mjFONTSCALE_150 as i32,
                );
                sys::mjr_setBuffer(sys::mjtFramebuffer__mjFB_OFFSCREEN as i32, context.ptr());
            }
        })?;
        // SAFETY: initialised above.
        let (w, h) = unsafe { ((*context.ptr()).offWidth, (*context.ptr()).offHeight) };
        if w != width as i32 || h != height as i32 {
            return Err(RenderError::Size {
                asked: (width, height),
                got: (w, h),
            });
        }
        Ok(Renderer {
            scene,
            context,
            option,
            camera: Camera::overview(model),
            width,
            height,
            _egl: egl,
        })
    }

    /// Image width, pixels.
    pub fn width(&self) -> u32 {
        self.width
    }
    /// Image height, pixels.
    pub fn height(&self) -> u32 {
        self.height
    }

    /// Renders the state in `data` (bodies as of its last kinematics pass) from [`Renderer::camera`].
    pub fn render(&mut self, model: &Model, data: &mut Data) -> Result<Image, RenderError> {
        let mut cam = sys::mjvCamera {
            type_: sys::mjtCamera__mjCAMERA_FREE as i32,
            fixedcamid: -1,
            trackbodyid: -1,
            lookat: self.camera.lookat,
            distance: self.camera.distance,
            azimuth: self.camera.azimuth,
            elevation: self.camera.elevation,
        };
        let viewport = sys::mjrRect {
            left: 0,
            bottom: 0,
            width: self.width as i32,
            height: self.height as i32,
        };
        let mut rgb = vec![0u8; self.width as usize * self.height as usize * 3];
        model.check(data)?;
        let (m, d) = (model.as_ptr(), data.as_mut_ptr());
        let (opt, scn, con) = (
            &self.option as *const _,
            self.scene.ptr(),
            self.context.ptr(),
        );
        guarded("mjr_render", || {
            // SAFETY: model and data match (checked); scene and context were made
            // for a model of this kind on this thread's current GL context; `rgb`
            // holds width·height·3 bytes, as the viewport asks.
            unsafe {
                sys::mjv_updateScene(
                    m,
                    d,
                    opt,
                    std::ptr::null(),
                    &mut cam,
                    sys::mjtCatBit__mjCAT_ALL as i32,
                    scn,
                );
                sys::mjr_render(viewport, scn, con);
                sys::mjr_readPixels(rgb.as_mut_ptr(), std::ptr::null_mut(), viewport, con);
            }
        })?;
        // OpenGL's rows run bottom-up; images top-down.
        let row = self.width as usize * 3;
        let flipped: Vec<u8> = rgb.chunks(row).rev().flatten().copied().collect();
        Ok(Image {
            width: self.width,
            height: self.height,
            rgb: flipped,
        })
    }
}
