//! Bindings of the general linear model ([`crate::kernel::linear`]): a frozen `LinearKernel`
//! built once from flat row-major matrices, with sweeps through the same interruptible,
//! GIL-free loop as the clutch. The parameter vector is the named parameters in order; the
//! Python class `eekrs.LinearModel` owns names, defaults and validation.

use numpy::{IntoPyArray, PyArray1, PyReadonlyArray1};
use pyo3::prelude::*;
use pyo3::types::PyDict;

use super::arrays::{mode_arrays, ModeArrays};
use super::errors::to_pyerr;
use super::run::sweep_source;
use crate::kernel::linear::LinearModel;
use crate::kernel::sweep::Model;
use crate::kernel::KernelError;

#[pyclass(name = "LinearKernel", module = "eekrs", frozen)]
pub struct PyLinearKernel {
    inner: LinearModel,
}

type OptVecs<'py> = Vec<Option<PyReadonlyArray1<'py, f64>>>;

fn owned(v: &OptVecs<'_>) -> PyResult<Vec<Option<Vec<f64>>>> {
    v.iter()
        .map(|x| x.as_ref().map(|a| Ok(a.as_slice()?.to_vec())).transpose())
        .collect()
}

impl PyLinearKernel {
    fn base(&self, py: Python<'_>, base: &PyReadonlyArray1<'_, f64>) -> PyResult<Vec<f64>> {
        let v = base.as_slice()?.to_vec();
        if v.len() != self.inner.n_params() {
            return Err(to_pyerr(
                py,
                KernelError::Shape(format!(
                    "expected {} parameters, got {}",
                    self.inner.n_params(),
                    v.len()
                )),
            ));
        }
        Ok(v)
    }
}

type RootArrays<'py> = (Bound<'py, PyArray1<f64>>, Bound<'py, PyArray1<f64>>, bool);

#[pymethods]
impl PyLinearKernel {
    /// `m`, `k`, `c`: flat row-major `n*n`; `dm`, `dk`, `dc`: one optional flat matrix per
    /// parameter (all three lists of equal length).
    #[new]
    #[allow(clippy::too_many_arguments)]
    #[pyo3(signature = (n, m, k, c, dm, dk, dc))]
    fn new(
        py: Python<'_>,
        n: usize,
        m: PyReadonlyArray1<'_, f64>,
        k: PyReadonlyArray1<'_, f64>,
        c: Option<PyReadonlyArray1<'_, f64>>,
        dm: OptVecs<'_>,
        dk: OptVecs<'_>,
        dc: OptVecs<'_>,
    ) -> PyResult<Self> {
        let c = c
            .map(|a| Ok::<_, PyErr>(a.as_slice()?.to_vec()))
            .transpose()?;
        let inner = LinearModel::new(
            n,
            m.as_slice()?.to_vec(),
            k.as_slice()?.to_vec(),
            c,
            owned(&dm)?,
            owned(&dk)?,
            owned(&dc)?,
        )
        .map_err(|e| to_pyerr(py, e))?;
        Ok(PyLinearKernel { inner })
    }

    #[getter]
    fn n(&self) -> usize {
        self.inner.n()
    }

    #[getter]
    fn damped(&self) -> bool {
        self.inner.is_damped()
    }

    /// `(f_hz, sigma)` at one parameter vector, ascending `f_hz`; NaN when not converged.
    fn roots<'py>(
        &self,
        py: Python<'py>,
        p: PyReadonlyArray1<'py, f64>,
    ) -> PyResult<RootArrays<'py>> {
        let p = self.base(py, &p)?;
        let n = self.inner.n();
        let (mut f, mut s) = (vec![0.0; n], vec![0.0; n]);
        let ok = self.inner.roots(&p, &mut f, &mut s);
        if !ok {
            f.fill(f64::NAN);
            s.fill(f64::NAN);
        }
        Ok((f.into_pyarray(py), s.into_pyarray(py), ok))
    }

    /// `(f_hz, sigma, shape_re, shape_im)`; `shape[k, i]` is DOF `i` of mode `k`.
    fn modes<'py>(
        &self,
        py: Python<'py>,
        p: PyReadonlyArray1<'py, f64>,
    ) -> PyResult<ModeArrays<'py>> {
        let p = self.base(py, &p)?;
        let modes = self
            .inner
            .modes(&p)
            .map_err(|_| to_pyerr(py, KernelError::NoConvergence { point: 0 }))?;
        mode_arrays(py, modes.iter().map(|m| (m.f_hz, m.sigma, &m.shape[..])))
    }

    /// Points `start..start+count` of the cartesian grid (last axis fastest).
    #[allow(clippy::too_many_arguments)]
    fn sweep_grid<'py>(
        &self,
        py: Python<'py>,
        base: PyReadonlyArray1<'py, f64>,
        slots: Vec<usize>,
        values: Vec<PyReadonlyArray1<'py, f64>>,
        start: u64,
        count: u64,
        long: bool,
    ) -> PyResult<Bound<'py, PyDict>> {
        let base = self.base(py, &base)?;
        sweep_source(
            py,
            &self.inner,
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
    #[allow(clippy::too_many_arguments)]
    fn evaluate_points<'py>(
        &self,
        py: Python<'py>,
        base: PyReadonlyArray1<'py, f64>,
        slots: Vec<usize>,
        values: Vec<PyReadonlyArray1<'py, f64>>,
        start: u64,
        count: u64,
        long: bool,
    ) -> PyResult<Bound<'py, PyDict>> {
        let base = self.base(py, &base)?;
        sweep_source(
            py,
            &self.inner,
            &base,
            &slots,
            &values,
            start,
            count,
            long,
            false,
        )
    }
}

pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<PyLinearKernel>()
}
