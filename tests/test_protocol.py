"""A new model plugs in by implementing ``eekrs.Model`` in one place: a 2-DOF flutter model
whose "kernel" is NumPy goes through sweep, evaluate, critical, boundary, sensitivity,
monte_carlo, tracking and out= without any change to the engine or the analyses."""

from __future__ import annotations

import dataclasses
from collections.abc import Mapping
from typing import Any

import numpy as np
import polars as pl
import pytest
from helpers import kernel_points

import eekrs
from eekrs.models.protocol import Arrays, Model

F64 = np.ndarray


def _lam(vec: F64) -> tuple[np.ndarray, np.ndarray]:
    mu, k1, k2 = vec
    nu, vecs = np.linalg.eig(np.array([[k1, mu], [-mu, k2]]))
    lam = np.sqrt(-nu.astype(complex))
    lam = np.where(lam.imag < 0, -lam, lam)
    order = np.lexsort((lam.real, lam.imag))
    return lam[order], vecs[:, order].T


class NumpyKernel:
    """The Kernel protocol in NumPy: roots ``sqrt(-eig(K))``, reported with Im >= 0."""

    def roots(self, vec: F64) -> tuple[F64, F64, bool]:
        lam, _ = _lam(vec)
        return lam.imag / (2 * np.pi), lam.real, True

    def modes(self, vec: F64) -> tuple[F64, F64, F64, F64]:
        lam, shapes = _lam(vec)
        shapes = shapes / shapes[np.arange(2), np.argmax(np.abs(shapes), axis=1)][:, None]
        return lam.imag / (2 * np.pi), lam.real, shapes.real.copy(), shapes.imag.copy()

    def _run(self, vec, slots, values, start, count, long, grid):
        ps = kernel_points(vec, slots, values, grid)[start : start + count]
        lam = np.array([_lam(p)[0] for p in ps]).reshape(count, 2)
        rep = 2 if long else 1
        out: dict[str, Any] = {f"axis{k}": np.repeat(ps[:, s], rep) for k, s in enumerate(slots)}
        out["point"] = np.repeat(np.arange(start, start + count, dtype=np.int64), rep)
        if long:
            out["mode"] = np.tile(np.arange(2, dtype=np.int8), count)
            out["f_hz"] = (lam.imag / (2 * np.pi)).ravel()
            out["sigma"] = lam.real.ravel()
            out["zeta"] = (-lam.real / np.abs(lam)).ravel()
            out["converged"] = np.ones(2 * count, dtype=bool)
            return out
        k = np.argmax(lam.real, axis=1)
        top = lam[np.arange(count), k]
        out["sigma_max"] = top.real
        out["f_hz_at_max"] = top.imag / (2 * np.pi)
        out["zeta"] = -top.real / np.abs(top)
        out["unstable"] = top.real > eekrs.STABILITY_RTOL * np.abs(top)
        out["pair_disc"] = np.full(count, np.nan)
        out["converged"] = np.ones(count, dtype=bool)
        return out

    def sweep_grid(self, vec, slots, values, start, count, long):
        return self._run(vec, slots, values, start, count, long, True)

    def evaluate_points(self, vec, slots, values, start, count, long):
        return self._run(vec, slots, values, start, count, long, False)


@dataclasses.dataclass(frozen=True)
class TwoDof(Model):
    """``X'' + [[k1, mu], [-mu, k2]] X = 0``: flutter once ``mu > |k1 - k2| / 2``."""

    mu: float = 0.0
    k1: float = 4.0
    k2: float = 1.0

    names = ("mu", "k1", "k2")
    n_modes = 2
    first_order = False
    kernel = NumpyKernel()

    def __post_init__(self) -> None:
        for name in self.names:
            v = float(getattr(self, name))
            if not np.isfinite(v) or v < 0:
                raise eekrs.InvalidParameterError(f"{name} = {v!r} must be finite and >= 0")

    def value(self, name: str) -> float:
        self.check_name(name)
        return float(getattr(self, name))

    def meta(self) -> dict[str, Any]:
        return {"model": "TwoDof", **dataclasses.asdict(self)}

    def replace(self, **changes: Any) -> TwoDof:
        for name in changes:
            self.check_name(name)
        return dataclasses.replace(self, **changes)

    def check_axes(self, axes: Mapping[str, Any], *, grid: bool) -> Arrays:
        out: Arrays = {}
        for name, v in axes.items():
            self.check_name(name, what="axis")
            a = np.atleast_1d(np.asarray(v, dtype=np.float64))
            if a.ndim != 1 or a.size == 0 or not np.all(np.isfinite(a)) or np.any(a < 0):
                raise eekrs.InvalidParameterError(f"axis {name} must be finite and >= 0")
            out[name] = a
        return out

    def vector(self) -> F64:
        return np.array([self.mu, self.k1, self.k2], dtype=np.float64)

    def matrices(self) -> tuple[F64, F64, F64]:
        k = np.array([[self.k1, self.mu], [-self.mu, self.k2]])
        return np.eye(2), k, np.zeros((2, 2))


def test_every_function_takes_the_new_model(tmp_path) -> None:
    m = TwoDof()
    assert eekrs.critical(m, "mu", (0.0, 3.0)) == pytest.approx(1.5, rel=1e-9)
    assert eekrs.critical(m, "mu", (0.0, 3.0), k1=2.0) == pytest.approx(0.5, rel=1e-9)
    b = eekrs.boundary(m, "mu", (0.0, 3.0), k1=[2.0, 3.0, 5.0])
    assert np.allclose(b["mu_crit"].to_numpy(), [0.5, 1.0, 2.0], rtol=1e-9)

    df = eekrs.sweep(m, mu=np.linspace(0, 3, 7), k1=[2.0, 4.0])
    assert df.shape == (28, 8) and df["mode"].dtype == pl.Int16
    s = eekrs.evaluate(m, summary=True, mu=[1.0, 2.0])
    assert s["unstable"].to_list() == [False, True]
    lf = eekrs.sweep(m, out=tmp_path / "m.parquet", chunk_points=3, mu=np.linspace(0, 3, 7))
    assert lf.collect().height == 14
    assert eekrs.read_metadata(tmp_path / "m.parquet")["base"]["model"] == "TwoDof"

    tracked = eekrs.sweep(m, track=True, mu=np.linspace(0.0, 1.4, 15))
    assert tracked.height == 30
    p, _, _ = eekrs.monte_carlo(m, 200, seed=1, mu=lambda rng: rng.uniform(0, 3, 200))
    assert 0.3 < p < 0.7  # P(mu > 1.5)
    assert eekrs.eigen(m.replace(mu=2.0))["sigma"].max() > 0
    assert eekrs.modes(m)[1].shape == (2, 2)
    # d lambda / d mu vanishes at mu = 0 for this model; d f / d k1 does not
    sens = eekrs.sensitivity(m.replace(mu=0.5), "k1")
    assert np.all(np.isfinite(sens["df_hz"].to_numpy()))
    with pytest.raises(eekrs.InvalidParameterError, match="unknown axis 'nu'"):
        eekrs.sweep(m, nu=[1.0])
