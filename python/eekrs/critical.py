"""Critical parameter values: where the clutch turns unstable, by root finding.

A coarse scan along the bracket finds the first unstable sample; the crossing between it and
the last stable sample is then located by Brent's method on a function that is smooth
through the boundary. Undamped, the onset is a coalescence of two eigenvalues ``nu`` of
``M^-1 K`` (an exceptional point, where ``sigma`` grows like a square root and is useless
for root finding); the signed discriminant ``Re((nu_1 - nu_2)^2) / |nu|^2`` of the merging
pair is analytic there, positive while the pair is real and negative once it is complex.
A divergence (``nu`` crossing zero) uses ``min Re(nu)``. Damped, ``sigma_max`` itself
crosses zero smoothly (Hopf) and is used directly.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

import numpy as np
from scipy.optimize import brentq

from . import _eekrs
from ._validate import PARAM_NAMES, check_name, check_scalar
from .clutch import Clutch
from .errors import ConvergenceError, InvalidParameterError, NoCrossingError
from .linear import LinearModel
from .sweep import SLOT

__all__ = ["critical"]


def _roots(vec: np.ndarray) -> np.ndarray:
    """The six roots ``sigma + i omega``; ConvergenceError if they are not finite."""
    f, s = _eekrs.roots(vec)
    with np.errstate(over="ignore", invalid="ignore"):
        lam: np.ndarray = s + 2j * np.pi * f
    if not np.all(np.isfinite(lam)):
        raise ConvergenceError("roots overflow at these parameters")
    return lam


def _nu_rel(lam: np.ndarray) -> tuple[np.ndarray, float]:
    """``nu = -lambda^2`` divided by ``m^2``, ``m = max |lambda|`` (no overflow), and ``m``."""
    m = float(np.max(np.abs(lam)))
    m = m if m > 0 else 1.0
    return -((lam / m) ** 2), m


def _unstable(lam: np.ndarray) -> bool:
    k = int(np.argmax(lam.real))
    return bool(lam.real[k] > _eekrs.STABILITY_RTOL * abs(lam[k]))


def _smooth_margin(vec_at: Callable[[float], np.ndarray], x_unstable: float, damped: bool):
    """A function of x, smooth through the boundary, > 0 on the stable side.

    Values are relative (``nu / max|lambda|^2``): a positive factor, so the sign and the
    zero crossing are those of the absolute discriminant.
    """
    if damped:
        return lambda x: -float(np.max(_roots(vec_at(x)).real))
    lam_u = _roots(vec_at(x_unstable))
    nu_u, m_u = _nu_rel(lam_u)
    k = int(np.argmax(lam_u.real))
    if abs(lam_u[k].imag) <= _eekrs.STABILITY_RTOL * abs(lam_u[k]):
        # divergence: a real nu crosses zero
        return lambda x: float(np.min(_nu_rel(_roots(vec_at(x)))[0].real))
    ref = nu_u[k].real

    def disc(x: float) -> float:
        nu, m = _nu_rel(_roots(vec_at(x)))
        i, j = np.argsort(np.abs(nu * (m / m_u) ** 2 - ref))[:2]
        return float(((nu[i] - nu[j]) ** 2).real)

    return disc


def critical(
    base: Clutch | LinearModel,
    name: str,
    bracket: tuple[float, float],
    *,
    n_scan: int = 64,
    log: bool = False,
    rtol: float = 1e-10,
    **fixed: Any,
) -> float:
    """The first value of ``name`` in ``bracket`` at which ``sigma_max`` turns positive.

    The bracket is walked from ``bracket[0]`` towards ``bracket[1]`` (either may be the
    larger), so ``critical(g, "r_o", (0.16, 0.12))`` finds the largest unstable ``r_o``
    below 0.16 coming down, i.e. the radius that stabilises the plate.

    Parameters
    ----------
    base : Clutch
        The design point; ``fixed`` overrides some of its fields first.
    name : str
        The parameter to vary.
    bracket : (float, float)
        Start and end of the walk; the start must be stable.
    n_scan : int
        Samples of the coarse scan that finds the first unstable sample.
    log : bool
        Scan geometrically (for stiffnesses spanning decades).
    rtol : float
        Relative tolerance of the root (default 1e-10).

    Raises
    ------
    NoCrossingError
        When the start is already unstable or no sample of the scan is unstable.

    Examples
    --------
    >>> import eekrs
    >>> mu_c = eekrs.critical(eekrs.plate_g(), "mu", bracket=(0.0, 1.0))
    >>> round(mu_c, 4)
    0.3301
    """
    if isinstance(base, LinearModel):
        return base.critical(name, bracket, n_scan=n_scan, log=log, rtol=rtol, **fixed)
    check_name(name)
    if name not in PARAM_NAMES:
        raise InvalidParameterError(f"unknown parameter {name!r}")
    point = base.replace(**fixed) if fixed else base
    try:
        lo, hi = (float(bracket[0]), float(bracket[1]))
    except (TypeError, ValueError, IndexError):
        raise InvalidParameterError(f"bracket must be two numbers, got {bracket!r}") from None
    check_scalar(name, lo)
    check_scalar(name, hi)
    if lo == hi:
        raise InvalidParameterError(f"bracket = {bracket!r} is empty")
    if not isinstance(n_scan, int) or n_scan < 2:
        raise InvalidParameterError(f"n_scan = {n_scan!r} must be an int >= 2")
    if log and min(lo, hi) <= 0:
        raise InvalidParameterError(f"log=True needs a positive bracket, got {bracket!r}")
    with np.errstate(over="ignore", invalid="ignore"):
        xs = np.geomspace(lo, hi, n_scan) if log else np.linspace(lo, hi, n_scan)
    if not np.all(np.isfinite(xs)):
        raise InvalidParameterError(f"bracket = {bracket!r} is too wide to sample")
    # every sample is validated by the Clutch constructor (e.g. r_i < r_o)
    point.replace(**{name: lo})
    point.replace(**{name: hi})
    vec0 = point.vector()
    slot = SLOT[name]

    def vec_at(x: float) -> np.ndarray:
        v = vec0.copy()
        v[slot] = x
        return v

    flags = np.array([_unstable(_roots(vec_at(x))) for x in xs])
    if flags[0]:
        raise NoCrossingError(f"{name} = {lo!r} (start of the bracket) is already unstable")
    if not flags.any():
        raise NoCrossingError(
            f"no instability for {name} in [{min(lo, hi)!r}, {max(lo, hi)!r}] "
            f"({n_scan} samples); widen the bracket"
        )
    j = int(np.argmax(flags))
    a, b = float(xs[j - 1]), float(xs[j])
    g = _smooth_margin(vec_at, b, point.alpha != 0 or point.beta != 0)
    ga, gb = g(a), g(b)
    if ga > 0 > gb:
        try:
            return float(brentq(g, a, b, xtol=1e-300, rtol=max(rtol, 4 * np.finfo(float).eps)))
        except RuntimeError:
            pass  # did not converge (pathological scale): bisect instead
    # The smooth margin did not change sign here (e.g. several pairs interacting): bisect
    # on the stability flag, which is exact up to the round-off threshold. Bounded: 200
    # halvings exhaust any double-precision interval.
    for _ in range(200):
        if abs(b - a) <= rtol * max(abs(a), abs(b)):
            break
        m = 0.5 * (a + b)
        if _unstable(_roots(vec_at(m))):
            b = m
        else:
            a = m
    return 0.5 * (a + b)
