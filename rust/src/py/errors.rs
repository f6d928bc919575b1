//! Kernel errors to Python exceptions. The exception classes live in `eekrs.errors` (so that
//! `InvalidParameterError` can subclass both `EekrsError` and `ValueError`); this module only
//! looks them up and instantiates them.

use pyo3::prelude::*;

use crate::kernel::KernelError;

fn raise(py: Python<'_>, class: &str, msg: String) -> PyErr {
    let made = py
        .import("eekrs.errors")
        .and_then(|m| m.getattr(class))
        .and_then(|c| c.call1((msg.clone(),)));
    match made {
        Ok(e) => PyErr::from_value(e),
        Err(_) => pyo3::exceptions::PyRuntimeError::new_err(msg),
    }
}

pub fn to_pyerr(py: Python<'_>, e: KernelError) -> PyErr {
    let msg = e.to_string();
    match e {
        KernelError::InvalidParameter { .. } | KernelError::UnknownParameter { .. } => {
            raise(py, "InvalidParameterError", msg)
        }
        KernelError::Shape(_) => raise(py, "InvalidParameterError", msg),
        KernelError::TooLarge(_) => raise(py, "GridTooLargeError", msg),
        KernelError::NoConvergence { .. } => raise(py, "ConvergenceError", msg),
        KernelError::Interrupted => pyo3::exceptions::PyKeyboardInterrupt::new_err(msg),
    }
}
