//! MuJoCo's global error and warning hooks, and the guard every FFI call runs in.
//!
//! MuJoCo's default error handler prints, waits for Enter on stdin and calls
//! `exit(1)`; a library must never do that. [`init`] (called by every model
//! constructor) checks `mj_version() == 222` and installs:
//!
//! * a warning hook that logs through `tracing::warn!` and returns;
//! * an error hook that unwinds (`resume_unwind` with a private payload, no
//!   panic message) out of the MuJoCo call. MuJoCo's hook must not return
//!   (the caller would continue on a failed allocation), and the library's C
//!   frames carry unwind tables (`.eh_frame`, as every x86-64 Debian build), so
//!   unwinding through them is the `C-unwind` contract: the C frames are
//!   skipped without cleanup. `guarded` (crate-internal) catches exactly that payload and turns
//!   it into [`MjError::Engine`]; the `Data` of the failed call is then poisoned
//!   by the caller, because MuJoCo's stack marker in it was not restored.
//!
//! MuJoCo 2.2's model compiler swaps the global hooks for its own while it
//! compiles (not thread-safe), so loads take a global `RwLock` exclusively and every
//! other guarded call takes it shared: a step on one thread can never fire the
//! compiler's hook installed by a load on another.

use std::ffi::CStr;
use std::os::raw::c_char;
use std::panic::{catch_unwind, resume_unwind, AssertUnwindSafe};
use std::sync::{OnceLock, RwLock};

use super::error::MjError;
use super::sys;

/// The MuJoCo version this crate is written against (`mj_version()`).
pub const MJ_VERSION: i32 = 222;

static INIT: OnceLock<Result<(), MjError>> = OnceLock::new();

/// Shared by compute calls, exclusive for model loading (see the module doc).
static HOOKS: RwLock<()> = RwLock::new(());

/// The unwind payload of our error hook.
struct EnginePanic(String);

fn text(msg: *const c_char) -> String {
    if msg.is_null() {
        return String::from("(no message)");
    }
    // SAFETY: MuJoCo passes a NUL-terminated message that lives for the call.
    unsafe { CStr::from_ptr(msg) }
        .to_string_lossy()
        .trim()
        .to_string()
}

unsafe extern "C-unwind" fn on_error(msg: *const c_char) {
    let message = text(msg);
    tracing::debug!(target: "mujoco", "MuJoCo error: {message}");
    resume_unwind(Box::new(EnginePanic(message)));
}

unsafe extern "C-unwind" fn on_warning(msg: *const c_char) {
    tracing::warn!(target: "mujoco", "MuJoCo warning: {}", text(msg));
}

/// Checks the library version and installs the hooks, once per process.
///
/// Fails with [`MjError::Version`] when the linked library is not 2.2.2; the
/// hooks are then not installed and no model can be made.
pub fn init() -> Result<(), MjError> {
    INIT.get_or_init(|| {
        // SAFETY: mj_version has no preconditions.
        let found = unsafe { sys::mj_version() };
        if found != MJ_VERSION {
            return Err(MjError::Version {
                found,
                expected: MJ_VERSION,
            });
        }
        let _lock = HOOKS.write().unwrap_or_else(|e| e.into_inner());
        // SAFETY: the hooks are written once, under the exclusive lock, before any
        // model exists; MuJoCo only reads them from calls made through `guarded`,
        // which hold the lock shared.
        unsafe {
            std::ptr::addr_of_mut!(sys::mju_user_error).write(Some(on_error));
            std::ptr::addr_of_mut!(sys::mju_user_warning).write(Some(on_warning));
        }
        Ok(())
    })
    .clone()
}

fn run<R>(call: &'static str, f: impl FnOnce() -> R) -> Result<R, MjError> {
    match catch_unwind(AssertUnwindSafe(f)) {
        Ok(r) => Ok(r),
        Err(payload) => match payload.downcast::<EnginePanic>() {
            Ok(e) => Err(MjError::Engine { call, message: e.0 }),
            Err(other) => resume_unwind(other),
        },
    }
}

/// Runs a MuJoCo call with the hooks held shared, turning a MuJoCo error into `Err`.
pub(crate) fn guarded<R>(call: &'static str, f: impl FnOnce() -> R) -> Result<R, MjError> {
    let _lock = HOOKS.read().unwrap_or_else(|e| e.into_inner());
    run(call, f)
}

/// As [`guarded`] but exclusive: for model loading, during which MuJoCo swaps the hooks.
pub(crate) fn guarded_exclusive<R>(
    call: &'static str,
    f: impl FnOnce() -> R,
) -> Result<R, MjError> {
    let _lock = HOOKS.write().unwrap_or_else(|e| e.into_inner());
    run(call, f)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn engine_error_becomes_err_and_process_survives() {
        init().expect("MuJoCo 2.2.2");
        let r = guarded("mju_error", || {
            // SAFETY: a literal C string; mju_error calls our hook, which unwinds.
            unsafe { sys::mju_error(c"deliberate test error".as_ptr()) };
            42
        });
        assert_eq!(
            r,
            Err(MjError::Engine {
                call: "mju_error",
                message: "deliberate test error".into()
            })
        );
        // A second one works as well: the hook stays installed.
        // SAFETY: as above.
        let r2 = guarded("again", || unsafe { sys::mju_error(c"second".as_ptr()) });
        assert!(matches!(r2, Err(MjError::Engine { .. })));
    }

    #[test]
    fn warning_returns() {
        init().expect("MuJoCo 2.2.2");
        // SAFETY: a literal C string; the warning hook logs and returns.
        let r = guarded("mju_warning", || unsafe {
            sys::mju_warning(c"just a warning".as_ptr())
        });
        assert_eq!(r, Ok(()));
    }

    #[test]
    fn version_is_222() {
        init().expect("MuJoCo 2.2.2");
        // SAFETY: no preconditions.
        assert_eq!(unsafe { sys::mj_version() }, MJ_VERSION);
    }
}
