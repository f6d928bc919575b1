"""Long against summary format: where a sweep's time goes between the kernel and the frame.

The 1000 x 1000 (mu x k_f) grid around plate G of ``bench_sweep.py``, in this process,
warmed up, memory touched once (``--prefault-gb``): for each format the kernel call alone
(``ClutchKernel.sweep_grid``: matrices, eigenvalues, reported roots or their summary, and
the columns as NumPy arrays) and the Polars frame built from its columns, alternating
long / summary ``--repeat`` times; medians, and summary / long as a ratio.

The summary format summarises each chunk's roots while they are in cache and never stores
them, so it should cost about the long format's kernel minus its six-rows-per-point column
fills, plus the summary itself.

Run:
    python bench/bench_formats.py [--repeat 15]
    RAYON_NUM_THREADS=1 python bench/bench_formats.py     # one thread
"""

from __future__ import annotations

import argparse
import os
import statistics
import time

os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")

import numpy as np

import eekrs
from eekrs import _eekrs
from eekrs.engine.columns import columns_frame


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--n", type=int, default=1000)
    ap.add_argument("--repeat", type=int, default=15)
    ap.add_argument("--prefault-gb", type=float, default=2.0)
    a = ap.parse_args()
    g = eekrs.plate_g()
    mu = np.linspace(0.0, 0.6, a.n)
    k_f = np.geomspace(1e7, 1e8, a.n)
    vec = g.vector()
    slots = [g.slot("mu"), g.slot("k_f")]
    n = a.n * a.n
    if a.prefault_gb > 0:
        touched = np.ones(int(a.prefault_gb * 2**30 / 8))
        del touched
    times: dict[str, tuple[list[float], list[float]]] = {"long": ([], []), "summary": ([], [])}
    for rep in range(a.repeat + 1):
        for fmt in ("long", "summary"):
            cols = df = None  # free the previous call's columns first (they are reused)
            t0 = time.perf_counter()
            cols = g.kernel.sweep_grid(vec, slots, [mu, k_f], 0, n, fmt == "long")
            t1 = time.perf_counter()
            df = columns_frame(["mu", "k_f"], cols, fmt == "summary", g.mode_dtype)
            t2 = time.perf_counter()
            if rep > 0:  # the first round warms up
                times[fmt][0].append(t1 - t0)
                times[fmt][1].append(t2 - t1)
    del cols, df
    threads = os.environ.get("RAYON_NUM_THREADS", "unset")
    print(
        f"grid {a.n} x {a.n} = {n:,} points, eekrs threads = {_eekrs.num_threads()}, "
        f"RAYON_NUM_THREADS={threads}, median of {a.repeat}, load average "
        f"{os.getloadavg()[0]:.2f}"
    )
    print("| format | kernel [ns/point] | frame [ns/point] | points/s (kernel + frame) |")
    print("|---|---:|---:|---:|")
    med = {}
    for fmt, (tk, tf) in times.items():
        k, f = statistics.median(tk), statistics.median(tf)
        med[fmt] = k + f
        print(f"| {fmt} | {k / n * 1e9:.0f} | {f / n * 1e9:.1f} | {n / (k + f):,.0f} |")
    print(f"summary / long time: {med['summary'] / med['long']:.3f}")


if __name__ == "__main__":
    main()
