//! Python bindings: the private module `eekrs._eekrs`.
//!
//! Plain data crosses the boundary: flat parameter vectors in (slot order of
//! `kernel::params::PARAM_NAMES`, NaN overrides meaning "derived"), NumPy arrays out, moved
//! without copying. The Python package owns defaults, validation messages and frames.

mod arrays;
mod columns;
mod errors;
mod linear;
mod run;
mod time;

use pyo3::prelude::*;

#[pymodule]
fn _eekrs(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    m.add("PARAM_NAMES", crate::kernel::params::PARAM_NAMES.to_vec())?;
    m.add("STABILITY_RTOL", crate::kernel::roots::STABILITY_RTOL)?;
    m.add("FREQ_TIE_RTOL", crate::kernel::roots::FREQ_TIE_RTOL)?;
    m.add("BATCH", run::BATCH)?;
    m.add("MAX_THREADS", run::MAX_THREADS)?;
    m.add_function(wrap_pyfunction!(arrays::matrices_py, m)?)?;
    m.add_function(wrap_pyfunction!(arrays::roots_py, m)?)?;
    m.add_function(wrap_pyfunction!(arrays::modes_py, m)?)?;
    m.add_function(wrap_pyfunction!(arrays::derived_py, m)?)?;
    m.add_function(wrap_pyfunction!(run::sweep_grid_py, m)?)?;
    m.add_function(wrap_pyfunction!(run::evaluate_points_py, m)?)?;
    m.add_function(wrap_pyfunction!(run::num_threads_py, m)?)?;
    columns::register(m)?;
    time::register(m)?;
    linear::register(m)?;
    Ok(())
}
