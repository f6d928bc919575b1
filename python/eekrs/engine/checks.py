"""The checks of the engine's arguments, each in one place: the model, the axes or columns,
the grid size, ``chunk_points`` and the memory a frame would need.

Used by :func:`eekrs.sweep` and :func:`eekrs.evaluate` before they choose the local or the
Dask path, so both paths see the same validated arrays and raise the same errors.
"""

from __future__ import annotations

import math
import os
from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

from eekrs.errors import GridTooLargeError, InvalidParameterError
from eekrs.models.protocol import Arrays, Model

__all__ = [
    "DEFAULT_CHUNK",
    "Job",
    "check_chunk_points",
    "check_columns",
    "check_grid",
    "guard_size",
]

# Points per chunk of a streamed (out=) or distributed sweep; also the kernel's batch.
DEFAULT_CHUNK = 1 << 17
# Bytes held per long-format row while a frame is built: f_hz, sigma, point, mode,
# converged, plus one Float64 per parameter column.
_ROW_BYTES = 8 + 8 + 8 + 1 + 1


@dataclass(frozen=True)
class Job:
    """What one sweep (``grid``: the cartesian grid of ``arrays``) or evaluation (equal-length
    columns) computes, validated by :func:`check_grid` or :func:`check_columns`: ``n``
    points of ``model``, long or ``summary`` format. The local and the Dask path take it.
    """

    model: Model
    arrays: Arrays
    grid: bool
    n: int
    summary: bool

    def meta(self) -> dict[str, Any]:
        """The description stored with the result (parquet metadata, Dask manifest); a
        sweep's axis values, an evaluation's column names only."""
        axes = {k: (v.tolist() if self.grid else None) for k, v in self.arrays.items()}
        kind = "sweep" if self.grid else "evaluate"
        return {"kind": kind, "base": self.model.meta(), "axes": axes, "summary": self.summary}


def check_grid(model: Model, axes: Mapping[str, Any]) -> tuple[Arrays, int]:
    """The validated axes of a cartesian grid and its number of points.

    Examples
    --------
    >>> import eekrs
    >>> from eekrs.engine.checks import check_grid
    >>> arrays, n = check_grid(eekrs.plate_g(), {"mu": [0.1, 0.2], "k_f": [3e7, 4e7, 5e7]})
    >>> list(arrays), n
    (['mu', 'k_f'], 6)
    """
    arrays = model.check_axes(axes, grid=True)
    n = math.prod(v.size for v in arrays.values())
    if n >= 2**62:
        raise GridTooLargeError(f"{n} grid points cannot be indexed")
    return arrays, n


def check_columns(model: Model, columns: Mapping[str, Any]) -> tuple[Arrays, int]:
    """The validated equal-length columns of scattered points and their number of points."""
    arrays = model.check_axes(columns, grid=False)
    sizes = {v.size for v in arrays.values()}
    if len(sizes) > 1:
        raise InvalidParameterError(
            "evaluate() needs equal-length columns, got "
            + ", ".join(f"{k}: {v.size}" for k, v in arrays.items())
        )
    return arrays, sizes.pop() if sizes else 1


def check_chunk_points(chunk_points: Any) -> int:
    """``chunk_points`` (None: the default) as a positive int.

    Examples
    --------
    >>> from eekrs.engine.checks import check_chunk_points
    >>> check_chunk_points(None), check_chunk_points(1000)
    (131072, 1000)
    """
    if chunk_points is None:
        return DEFAULT_CHUNK
    if isinstance(chunk_points, bool) or not isinstance(chunk_points, int) or chunk_points < 1:
        raise InvalidParameterError(f"chunk_points = {chunk_points!r} must be a positive int")
    return chunk_points


def _available_bytes() -> int:
    try:
        with open("/proc/meminfo") as fh:
            for line in fh:
                if line.startswith("MemAvailable:"):
                    return int(line.split()[1]) * 1024
    except OSError:
        pass
    try:
        return int(os.sysconf("SC_AVPHYS_PAGES") * os.sysconf("SC_PAGE_SIZE"))
    except (ValueError, OSError, AttributeError):
        return 1 << 34


def guard_size(n_points: int, n_modes: int, n_cols: int, summary: bool) -> None:
    """GridTooLargeError when the in-memory frame would not fit in half the free memory."""
    # Summary rows hold about as many bytes as long ones (sigma_max, f_hz_at_max, pair_disc,
    # point, unstable, converged); their roots are summarised chunk by chunk, never stored.
    rows = n_points if summary else n_points * n_modes
    need = rows * (_ROW_BYTES + 8 * n_cols) + (0 if summary else n_points)
    avail = _available_bytes()
    if need > avail // 2:
        raise GridTooLargeError(
            f"{n_points:,} points would need about {need / 2**30:.1f} GiB in memory "
            f"(available: {avail / 2**30:.1f} GiB); pass out='result.parquet' to stream the "
            "result to disk in chunks, or summary=True for one row per point"
        )
