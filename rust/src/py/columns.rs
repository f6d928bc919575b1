//! Result columns: allocation, reuse and hand-off to NumPy.
//!
//! Sweeps fill their columns in parallel in memory that the rayon workers page in
//! ([`zeroed`]), or in a column released by an earlier frame ([`reusable`], see
//! `kernel::buffers`). [`to_numpy`] moves a column into a NumPy array without copying; the
//! array's base object is a [`PyLease`] that puts the column back on the shelf when the array
//! (and so the Polars frame that wraps it) is freed.

use numpy::ndarray::ArrayView1;
use numpy::{Element, IntoPyArray, PyArray1};
use pyo3::prelude::*;

use super::errors::to_pyerr;
use crate::kernel::buffers::{self, Buffer, Reusable, MIN_BYTES};
use crate::kernel::KernelError;

/// Types whose all-zero bit pattern is a valid value (the result columns).
///
/// # Safety
/// Implementors must be plain data for which all-zero bytes are a valid value.
pub(super) unsafe trait Zeroable: Copy {}
// SAFETY: 0.0, 0, 0 and false are all-zero bytes.
unsafe impl Zeroable for f64 {}
unsafe impl Zeroable for i64 {}
unsafe impl Zeroable for u8 {}
unsafe impl Zeroable for i8 {}
unsafe impl Zeroable for i16 {}
unsafe impl Zeroable for bool {}

/// A zero-filled column of `n` values, or a Python `GridTooLargeError`-class error when the
/// memory is not there.
///
/// The allocation is zeroed by the allocator (fresh pages from the OS are zero, so nothing
/// is written here) and advised for transparent huge pages, so the rayon workers that fill
/// it page it in, in parallel and 2 MiB at a time, instead of this thread touching every
/// 4 KiB page first (that serial pass cost ~20 % of a 10^6-point long sweep on 2 cores).
pub(super) fn zeroed<T: Zeroable>(py: Python<'_>, n: usize) -> PyResult<Vec<T>> {
    let too_large = || {
        to_pyerr(
            py,
            KernelError::TooLarge(format!("cannot allocate {n} result values")),
        )
    };
    if n == 0 || std::mem::size_of::<T>() == 0 {
        return Ok(Vec::new());
    }
    let layout = std::alloc::Layout::array::<T>(n).map_err(|_| too_large())?;
    // SAFETY: `layout` has nonzero size (n > 0, size_of::<T>() > 0).
    let ptr = unsafe { std::alloc::alloc_zeroed(layout) }.cast::<T>();
    if ptr.is_null() {
        return Err(too_large());
    }
    advise_huge_pages(ptr.cast::<u8>(), layout.size());
    // SAFETY: `ptr` was allocated by the global allocator with the layout of `[T; n]`
    // (what `Vec<T>` with capacity `n` uses), and all-zero bytes are valid `T` values.
    Ok(unsafe { Vec::from_raw_parts(ptr, n, n) })
}

/// `madvise(MADV_HUGEPAGE)` on the whole 2 MiB pages inside `[ptr, ptr + len)`; a hint only
/// (ignored where THP is off or the range is too small).
fn advise_huge_pages(ptr: *mut u8, len: usize) {
    #[cfg(target_os = "linux")]
    {
        const HUGE: usize = 2 << 20;
        let start = (ptr as usize).div_ceil(HUGE) * HUGE;
        let end = (ptr as usize + len) / HUGE * HUGE;
        if end > start {
            // SAFETY: the range lies inside an allocation we own; MADV_HUGEPAGE changes no
            // contents, only how the kernel backs the pages.
            unsafe {
                libc::madvise(start as *mut libc::c_void, end - start, libc::MADV_HUGEPAGE);
            }
        }
    }
    #[cfg(not(target_os = "linux"))]
    let _ = (ptr, len);
}

/// A column of `n` values for a caller that writes every one of them: a released column
/// of the same type and length from the shelf (still holding its old values) when there is
/// one, else a fresh [`zeroed`] one.
pub(super) fn reusable<T: Zeroable + Reusable>(py: Python<'_>, n: usize) -> PyResult<Vec<T>> {
    if n * std::mem::size_of::<T>() >= MIN_BYTES {
        if let Some(v) = buffers::shelf().take::<T>(n) {
            return Ok(v);
        }
    }
    zeroed(py, n)
}

/// The owner of a column that NumPy reads and writes in place; dropping it (when the
/// array is freed) puts the column back on the shelf.
#[pyclass(name = "Lease", module = "eekrs", frozen)]
pub struct PyLease(Option<Buffer>);

impl Drop for PyLease {
    fn drop(&mut self) {
        if let Some(b) = self.0.take() {
            buffers::shelf().give_buffer(b);
        }
    }
}

/// `v` as a 1-D NumPy array, without copying; columns of at least `MIN_BYTES` go back to
/// the shelf when the array is freed.
pub(super) fn to_numpy<T: Reusable + Element>(
    py: Python<'_>,
    v: Vec<T>,
) -> PyResult<Bound<'_, PyArray1<T>>> {
    if v.len() * std::mem::size_of::<T>() < MIN_BYTES {
        return Ok(v.into_pyarray(py));
    }
    let (ptr, len) = (v.as_ptr(), v.len());
    let lease = Bound::new(py, PyLease(Some(T::into_buffer(v))))?;
    // SAFETY: `ptr` points at `len` initialised values in the heap allocation of the vector
    // now owned by `lease`, which never touches it until it is dropped; moving a `Vec`
    // does not move its allocation. The array holds `lease` as its base object, so the
    // allocation outlives the array.
    let view = unsafe { ArrayView1::from_shape_ptr(len, ptr) };
    Ok(unsafe { PyArray1::borrow_from_array(&view, lease.into_any()) })
}

/// Give a column that no frame uses back to the shelf (which frees it if it is small).
pub(super) fn release<T: Reusable>(v: Vec<T>) {
    buffers::shelf().give(v);
}

/// `eekrs.release_memory()`: free the released columns kept for reuse; returns their bytes.
#[pyfunction(name = "release_memory")]
pub fn release_memory_py() -> usize {
    buffers::shelf().clear()
}

/// The byte limit of the shelf (`None`: leave it), and the bytes held now.
#[pyfunction(name = "reuse_limit", signature = (limit=None))]
pub fn reuse_limit_py(limit: Option<usize>) -> (usize, usize) {
    let mut s = buffers::shelf();
    if let Some(l) = limit {
        s.set_limit(l);
    }
    (s.limit(), s.bytes())
}

/// Tests: overwrite every kept column with a marker value.
#[pyfunction(name = "_poison_reused")]
pub fn poison_reused_py() {
    buffers::shelf().poison();
}

pub(super) fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<PyLease>()?;
    m.add_function(wrap_pyfunction!(release_memory_py, m)?)?;
    m.add_function(wrap_pyfunction!(reuse_limit_py, m)?)?;
    m.add_function(wrap_pyfunction!(poison_reused_py, m)?)?;
    Ok(())
}
