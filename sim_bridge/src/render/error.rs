//! [`RenderError`]: what can go wrong while rendering.

use crate::mujoco::MjError;

/// What can go wrong while rendering.
#[derive(Debug, thiserror::Error)]
pub enum RenderError {
    /// An EGL call failed (no EGL / Mesa, no surfaceless support); `code` is `eglGetError()`.
    #[error("{call} failed (EGL error 0x{code:04x}); headless rendering needs Mesa's EGL (libegl-mesa0, libgl1-mesa-dri)")]
    Egl {
        /// The EGL function.
        call: &'static str,
        /// `eglGetError()`.
        code: i32,
    },
    /// MuJoCo failed in the renderer.
    #[error(transparent)]
    MuJoCo(#[from] MjError),
    /// Out of memory for MuJoCo's scene or context.
    #[error("cannot allocate the render structures")]
    Alloc,
    /// MuJoCo made an offscreen buffer of another size (over the GL limit).
    #[error("asked for a {asked:?} offscreen buffer, got {got:?}")]
    Size {
        /// Requested width, height.
        asked: (u32, u32),
        /// What MuJoCo allocated.
        got: (i32, i32),
    },
    /// Writing a file failed.
    #[error("cannot write {path}: {source}")]
    Io {
        /// The file.
        path: String,
        /// The cause.
        source: std::io::Error,
    },
}
