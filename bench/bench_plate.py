"""Continuous-plate sweep benchmark (issue 19): ``eekrs`` against NumPy batched ``eigvals``
on the same matrices, in one process.

The points are a ``mu`` sweep of a plate G-like plate (undamped: the ``n x n`` problem).
eekrs: the kernel's whole grid call (``PlateKernel.sweep_grid``: matrices built in Rust,
batched QR, root report). NumPy: the matrices of every point from ``PlateKernel.matrices``
(not timed), stacked ``A = L^-1 K L^-T`` built with NumPy (not timed), then timed only
``numpy.linalg.eigvals`` on the stack plus the root selection and sort, as
bench/bench_sweep.py times its NumPy peer. ``--damped``: the physical presets' loss factors,
so both solve the ``2n`` first-order matrix ``[[0, I], [-Kt, -Ct]]``. Medians of
``--repeat``, the peers alternated; the ratio printed is NumPy time / eekrs time (the issue
asks >= 3 at the default basis). The default basis is ``eekrs.Plate``'s, n_diam = 5,
n_radial = 4 (44 DOF; docs/plate.md, "Default basis": a smaller (3, 4) basis moves plate G's
mu_crit by 17 %).

Run:
    python bench/bench_plate.py [--n 4000] [--repeat 5] [--n-diam 5] [--n-radial 4] [--damped]
"""

from __future__ import annotations

import os

os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")

import argparse
import statistics
import time

import numpy as np

import eekrs
from eekrs import _eekrs

TWO_PI = 2 * np.pi
#: the model's default basis (nodal diameters, radial functions), read from eekrs.Plate
DEFAULT_BASIS = (
    eekrs.Plate.__dataclass_fields__["n_diam"].default,
    eekrs.Plate.__dataclass_fields__["n_radial"].default,
)


def base_vector() -> np.ndarray:
    names = _eekrs.PLATE_PARAM_NAMES
    v = dict.fromkeys(names, 0.0)
    v.update(mu=0.3, k_c=30e6, gamma=0.9, r_i=0.075, r_o=0.11, l=0.008, rho=7200.0)
    v.update(E=1.1e11, nu=0.26, r_c=np.nan, r_fi=np.nan, r_fo=np.nan, slip=1.0)
    return np.array([v[k] for k in names])


def stacked(kern: _eekrs.PlateKernel, base: np.ndarray, mu: np.ndarray, damped: bool) -> np.ndarray:
    """``L^-1 K L^-T`` per point, or the first-order ``[[0, I], [-Kt, -Ct]]`` when damped."""
    mats: list[list[np.ndarray]] = [[], [], []]
    for x in mu:
        v = base.copy()
        v[0] = x
        m, k, c, _ = kern.matrices(v)
        for lst, a in zip(mats, (m, k, c), strict=True):
            lst.append(a)
    m, k, c = (np.stack(x) for x in mats)
    li = np.linalg.inv(np.linalg.cholesky(m))
    lt = np.swapaxes(li, -1, -2)
    kt = li @ k @ lt
    if not damped:
        return kt
    n = kt.shape[-1]
    a = np.zeros((len(mu), 2 * n, 2 * n))
    a[:, :n, n:] = np.eye(n)
    a[:, n:, :n] = -kt
    a[:, n:, n:] = -(li @ c @ lt)
    return a


def numpy_roots(a: np.ndarray, damped: bool) -> tuple[np.ndarray, np.ndarray]:
    """Roots of the stack as the kernel reports them: undamped ``lambda = sqrt(-nu)`` in the
    upper half-plane; first order the ``n`` roots with ``Im >= 0`` (the pairs' upper
    halves); sorted by frequency, ties by ``sigma``."""
    if damped:
        lam = np.linalg.eigvals(a)
        n = a.shape[-1] // 2
        lam = np.take_along_axis(lam, np.argsort(-lam.imag, axis=-1), -1)[:, :n]
    else:
        nu = np.linalg.eigvals(a)
        lam = np.sqrt(-nu.astype(complex))
        lam = np.where(lam.imag < 0, -lam, lam)
    f, s = lam.imag / TWO_PI + 0.0, lam.real + 0.0
    o = np.lexsort((s, f), axis=-1)
    return np.take_along_axis(f, o, -1), np.take_along_axis(s, o, -1)


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--n", type=int, default=4000)
    ap.add_argument("--repeat", type=int, default=5)
    ap.add_argument("--n-diam", type=int, default=DEFAULT_BASIS[0])
    ap.add_argument("--n-radial", type=int, default=DEFAULT_BASIS[1])
    ap.add_argument("--cushion", default="points")
    ap.add_argument(
        "--damped",
        action="store_true",
        help="plate and cushion loss factors of the physical presets (2n first order)",
    )
    a = ap.parse_args()
    kern = _eekrs.PlateKernel(a.n_diam, a.n_radial, a.cushion)
    base = base_vector()
    if a.damped:
        names = list(_eekrs.PLATE_PARAM_NAMES)
        base[names.index("eta_p")] = 5e-3
        base[names.index("eta_c")] = 0.05
    mu = np.linspace(0.0, 0.6, a.n)
    stack = stacked(kern, base, mu, a.damped)
    t_e, t_n = [], []
    out = None
    for _ in range(a.repeat):
        t = time.perf_counter()
        out = kern.sweep_grid(base, [0], [mu], 0, a.n, True)
        t_e.append(time.perf_counter() - t)
        t = time.perf_counter()
        f, _s = numpy_roots(stack, a.damped)
        t_n.append(time.perf_counter() - t)
    te, tn = statistics.median(t_e), statistics.median(t_n)
    n = kern.n_dof
    fe = np.asarray(out["f_hz"]).reshape(a.n, n)
    err = np.max(np.abs(fe - f)) * TWO_PI / np.max(np.abs(f * TWO_PI))
    print(
        f"plate {a.n_radial} x {a.n_diam} ({n} DOF, {a.cushion}, "
        f"{'damped, 2n first order' if a.damped else 'undamped'}), {a.n} points, "
        f"eekrs threads {_eekrs.num_threads()}, OPENBLAS_NUM_THREADS="
        f"{os.environ['OPENBLAS_NUM_THREADS']}"
    )
    print("| peer | us/point | ratio |")
    print("|---|---:|---:|")
    print(f"| eekrs sweep_grid (build + solve) | {te / a.n * 1e6:.1f} | 1.0 |")
    print(f"| NumPy eigvals + selection | {tn / a.n * 1e6:.1f} | {tn / te:.1f} |")
    print(f"max |f diff| / max|lambda| = {err:.1e}")


if __name__ == "__main__":
    main()
