"""Shared fixtures: random generators, the presets and random design points in range."""

from __future__ import annotations

import os
import sys
from typing import Any

import numpy as np
import pytest
from scipy.optimize import linear_sum_assignment

import eekrs

sys.path.insert(0, os.path.dirname(__file__))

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


@pytest.fixture
def rng() -> np.random.Generator:
    return np.random.default_rng(20021)


@pytest.fixture
def plate_g() -> eekrs.Clutch:
    return eekrs.plate_g()


@pytest.fixture
def plate_v() -> eekrs.Clutch:
    return eekrs.plate_v()


def pytest_configure(config: pytest.Config) -> None:
    # Hypothesis touches mypy_extensions.TypedDict while printing a failing example; under
    # filterwarnings = error that DeprecationWarning would turn a test failure into an
    # INTERNALERROR.
    config.addinivalue_line(
        "filterwarnings", "ignore:mypy_extensions.TypedDict is deprecated:DeprecationWarning"
    )


@pytest.hookimpl(wrapper=True)
def pytest_runtest_makereport(item: pytest.Item, call: pytest.CallInfo[None]) -> Any:
    """A Rust panic reaching Python is a bug: say so loudly in the report."""
    report = yield
    if call.excinfo is not None and call.excinfo.typename == "PanicException":
        report.outcome = "failed"
        report.longrepr = f"pyo3 PanicException reached Python (a Rust panic): {call.excinfo}"
    return report


# CI runs the property tests on a fixed example sequence (a failure there reproduces);
# local runs draw fresh examples, so the fuzzing keeps exploring.
from hypothesis import settings as _hyp_settings  # noqa: E402

_hyp_settings.register_profile("ci", derandomize=True, print_blob=True)
if os.environ.get("CI"):
    _hyp_settings.load_profile("ci")
