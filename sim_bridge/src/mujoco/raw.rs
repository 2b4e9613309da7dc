//! Raw views of MuJoCo's arrays: slices over a model's or data's buffers and
//! MuJoCo's `int` counts as `usize`, shared by [`super::Model`] and
//! [`super::Data`].

/// A slice over a model or data array; empty when the count is zero.
///
/// # Safety
/// `p` must point to at least `n` valid, initialised `T` that live as long as `'a`.
pub(crate) unsafe fn slice<'a, T>(p: *const T, n: usize) -> &'a [T] {
    if n == 0 || p.is_null() {
        &[]
    } else {
        // SAFETY: the caller guarantees `n` valid elements behind `p`.
        unsafe { std::slice::from_raw_parts(p, n) }
    }
}

/// Mutable counterpart of [`slice`].
///
/// # Safety
/// As [`slice`], and no other reference to the elements may exist for `'a`.
pub(crate) unsafe fn slice_mut<'a, T>(p: *mut T, n: usize) -> &'a mut [T] {
    if n == 0 || p.is_null() {
        &mut []
    } else {
        // SAFETY: the caller guarantees `n` valid, unaliased elements behind `p`.
        unsafe { std::slice::from_raw_parts_mut(p, n) }
    }
}

/// A MuJoCo count as `usize` (a negative one, which MuJoCo never reports, as 0).
pub(crate) fn count(n: std::os::raw::c_int) -> usize {
    usize::try_from(n).unwrap_or(0)
}
