//! Long-running sweeps. Every one goes through [`interruptible`]: the GIL is released while
//! a batch of points runs on rayon's pool, and between batches the GIL is taken back to
//! check for Ctrl-C, which becomes `KeyboardInterrupt`.

use numpy::{IntoPyArray, PyReadonlyArray1};
use pyo3::prelude::*;
use pyo3::types::PyDict;
use rayon::prelude::*;
use rayon::{ThreadPool, ThreadPoolBuilder};
use std::sync::{Arc, Mutex};

use super::errors::to_pyerr;
use crate::kernel::params::{ClutchParams, NPARAM};
use crate::kernel::summary::{summarize, SummaryColumns};
use crate::kernel::sweep::{
    axis_column, repeat_rows, run, Axis, ClutchModel, Columns, Grid, Model, PointSource, Scattered,
    CHUNK,
};
use crate::kernel::KernelError;

/// Points per GIL-free batch: ~35 ms of undamped work on two cores, so Ctrl-C answers
/// fast; each batch ends by waiting for the slower worker's last chunk, so batches much
/// smaller than this leave a core idle a measurable share of the time (2^15 points: 31
/// joins per 10^6 points).
pub const BATCH: usize = 1 << 17;

/// The thread pool of this process. After `fork` the child inherits the parent's pool
/// bookkeeping but none of its threads, so a pool built by another pid is abandoned
/// (never dropped: its threads do not exist here) and a fresh one is built. Thread count:
/// `RAYON_NUM_THREADS`, else the number of cores.
pub(super) fn pool() -> PyResult<Arc<ThreadPool>> {
    static POOL: Mutex<Option<(u32, Arc<ThreadPool>)>> = Mutex::new(None);
    let pid = std::process::id();
    let mut guard = POOL.lock().unwrap_or_else(|e| e.into_inner());
    if let Some((owner, p)) = guard.as_ref() {
        if *owner == pid {
            return Ok(Arc::clone(p));
        }
    }
    if let Some(stale) = guard.take() {
        std::mem::forget(stale);
    }
    let p = Arc::new(
        ThreadPoolBuilder::new()
            .thread_name(|i| format!("eekrs-{i}"))
            .build()
            .map_err(|e| pyo3::exceptions::PyRuntimeError::new_err(e.to_string()))?,
    );
    *guard = Some((pid, Arc::clone(&p)));
    Ok(p)
}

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
pub(super) fn alloc<T: Zeroable>(py: Python<'_>, n: usize) -> PyResult<Vec<T>> {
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

/// Evaluate points `start..start+count` and return the frame's columns as a dict of NumPy
/// arrays: `point`, `converged` and one `axis{k}` column per varying parameter; when `long`,
/// `mode`, `f_hz`, `sigma` (one row per root, axis, point and `converged` values repeated
/// per root), else the
/// one-row-per-point summary of [`crate::kernel::summary`] (`sigma_max`, `f_hz_at_max`,
/// `unstable`, `pair_disc`), computed in parallel here.
pub(super) fn interruptible<'py, Mo: Model, S: PointSource>(
    py: Python<'py>,
    model: &Mo,
    src: &S,
    start: u64,
    count: u64,
    long: bool,
) -> PyResult<Bound<'py, PyDict>> {
    let m = model.n_modes();
    let n = usize::try_from(count)
        .ok()
        .filter(|n| n.checked_mul(m).is_some())
        .ok_or_else(|| to_pyerr(py, KernelError::TooLarge(format!("{count} points"))))?;
    if start.checked_add(count).is_none_or(|e| e > src.len()) {
        return Err(to_pyerr(
            py,
            KernelError::Shape(format!(
                "points {start}..{start}+{count} outside 0..{}",
                src.len()
            )),
        ));
    }
    let pool = pool()?;
    let mut f = alloc::<f64>(py, n * m)?;
    let mut s = alloc::<f64>(py, n * m)?;
    let mut ok = alloc::<bool>(py, n)?;
    let mut done = 0usize;
    while done < n {
        let b = BATCH.min(n - done);
        let cols = Columns {
            f_hz: &mut f[done * m..(done + b) * m],
            sigma: &mut s[done * m..(done + b) * m],
            converged: &mut ok[done..done + b],
        };
        let first = start + done as u64;
        py.detach(|| pool.install(|| run(model, src, first, cols)))
            .map_err(|e| to_pyerr(py, e))?;
        done += b;
        py.check_signals()?;
    }
    let rep = if long { m } else { 1 };
    let rows = n * rep;
    let out = PyDict::new(py);
    for k in 0..src.n_axes() {
        let mut col = alloc::<f64>(py, rows)?;
        py.detach(|| pool.install(|| axis_column(src, k, start, rep, &mut col)));
        out.set_item(format!("axis{k}"), col.into_pyarray(py))?;
    }
    let mut point = alloc::<i64>(py, rows)?;
    py.detach(|| pool.install(|| repeat_rows(&mut point, rep, start, |idx| idx as i64)));
    out.set_item("point", point.into_pyarray(py))?;
    if long {
        out.set_item("f_hz", f.into_pyarray(py))?;
        out.set_item("sigma", s.into_pyarray(py))?;
        // `mode` (Int8 up to 127 modes, else Int16) and `converged` repeated per row,
        // filled in parallel here rather than by NumPy's serial tile / repeat afterwards.
        if m <= i8::MAX as usize {
            let mode = mode_column::<i8>(py, &pool, n, m)?;
            out.set_item("mode", mode.into_pyarray(py))?;
        } else {
            let mode = mode_column::<i16>(py, &pool, n, m)?;
            out.set_item("mode", mode.into_pyarray(py))?;
        }
        let mut conv = alloc::<bool>(py, rows)?;
        let at = |idx: u64| ok[(idx - start) as usize];
        py.detach(|| pool.install(|| repeat_rows(&mut conv, m, start, at)));
        out.set_item("converged", conv.into_pyarray(py))?;
    } else {
        let mut smax = alloc::<f64>(py, n)?;
        let mut fmax = alloc::<f64>(py, n)?;
        let mut unstable = alloc::<bool>(py, n)?;
        let mut disc = alloc::<f64>(py, n)?;
        py.detach(|| {
            pool.install(|| {
                summarize(
                    m,
                    &f,
                    &s,
                    SummaryColumns {
                        sigma_max: &mut smax,
                        f_hz_at_max: &mut fmax,
                        unstable: &mut unstable,
                        pair_disc: &mut disc,
                    },
                )
            })
        });
        drop((f, s));
        out.set_item("sigma_max", smax.into_pyarray(py))?;
        out.set_item("f_hz_at_max", fmax.into_pyarray(py))?;
        out.set_item("unstable", unstable.into_pyarray(py))?;
        out.set_item("pair_disc", disc.into_pyarray(py))?;
        out.set_item("converged", ok.into_pyarray(py))?;
    }
    Ok(out)
}

/// `0, 1, .., m-1` repeated for `n` points (the long frame's `mode` column; `m` fits `T`).
fn mode_column<T: Zeroable + TryFrom<usize> + Send + Sync>(
    py: Python<'_>,
    pool: &ThreadPool,
    n: usize,
    m: usize,
) -> PyResult<Vec<T>> {
    let pattern: Vec<T> = (0..m)
        .map(|k| T::try_from(k).ok())
        .collect::<Option<_>>()
        .ok_or_else(|| to_pyerr(py, KernelError::TooLarge(format!("{m} modes"))))?;
    let mut col = alloc::<T>(py, n * m)?;
    py.detach(|| {
        pool.install(|| {
            col.par_chunks_mut(CHUNK * m).for_each(|chunk| {
                for row in chunk.chunks_mut(m) {
                    row.copy_from_slice(&pattern);
                }
            })
        })
    });
    Ok(col)
}

fn base_of(py: Python<'_>, base: &PyReadonlyArray1<'_, f64>) -> PyResult<Vec<f64>> {
    let v = base.as_slice()?.to_vec();
    let arr: &[f64; NPARAM] = v.as_slice().try_into().map_err(|_| {
        to_pyerr(
            py,
            KernelError::Shape(format!("expected {NPARAM} parameters, got {}", v.len())),
        )
    })?;
    ClutchParams::from_array(arr).map_err(|e| to_pyerr(py, e))?;
    Ok(v)
}

pub(super) fn axes_of<'a>(
    slots: &[usize],
    values: &'a [PyReadonlyArray1<'_, f64>],
) -> PyResult<Vec<Axis<'a>>> {
    slots
        .iter()
        .zip(values)
        .map(|(&slot, v)| {
            Ok(Axis {
                slot,
                values: v.as_slice()?,
            })
        })
        .collect()
}

/// Points `start..start+count` of `model` over a cartesian grid of the axes (`grid`, last
/// axis fastest) or over equal-length columns, as the columns of [`interruptible`].
#[allow(clippy::too_many_arguments)]
pub(super) fn sweep_source<'py, Mo: Model>(
    py: Python<'py>,
    model: &Mo,
    base: &[f64],
    slots: &[usize],
    values: &[PyReadonlyArray1<'py, f64>],
    start: u64,
    count: u64,
    long: bool,
    grid: bool,
) -> PyResult<Bound<'py, PyDict>> {
    let axes = axes_of(slots, values)?;
    if grid {
        let src = Grid::new(base, axes).map_err(|e| to_pyerr(py, e))?;
        interruptible(py, model, &src, start, count, long)
    } else {
        let src = Scattered::new(base, axes).map_err(|e| to_pyerr(py, e))?;
        interruptible(py, model, &src, start, count, long)
    }
}

/// Points `start..start+count` of the cartesian grid (last axis fastest), as the columns
/// of [`interruptible`].
#[pyfunction(name = "sweep_grid")]
pub fn sweep_grid_py<'py>(
    py: Python<'py>,
    base: PyReadonlyArray1<'py, f64>,
    slots: Vec<usize>,
    values: Vec<PyReadonlyArray1<'py, f64>>,
    start: u64,
    count: u64,
    long: bool,
) -> PyResult<Bound<'py, PyDict>> {
    let base = base_of(py, &base)?;
    sweep_source(
        py,
        &ClutchModel,
        &base,
        &slots,
        &values,
        start,
        count,
        long,
        true,
    )
}

/// Points `start..start+count` of equal-length columns.
#[pyfunction(name = "evaluate_points")]
pub fn evaluate_points_py<'py>(
    py: Python<'py>,
    base: PyReadonlyArray1<'py, f64>,
    slots: Vec<usize>,
    values: Vec<PyReadonlyArray1<'py, f64>>,
    start: u64,
    count: u64,
    long: bool,
) -> PyResult<Bound<'py, PyDict>> {
    let base = base_of(py, &base)?;
    sweep_source(
        py,
        &ClutchModel,
        &base,
        &slots,
        &values,
        start,
        count,
        long,
        false,
    )
}

/// Threads in the sweep pool (`RAYON_NUM_THREADS`, else the core count).
#[pyfunction(name = "num_threads")]
pub fn num_threads_py() -> PyResult<usize> {
    Ok(pool()?.current_num_threads())
}
