"""Parameter ranges and the checks every public function applies where values enter.

Units are SI throughout: stiffnesses in N/m, lengths in m, density in kg/m^3, inertia in
kg m^2, mass in kg, Rayleigh damping alpha in 1/s and beta in s, the plate's speed omega in
rad/s (rpm = omega * 60 / (2 pi)), the reference frequency f_ref in Hz. Damping ratios
(zeta, zeta_0 .. zeta_5) and the cushion loss factor eta_c are dimensionless.
"""

from __future__ import annotations

import numbers
from collections.abc import Iterable
from typing import Any

import numpy as np
import numpy.typing as npt

from eekrs.errors import InvalidParameterError

# name -> (lower bound, lower bound inclusive, unit, meaning)
RANGES: dict[str, tuple[float, bool, str, str]] = {
    "mu": (0.0, True, "", "friction coefficient"),
    "k_f": (0.0, False, "N/m", "plate bending stiffness"),
    "k_c": (0.0, False, "N/m", "total cushion stiffness"),
    "gamma": (0.0, False, "", "cushion asymmetry ratio"),
    "r_i": (0.0, True, "m", "inner radius"),
    "r_o": (0.0, False, "m", "outer radius"),
    "l": (0.0, False, "m", "half plate thickness"),
    "rho": (0.0, False, "kg/m^3", "plate density"),
    "I_x": (0.0, False, "kg m^2", "tilt inertia about x"),
    "I_y": (0.0, False, "kg m^2", "tilt inertia about y"),
    "m_f": (0.0, False, "kg", "lumped plate mass"),
    "r": (0.0, False, "m", "contact radius"),
    "alpha": (0.0, True, "1/s", "mass-proportional damping"),
    "beta": (0.0, True, "s", "stiffness-proportional damping"),
    "omega": (-np.inf, True, "rad/s", "plate speed about +z (signed)"),
    "slip": (-1.0, True, "", "sign of the plate's slip relative to the disc (+1 or -1)"),
    "J": (0.0, False, "kg m^2", "polar inertia of the plate"),
    "zeta": (0.0, True, "", "uniform modal damping ratio"),
    "eta_c": (0.0, True, "", "cushion loss factor"),
    "f_ref": (0.0, False, "Hz", "reference frequency of the cushion loss factor"),
    **{f"zeta_{k}": (0.0, True, "", f"damping ratio of mode {k}") for k in range(6)},
}

PARAM_NAMES: tuple[str, ...] = tuple(RANGES)
#: Slots whose NaN means "derived" (geometry, the wobble frequency) or "use zeta".
OVERRIDES: tuple[str, ...] = (
    "I_x",
    "I_y",
    "m_f",
    "r",
    "J",
    "f_ref",
    *(f"zeta_{k}" for k in range(6)),
)
#: The per-mode damping ratios, slots ``zeta_0 .. zeta_5`` (the field ``zeta_modes``).
ZETA_MODES: tuple[str, ...] = tuple(f"zeta_{k}" for k in range(6))
#: Exclusive upper bounds: a damping ratio is below critical.
UPPER: dict[str, float] = {"zeta": 1.0, **dict.fromkeys(ZETA_MODES, 1.0)}
#: Parameters that make the problem first-order (12x12) when nonzero.
FIRST_ORDER: tuple[str, ...] = ("alpha", "beta", "omega", "zeta", "eta_c", *ZETA_MODES)


def _bad(name: str, a: npt.NDArray[np.float64]) -> npt.NDArray[np.bool_]:
    lo, inclusive, _, _ = RANGES[name]
    bad = ~np.isfinite(a) | (a < lo) | ((a == lo) & (not inclusive))
    if name == "slip":
        bad |= (a != 1.0) & (a != -1.0)
    if name in UPPER:
        bad |= a >= UPPER[name]
    return bad


def allowed(name: str) -> str:
    lo, inclusive, unit, _ = RANGES[name]
    if name == "slip":
        return "exactly +1 (plate faster than the disc) or -1"
    if not np.isfinite(lo):
        rng = "finite"
    else:
        rng = f"finite and {'>=' if inclusive else '>'} {lo:g}"
    if name in UPPER:
        rng += f" and < {UPPER[name]:g}"
    return f"{rng} {unit}".rstrip()


def check_name(name: str, valid: Iterable[str] = PARAM_NAMES, what: str = "parameter") -> None:
    valid = tuple(valid)
    if name not in valid:
        raise InvalidParameterError(f"unknown {what} {name!r}; valid names: {', '.join(valid)}")


def _is_number(value: Any) -> bool:
    return isinstance(value, numbers.Real | np.floating | np.integer) and not isinstance(
        value, bool | np.bool_
    )


def check_number(name: str, value: Any, allowed_text: str = "finite") -> float:
    """``value`` as float if it is a real number (not a str, bool or None), else raise.

    The one number check of eekrs' arguments that are not model parameters (a bracket
    end, ``t_end``, ``fs``, ...): the message names ``name`` and the value as given.
    Range checks are the caller's.
    """
    if not _is_number(value):
        raise InvalidParameterError(
            f"{name} = {value!r} is not a number; allowed: {allowed_text}".rstrip()
        )
    return float(value)


def check_scalar(name: str, value: Any) -> float:
    """Return ``value`` as float after checking it against ``name``'s range."""
    if not _is_number(value):
        raise InvalidParameterError(f"{name} = {value!r} is not a number; allowed: {allowed(name)}")
    v = float(value)
    meaning = RANGES[name][3]
    if _bad(name, np.array([v]))[0]:
        raise InvalidParameterError(
            f"{name} = {v!r} ({meaning}) is invalid; allowed: {allowed(name)}"
        )
    return v


def check_numbers(name: str, values: Any, allowed_text: str) -> None:
    """Raise InvalidParameterError at the first element of the axis ``values`` that is not a
    real number (a str, bool or None), as :func:`check_number` does for one value."""
    raw = np.asarray(values, dtype=object) if not isinstance(values, np.ndarray) else values
    if raw.dtype == object or raw.dtype.kind not in "fiu":
        flat = raw.ravel() if raw.ndim else raw.reshape(1)
        for i, x in enumerate(flat):
            if not _is_number(x):
                raise InvalidParameterError(
                    f"axis {name}[{i}] = {x!r} is not a number; allowed: {allowed_text}"
                )


def check_array(name: str, values: Any) -> npt.NDArray[np.float64]:
    """A contiguous float64 1-D copy of ``values``, every element checked."""
    check_numbers(name, values, allowed(name))
    try:
        a = np.ascontiguousarray(values, dtype=np.float64)
    except (TypeError, ValueError):
        raise InvalidParameterError(f"axis {name} must be a 1-D array of numbers") from None
    if a.ndim == 0:
        a = a.reshape(1)
    if a.ndim != 1:
        raise InvalidParameterError(f"axis {name} must be 1-D, got shape {a.shape}")
    if a.size == 0:
        raise InvalidParameterError(f"axis {name} is empty")
    meaning = RANGES[name][3]
    bad = _bad(name, a)
    if bad.any():
        i = int(np.argmax(bad))
        raise InvalidParameterError(
            f"{name}[{i}] = {float(a[i])!r} ({meaning}) is invalid; allowed: {allowed(name)}"
        )
    return a
