"""Helpers shared by the tests: random design points in range and root matching.

Imported as ``from helpers import ...`` (``conftest.py`` holds only fixtures and the
hypothesis profile). Units are SI.
"""

from __future__ import annotations

from typing import Any

import numpy as np
import pytest
from scipy.optimize import linear_sum_assignment

# Parameter ranges the reference tests sample from (SI units).
RANGES: dict[str, tuple[float, float]] = {
    "mu": (0.0, 1.0),
    "k_f": (1e5, 1e9),  # log-uniform
    "k_c": (1e6, 1e8),  # log-uniform
    "gamma": (0.5, 1.5),
    "r_i": (0.03, 0.09),
    "l": (0.002, 0.02),
    "rho": (2000.0, 9000.0),
}
LOG_UNIFORM = {"k_f", "k_c"}


def random_points(rng: np.random.Generator, n: int, overrides: bool = False) -> dict[str, Any]:
    """``n`` random valid points as columns; with ``overrides`` also I_x, I_y, m_f, r."""
    cols: dict[str, Any] = {}
    for name, (lo, hi) in RANGES.items():
        if name in LOG_UNIFORM:
            cols[name] = 10 ** rng.uniform(np.log10(lo), np.log10(hi), n)
        else:
            cols[name] = rng.uniform(lo, hi, n)
    cols["r_o"] = cols["r_i"] + rng.uniform(0.01, 0.06, n)
    if overrides:
        cols["I_x"] = 10 ** rng.uniform(-3, -1, n)
        cols["I_y"] = 10 ** rng.uniform(-3, -1, n)
        cols["m_f"] = 10 ** rng.uniform(-1, 0.7, n)
        cols["r"] = rng.uniform(0.03, 0.15, n)
    return cols


def matched_errors(got: np.ndarray, ref: np.ndarray) -> np.ndarray:
    """Per point and root, ``|got - ref| / |ref|`` after optimal matching of the roots.

    ``got`` and ``ref`` have shape (n, 6); matching makes the result independent of how
    near-ties (a conjugate pair's two partners) happen to be ordered.
    """
    err = np.empty(ref.shape)
    for i in range(ref.shape[0]):
        cost = np.abs(got[i][:, None] - ref[i][None, :])
        rows, cols = linear_sum_assignment(cost)
        err[i, cols] = cost[rows, cols] / np.abs(ref[i, cols])
    return err


class Worst(dict[str, float]):
    """The worst value measured per key, printed at the end of a test module (run ``-s``)."""

    def record(self, key: str, value: float) -> float:
        """Keep ``value`` if it is the worst for ``key`` so far; return it."""
        self[key] = max(self.get(key, 0.0), float(value))
        return float(value)

    def report(self, title: str) -> Any:
        """A module-scoped autouse fixture that prints the worst values after the module.

        Assign it to a module name (``_print_worst = WORST.report("...")``) for pytest to
        find it.
        """

        @pytest.fixture(scope="module", autouse=True)
        def _print_worst() -> Any:
            yield
            width = max((len(k) for k in self), default=0)
            print(f"\n{title}")
            for k, v in sorted(self.items()):
                print(f"  {k:{width}s} {v:.3e}")

        return _print_worst


def kernel_points(
    vec: np.ndarray, slots: list[int], values: list[np.ndarray], grid: bool
) -> np.ndarray:
    """The parameter vectors a NumPy ``Kernel`` stand-in sweeps, one row per point: the
    cartesian grid of ``values`` (last axis fastest) or equal-length columns, in the slots
    ``slots`` of ``vec`` (what ``sweep_grid`` / ``evaluate_points`` of the Rust handles do).
    """
    if grid:
        cols = [m.ravel() for m in np.meshgrid(*values, indexing="ij")] if values else []
    else:
        cols = list(values)
    ps = np.tile(vec, (cols[0].size if cols else 1, 1))
    for s, c in zip(slots, cols, strict=True):
        ps[:, s] = c
    return ps
