"""Parameter sweeps: cartesian grids (:func:`sweep`) and scattered points (:func:`evaluate`)
of any model (:class:`eekrs.Model`), one path for all: the model validates the axes, the
engine checks size and chunking (:mod:`eekrs.engine.checks`), and each chunk is one call of
the model's kernel handle (:func:`eekrs.engine.columns.solve_chunk`), in memory, streamed to
parquet (``out=``) or on a Dask cluster (``client=``, :mod:`eekrs.engine.distributed`).

The Rust kernel evaluates points in parallel (rayon; :func:`eekrs.num_threads` or
``RAYON_NUM_THREADS`` sets the thread count, results do not depend on it) with the GIL
released, in batches between which Ctrl-C is honoured. Results come back as NumPy columns
that Polars wraps without copying.

Long format: one row per (point, mode): the varying parameters (Float64, in call order),
``point`` (flat index; for grids row-major, last axis fastest), ``mode`` (0-5 for the
clutch, Int8; 0 to n-1 for a LinearModel, Int16; ascending
``f_hz`` within a point unless ``track=True``), ``f_hz`` [Hz], ``sigma`` [1/s], ``zeta``
(``-sigma / |lambda|``, the damping ratio; negative: unstable) and ``converged`` (False
where the eigen iteration hit its bound; ``f_hz``/``sigma`` are NaN there).
``summary=True``: one row per point with ``sigma_max``, ``f_hz_at_max``, ``zeta`` (of the
root with ``sigma_max``),
``unstable`` (``sigma_max > STABILITY_RTOL * |lambda|``), ``pair_disc`` (the smallest signed
discriminant of a pair of eigenvalues of ``M^-1 K``, relative: > 0 while every pair is
distinct and real, < 0 once a pair has coalesced into flutter; smooth through the boundary,
so contour it rather than the square-root-shaped ``sigma_max``) and ``converged``.
"""

from __future__ import annotations

import os
from collections.abc import Callable
from pathlib import Path
from typing import Any, overload

import polars as pl

from eekrs.engine.checks import (
    Job,
    check_chunk_points,
    check_columns,
    check_grid,
    guard_size,
)
from eekrs.engine.columns import solve_chunk
from eekrs.engine.threads import simd_notice
from eekrs.errors import InvalidParameterError
from eekrs.io.parquet import atomic_writer
from eekrs.models.protocol import Model, as_model

__all__ = ["evaluate", "sweep"]


def _run(
    job: Job,
    *,
    out: str | os.PathLike[str] | None,
    chunk_points: int | None,
    client: Any,
    post: Callable[[pl.DataFrame], pl.DataFrame] | None = None,
) -> pl.DataFrame | pl.LazyFrame:
    """The one path of sweeps and evaluations: in memory, streamed to parquet, or on Dask."""
    size = check_chunk_points(chunk_points)
    simd_notice()
    if client is not None:
        from eekrs.engine.distributed import run_distributed

        return run_distributed(client, job, out=out, chunk_points=chunk_points)
    model, arrays, n = job.model, job.arrays, job.n
    names, vals = list(arrays), list(arrays.values())

    def compute(start: int, stop: int) -> pl.DataFrame:
        df = solve_chunk(model, names, vals, job.grid, start, stop - start, job.summary)
        return post(df) if post is not None else df

    if out is None:
        guard_size(n, model.n_modes, len(arrays), job.summary)
        return compute(0, n)
    with atomic_writer(out, job.meta()) as write:
        for start in range(0, n, size):
            write(compute(start, min(n, start + size)))
    return pl.scan_parquet(Path(out))


@overload
def sweep(
    base: Model,
    *,
    out: None = None,
    summary: bool = False,
    track: bool = False,
    chunk_points: int | None = None,
    client: Any = None,
    **axes: Any,
) -> pl.DataFrame: ...


@overload
def sweep(
    base: Model,
    *,
    out: str | os.PathLike[str],
    summary: bool = False,
    track: bool = False,
    chunk_points: int | None = None,
    client: Any = None,
    **axes: Any,
) -> pl.LazyFrame: ...


def sweep(
    base: Model,
    *,
    out: str | os.PathLike[str] | None = None,
    summary: bool = False,
    track: bool = False,
    chunk_points: int | None = None,
    client: Any = None,
    **axes: Any,
) -> pl.DataFrame | pl.LazyFrame:
    """Roots over the cartesian grid of the given axes, all other parameters from ``base``.

    Parameters
    ----------
    base : Clutch, LinearModel or another eekrs model
        The fixed parameters (any :class:`eekrs.Model`; every option works for every
        model).
    out : path, optional
        Stream the result to this parquet file in chunks (bounded memory) and return a
        ``polars.LazyFrame`` over it. The file appears only when complete.
    summary : bool
        One row per point (``sigma_max``, ``f_hz_at_max``, ``zeta``, ``unstable``,
        ``converged``).
    track : bool
        1-D sweeps only: ``mode`` follows one physical branch across the sweep (continuity
        of lambda and eigenvector correlation) instead of the frequency rank.
    chunk_points : int, optional
        Points per chunk with ``out=`` (default 131072).
    client : dask.distributed.Client, optional
        Run the chunks on this Dask cluster; ``out`` is then a directory that receives one
        parquet part per chunk, and re-running the call resumes it (see
        ``docs/distributed.md``).
    **axes : array_like
        ``name=values`` for each swept parameter (1-D, finite, in range).

    Notes
    -----
    The frame's columns are written in place by the kernel and wrapped without copying.
    When a frame is freed, its large columns are kept for the next sweep of the same shape
    (up to 512 MiB; see :mod:`eekrs.engine.memory`, :func:`eekrs.release_memory` and
    ``EEKRS_REUSE_MB``).

    Examples
    --------
    >>> import eekrs, numpy as np
    >>> df = eekrs.sweep(eekrs.plate_g(), mu=np.linspace(0, 0.5, 11), k_f=[30e6, 50e6])
    >>> df.shape
    (132, 8)
    >>> df.columns
    ['mu', 'k_f', 'point', 'mode', 'f_hz', 'sigma', 'zeta', 'converged']
    >>> s = eekrs.sweep(eekrs.plate_g(), summary=True, mu=[0.31, 0.35])
    >>> s["unstable"].to_list()
    [False, True]
    """
    model = as_model(base)
    arrays, n = check_grid(model, axes)
    post = None
    if track:
        from eekrs.engine.tracking import track_frame

        if len(arrays) != 1:
            raise InvalidParameterError(
                f"track=True needs exactly one axis, got {len(arrays)}: {', '.join(arrays)}"
            )
        if summary or out is not None or client is not None:
            raise InvalidParameterError("track=True returns the long in-memory frame only")

        def post(df: pl.DataFrame) -> pl.DataFrame:
            return track_frame(model, df, next(iter(arrays)))

    job = Job(model, arrays, grid=True, n=n, summary=summary)
    return _run(job, out=out, chunk_points=chunk_points, client=client, post=post)


@overload
def evaluate(
    base: Model,
    *,
    out: None = None,
    summary: bool = False,
    chunk_points: int | None = None,
    client: Any = None,
    **columns: Any,
) -> pl.DataFrame: ...


@overload
def evaluate(
    base: Model,
    *,
    out: str | os.PathLike[str],
    summary: bool = False,
    chunk_points: int | None = None,
    client: Any = None,
    **columns: Any,
) -> pl.LazyFrame: ...


def evaluate(
    base: Model,
    *,
    out: str | os.PathLike[str] | None = None,
    summary: bool = False,
    chunk_points: int | None = None,
    client: Any = None,
    **columns: Any,
) -> pl.DataFrame | pl.LazyFrame:
    """Roots at scattered points: equal-length columns, point ``i`` takes element ``i``.

    Same frame format as :func:`sweep` (no cartesian product); ``out``, ``chunk_points``
    and ``client`` (a Dask cluster, ``out`` a directory) as there.

    Examples
    --------
    >>> import eekrs
    >>> df = eekrs.evaluate(eekrs.plate_g(), summary=True, mu=[0.2, 0.4], k_f=[30e6, 60e6])
    >>> df.select("mu", "k_f", "point").rows()
    [(0.2, 30000000.0, 0), (0.4, 60000000.0, 1)]
    """
    model = as_model(base)
    arrays, n = check_columns(model, columns)
    job = Job(model, arrays, grid=False, n=n, summary=summary)
    return _run(job, out=out, chunk_points=chunk_points, client=client)
