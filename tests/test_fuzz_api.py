"""Hypothesis over the rest of the public API with extreme and non-finite values: every
call either returns a finite, well-formed result or raises an ``eekrs.EekrsError`` (bad
input: ``InvalidParameterError``); nothing else, no panic, no silent NaN."""

from __future__ import annotations

from typing import Any

import numpy as np
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

import eekrs

SETTINGS = settings(max_examples=60, deadline=None, suppress_health_check=[HealthCheck.too_slow])

NASTY = st.one_of(
    st.floats(allow_nan=True, allow_infinity=True),
    st.sampled_from([0.0, -0.0, 1e-300, 1e300, -1.0, 5e-324]),
    st.integers(-5, 5),
)
FIELDS = ["mu", "k_f", "k_c", "gamma", "r_i", "r_o", "l", "rho", "I_x", "m_f", "alpha", "beta"]


def _clutch(changes: dict[str, Any]) -> eekrs.Clutch | None:
    try:
        return eekrs.plate_g().replace(**changes)
    except eekrs.InvalidParameterError as e:
        name = next(iter(changes)) if len(changes) == 1 else None
        if name is not None:
            assert name in str(e)
        return None


@SETTINGS
@given(st.dictionaries(st.sampled_from(FIELDS), NASTY, min_size=1, max_size=2))
def test_single_point_functions(changes: dict[str, Any]) -> None:
    c = _clutch(changes)
    if c is None:
        return
    try:
        m, k = eekrs.matrices(c)
        e = eekrs.eigen(c)
        _, shapes = eekrs.modes(c)
    except eekrs.EekrsError:
        return
    assert m.shape == k.shape == (6, 6)
    assert e.height == 6 and np.all(np.isfinite(e["f_hz"].to_numpy()))
    assert np.all(np.isfinite(e["sigma"].to_numpy()))
    assert np.all(np.isfinite(shapes))


@SETTINGS
@given(
    st.sampled_from(["mu", "k_f", "k_c", "gamma", "l"]),
    st.tuples(NASTY, NASTY),
)
def test_critical_brackets(name: str, bracket: tuple[Any, Any]) -> None:
    try:
        x = eekrs.critical(eekrs.plate_g(), name, bracket, n_scan=8)
    except eekrs.EekrsError:
        return
    lo, hi = sorted(float(b) for b in bracket)
    assert lo <= x <= hi


@SETTINGS
@given(
    st.sampled_from(["mu", "k_f", "gamma", "r_o", "l"]),
    st.lists(NASTY, min_size=1, max_size=5),
)
def test_evaluate_columns(name: str, values: list[Any]) -> None:
    try:
        df = eekrs.evaluate(eekrs.plate_g(), summary=True, **{name: values})
    except eekrs.InvalidParameterError as e:
        assert name in str(e)
        return
    except eekrs.EekrsError:
        return
    assert df.height == len(values)
    ok = df["converged"].to_numpy()
    assert np.all(np.isfinite(df["sigma_max"].to_numpy()[ok]))


@settings(max_examples=25, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(theta=NASTY, t_end=NASTY, fs=NASTY, nonlinear=st.booleans())
def test_simulate_arguments(theta: Any, t_end: Any, fs: Any, nonlinear: bool) -> None:
    try:
        df = eekrs.simulate(
            eekrs.plate_g(), theta_x0=theta, t_end=t_end, fs=fs, nonlinear=nonlinear
        )
    except eekrs.EekrsError:
        return
    assert df.height >= 1
    assert np.all(np.isfinite(df["theta_x"].to_numpy()))
