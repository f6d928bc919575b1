"""The design over its speed range: growth rate, unstable bands and critical speeds.

The plate spins at ``omega`` [rad/s] about ``+z`` (``rpm = omega * 60 / (2 pi)``) and slips
against the disc in a direction, ``slip = +1`` (drive: the plate faster than the disc) or
``-1`` (coast). For each direction the design file asks for, ``n_speed`` speeds evenly
across the range are evaluated at full engagement (``eekrs.sweep(summary=True)``); every
change of the stability flag between two neighbouring speeds is root-found with
``eekrs.critical(model, "omega", ...)`` (bisection on the flag if that fails) and checked
by ``eekrs.eigen`` at ``omega (1 -/+ 1e-6)``. A band narrower than the speed step can be
missed: raise ``n_speed``. The worst state, the speed and direction with the largest
``sigma_max`` on the grid, is where the rest of the check (modes, engagement, remedies,
map, tornado, animation, P(eek)) is done.
"""

from __future__ import annotations

from typing import Any

import numpy as np
import polars as pl

import eekrs
from eekrs.design.remedies import CHECK, is_unstable, side
from eekrs.design.schema import SLIP
from eekrs.plot.campbell import RPM_PER_RAD_S

__all__ = ["campbell_data", "direction_name", "speed_check", "speed_scan", "speeds"]


def direction_name(slip: float) -> str:
    return "drive" if slip > 0 else "coast"


def speeds(speed: tuple[float, float], n: int) -> np.ndarray:
    """The speeds [rad/s] of the check: one, or ``n`` evenly over the range."""
    lo, hi = speed
    return np.array([lo]) if lo == hi else np.linspace(lo, hi, n)


def _scan(model: Any, omegas: np.ndarray, slips: tuple[float, ...]) -> pl.DataFrame:
    parts = []
    for s in slips:
        df = eekrs.sweep(model.replace(slip=s), summary=True, omega=omegas)
        parts.append(
            df.select(
                pl.lit(direction_name(s)).alias("direction"),
                pl.lit(s).alias("slip"),
                "omega",
                (pl.col("omega") * RPM_PER_RAD_S).alias("rpm"),
                "sigma_max",
                "f_hz_at_max",
                "zeta",
                "unstable",
            )
        )
    return pl.concat(parts)


def _runs(flag: np.ndarray) -> list[tuple[int, int]]:
    """``[a, b)`` index ranges of the runs of True in ``flag``."""
    out = []
    j = 0
    while j < flag.size:
        if flag[j]:
            a = j
            while j < flag.size and flag[j]:
                j += 1
            out.append((a, j))
        else:
            j += 1
    return out


def _edge(model: Any, stable: float, unstable: float) -> float:
    try:
        return float(eekrs.critical(model, "omega", (stable, unstable), n_scan=8))
    except eekrs.EekrsError:
        a, b = stable, unstable
        while abs(b - a) > 1e-12 * max(abs(a), abs(b)):
            m = 0.5 * (a + b)
            a, b = (a, m) if not is_unstable(model.replace(omega=m)) else (m, b)
        return 0.5 * (a + b)


def _verified(model: Any, w: float, onset: bool) -> bool:
    by_sign = bool(model.replace(omega=w).first_order)
    below = side(model.replace(omega=w * (1 - CHECK)), by_sign)
    above = side(model.replace(omega=w * (1 + CHECK)), by_sign)
    return below != onset and above == onset


def speed_scan(
    model: Any, speed: tuple[float, float], direction: str, n: int
) -> tuple[pl.DataFrame, dict[str, Any]]:
    """The speed scan at full engagement and what it finds.

    Returns the frame (``direction, slip, omega, rpm, sigma_max, f_hz_at_max, zeta,
    unstable``, one row per direction and speed) and a dict: ``range_rpm``, ``directions``,
    ``n``, ``eek`` (unstable anywhere), ``critical_speeds`` (``direction, omega, rpm,
    onset`` (True: stable below, unstable above), ``verified``), ``bands`` (``direction,
    from_rpm, to_rpm, sigma_max_peak, f_hz_at_peak``; an end at the range's edge is the edge)
    and ``worst`` (``direction, slip, omega, rpm, sigma_max, f_hz``).
    """
    omegas = speeds(speed, n)
    slips = SLIP[direction]
    frame = _scan(model, omegas, slips)
    crit: list[dict[str, Any]] = []
    bands: list[dict[str, Any]] = []
    for s in slips:
        m = model.replace(slip=s)
        d = frame.filter(pl.col("slip") == s)
        flag = d["unstable"].to_numpy()
        sig, fhz = d["sigma_max"].to_numpy(), d["f_hz_at_max"].to_numpy()
        edges: list[float] = []
        for i in np.flatnonzero(flag[1:] != flag[:-1]):
            onset = not bool(flag[i])
            a, b = float(omegas[i]), float(omegas[i + 1])
            w = _edge(m, a, b) if onset else _edge(m, b, a)
            edges.append(w)
            crit.append(
                {
                    "direction": direction_name(s),
                    "omega": w,
                    "rpm": w * RPM_PER_RAD_S,
                    "onset": onset,
                    "verified": _verified(m, w, onset),
                }
            )
        # runs of unstable samples, their ends at the root-found edges (or the range's ends)
        nxt = iter(edges)
        for a, b in _runs(flag):
            lo_w = float(omegas[0]) if a == 0 else next(nxt)
            hi_w = float(omegas[-1]) if b == flag.size else next(nxt)
            pk = a + int(np.argmax(sig[a:b]))
            bands.append(
                {
                    "direction": direction_name(s),
                    "from_rpm": lo_w * RPM_PER_RAD_S,
                    "to_rpm": hi_w * RPM_PER_RAD_S,
                    "sigma_max_peak": float(sig[pk]),
                    "f_hz_at_peak": float(fhz[pk]),
                }
            )
    k = int(np.argmax(frame["sigma_max"].to_numpy()))
    top = frame.row(k, named=True)
    info: dict[str, Any] = {
        "range_rpm": [speed[0] * RPM_PER_RAD_S, speed[1] * RPM_PER_RAD_S],
        "directions": [direction_name(s) for s in slips],
        "n": int(omegas.size),
        "eek": bool(frame["unstable"].any()),
        "critical_speeds": crit,
        "bands": bands,
        "worst": {
            "direction": top["direction"],
            "slip": top["slip"],
            "omega": top["omega"],
            "rpm": top["rpm"],
            "sigma_max": top["sigma_max"],
            "f_hz": top["f_hz_at_max"],
        },
    }
    return frame, info


def campbell_data(model: Any, speed: tuple[float, float], direction: str, n: int) -> pl.DataFrame:
    """The tracked roots over the range per direction (long: ``direction, omega, point,
    mode, f_hz, sigma, zeta``), for :func:`eekrs.plot.campbell`; empty for one speed."""
    omegas = speeds(speed, n)
    if omegas.size < 2:
        return pl.DataFrame()
    parts = []
    for s in SLIP[direction]:
        df = eekrs.sweep(model.replace(slip=s), track=True, omega=omegas)
        parts.append(
            df.select(pl.lit(direction_name(s)).alias("direction"), pl.exclude("converged"))
        )
    return pl.concat(parts)


def speed_check(model: Any, speed: tuple[float, float], direction: str, n: int) -> tuple[bool, str]:
    """Whether ``model`` is stable at every speed of the range in every direction, and
    where it still eeks on the grid (``"drive 83-3000 rpm; coast ..."``, empty if nowhere)."""
    frame = _scan(model, speeds(speed, n), SLIP[direction])
    if not frame["unstable"].any():
        return True, ""
    parts = []
    for d in frame["direction"].unique(maintain_order=True).to_list():
        sub = frame.filter(pl.col("direction") == d)
        flag, rpm = sub["unstable"].to_numpy(), sub["rpm"].to_numpy()
        runs = [
            f"{rpm[a]:.0f}-{rpm[b - 1]:.0f} rpm" if b - 1 > a else f"{rpm[a]:.0f} rpm"
            for a, b in _runs(flag)
        ]
        if runs:
            parts.append(f"{d} " + ", ".join(runs))
    return False, "; ".join(parts)
