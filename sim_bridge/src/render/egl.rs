//! A headless OpenGL context through EGL (Mesa's surfaceless platform), for MuJoCo's renderer.
//!
//! Only the handful of EGL 1.5 calls needed are declared. The display is
//! `eglGetPlatformDisplay(EGL_PLATFORM_SURFACELESS_MESA)`, falling back to
//! `eglGetDisplay(EGL_DEFAULT_DISPLAY)` (which honours `EGL_PLATFORM=surfaceless`);
//! the context is made current with no surface (`EGL_KHR_surfaceless_context`),
//! MuJoCo renders into its own offscreen framebuffer. The context is current
//! on the creating thread only, so [`EglContext`] is neither `Send` nor `Sync`.

use std::ffi::c_void;
use std::marker::PhantomData;

use super::error::RenderError;

type EGLDisplay = *mut c_void;
type EGLConfig = *mut c_void;
type EGLContext = *mut c_void;
type EGLSurface = *mut c_void;

const EGL_SUCCESS: i32 = 0x3000;
const EGL_NONE: i32 = 0x3038;
const EGL_SURFACE_TYPE: i32 = 0x3033;
const EGL_PBUFFER_BIT: i32 = 0x0001;
const EGL_RENDERABLE_TYPE: i32 = 0x3040;
const EGL_OPENGL_BIT: i32 = 0x0008;
const EGL_RED_SIZE: i32 = 0x3024;
const EGL_GREEN_SIZE: i32 = 0x3023;
const EGL_BLUE_SIZE: i32 = 0x3022;
const EGL_DEPTH_SIZE: i32 = 0x3025;
const EGL_OPENGL_API: u32 = 0x30A2;
const EGL_PLATFORM_SURFACELESS_MESA: u32 = 0x31DD;

#[link(name = "EGL")]
unsafe extern "C" {
    fn eglGetPlatformDisplay(
        platform: u32,
        native: *mut c_void,
        attribs: *const isize,
    ) -> EGLDisplay;
    fn eglGetDisplay(native: *mut c_void) -> EGLDisplay;
    fn eglInitialize(dpy: EGLDisplay, major: *mut i32, minor: *mut i32) -> u32;
    fn eglChooseConfig(
        dpy: EGLDisplay,
        attribs: *const i32,
        configs: *mut EGLConfig,
        size: i32,
        n: *mut i32,
    ) -> u32;
    fn eglBindAPI(api: u32) -> u32;
    fn eglCreateContext(
        dpy: EGLDisplay,
        cfg: EGLConfig,
        share: EGLContext,
        attribs: *const i32,
    ) -> EGLContext;
    fn eglMakeCurrent(dpy: EGLDisplay, draw: EGLSurface, read: EGLSurface, ctx: EGLContext) -> u32;
    fn eglDestroyContext(dpy: EGLDisplay, ctx: EGLContext) -> u32;
    fn eglTerminate(dpy: EGLDisplay) -> u32;
    fn eglGetError() -> i32;
}

fn fail(call: &'static str) -> RenderError {
    // SAFETY: eglGetError has no preconditions.
    let code = unsafe { eglGetError() };
    RenderError::Egl {
        call,
        code: if code == EGL_SUCCESS { 0 } else { code },
    }
}

/// An OpenGL context current on this thread, with no window.
pub struct EglContext {
    display: EGLDisplay,
    context: EGLContext,
    /// Raw pointers: not `Send`/`Sync` (a GL context is bound to its thread).
    _not_send: PhantomData<*mut ()>,
}

impl EglContext {
    /// Creates a desktop-OpenGL context and makes it current.
    pub fn new() -> Result<Self, RenderError> {
        // SAFETY: plain EGL calls with valid arguments; every handle is checked
        // before use and released in Drop (or below on failure).
        unsafe {
            let mut display = eglGetPlatformDisplay(
                EGL_PLATFORM_SURFACELESS_MESA,
                std::ptr::null_mut(),
                std::ptr::null(),
            );
            if display.is_null() {
                display = eglGetDisplay(std::ptr::null_mut());
            }
            if display.is_null() {
                return Err(fail("eglGetDisplay"));
            }
            let (mut major, mut minor) = (0, 0);
            if eglInitialize(display, &mut major, &mut minor) == 0 {
                return Err(fail("eglInitialize"));
            }
            let mut config: EGLConfig = std::ptr::null_mut();
            let mut n = 0;
            let mut found = false;
            for surface in [EGL_PBUFFER_BIT, 0] {
                let attribs = [
                    EGL_SURFACE_TYPE,
                    surface,
                    EGL_RENDERABLE_TYPE,
                    EGL_OPENGL_BIT,
                    EGL_RED_SIZE,
                    8,
                    EGL_GREEN_SIZE,
                    8,
                    EGL_BLUE_SIZE,
                    8,
                    EGL_DEPTH_SIZE,
                    24,
                    EGL_NONE,
                ];
                if eglChooseConfig(display, attribs.as_ptr(), &mut config, 1, &mut n) != 0 && n > 0
                {
                    found = true;
                    break;
                }
            }
            if !found {
                let e = fail("eglChooseConfig");
                eglTerminate(display);
                return Err(e);
            }
            if eglBindAPI(EGL_OPENGL_API) == 0 {
                let e = fail("eglBindAPI");
                eglTerminate(display);
                return Err(e);
            }
            let context =
                eglCreateContext(display, config, std::ptr::null_mut(), [EGL_NONE].as_ptr());
            if context.is_null() {
                let e = fail("eglCreateContext");
                eglTerminate(display);
                return Err(e);
            }
            if eglMakeCurrent(display, std::ptr::null_mut(), std::ptr::null_mut(), context) == 0 {
                let e = fail("eglMakeCurrent");
                eglDestroyContext(display, context);
                eglTerminate(display);
                return Err(e);
            }
            tracing::debug!("EGL {major}.{minor} context ready");
            Ok(EglContext {
                display,
                context,
                _not_send: PhantomData,
            })
        }
    }
}

impl Drop for EglContext {
    fn drop(&mut self) {
        // SAFETY: the handles were created in `new` and are released once.
        unsafe {
            eglMakeCurrent(
                self.display,
                std::ptr::null_mut(),
                std::ptr::null_mut(),
                std::ptr::null_mut(),
            );
            eglDestroyContext(self.display, self.context);
            eglTerminate(self.display);
        }
    }
}
