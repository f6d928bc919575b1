"""End-to-end sweep benchmark: eekrs against the NumPy peer users write today.

The peer builds the same ``M^-1 K`` for every point with vectorised NumPy, solves the
stacked array with ``numpy.linalg.eigvals`` and assembles the same long-format Polars
frame. Both run in this process on the same 1000 x 1000 (mu x k_f) grid around plate G;
the figure is points per second including frame creation, median of ``--repeat`` runs.

Run:  python bench/bench_sweep.py [--n 1000] [--repeat 3] [--memory]
"""

from __future__ import annotations

import argparse
import os
import subprocess
import sys
import time

import numpy as np
import polars as pl

import eekrs


def numpy_peer(base: eekrs.Clutch, mu: np.ndarray, k_f: np.ndarray) -> pl.DataFrame:
    d = base.derived()
    r, i_x, i_y, m_f = d["r"], d["I_x"], d["I_y"], d["m_f"]
    mu_g, kf_g = (a.ravel() for a in np.meshgrid(mu, k_f, indexing="ij"))
    n = mu_g.size
    q = base.k_c / 4
    kxf = kxr = q
    kyf, kyr = base.gamma * q, q / base.gamma
    ml = mu_g * base.l
    k = np.zeros((n, 6, 6))
    k[:, 0, 0] = r * r * (kyf + kyr)
    k[:, 1, 1] = r * r * (kxf + kxr)
    k[:, 0, 4] = k[:, 4, 0] = r * kyf
    k[:, 0, 5] = k[:, 5, 0] = -r * kyr
    k[:, 1, 2] = k[:, 2, 1] = -r * kxf
    k[:, 1, 3] = k[:, 3, 1] = r * kxr
    for i, kk in zip((2, 3, 4, 5), (kxf, kxr, kyf, kyr), strict=True):
        k[:, i, i] = kk + 2 * kf_g
    for i, j in ((2, 4), (2, 5), (3, 4), (3, 5)):
        k[:, i, j] = k[:, j, i] = -kf_g
    k[:, 0, 1] = ml * r * (kxf + kxr)
    k[:, 0, 2] = -ml * kxf
    k[:, 0, 3] = ml * kxr
    k[:, 1, 0] = -ml * r * (kyf + kyr)
    k[:, 1, 4] = -ml * kyf
    k[:, 1, 5] = ml * kyr
    k /= np.array([i_x, i_y, m_f, m_f, m_f, m_f])[None, :, None]
    nu = np.linalg.eigvals(k)
    lam = np.sqrt(-nu.astype(complex))
    lam = np.where(lam.imag < 0, -lam, lam)
    f, s = lam.imag / (2 * np.pi), lam.real
    o = np.lexsort((s, f), axis=-1)
    f = np.take_along_axis(f, o, -1).ravel()
    s = np.take_along_axis(s, o, -1).ravel()
    return pl.DataFrame(
        {
            "mu": np.repeat(mu_g, 6),
            "k_f": np.repeat(kf_g, 6),
            "point": np.repeat(np.arange(n, dtype=np.int64), 6),
            "mode": np.tile(np.arange(6, dtype=np.int8), n),
            "f_hz": f,
            "sigma": s,
        }
    )


def timed(fn, repeat: int) -> tuple[float, object]:
    times, out = [], None
    for _ in range(repeat):
        t0 = time.perf_counter()
        out = fn()
        times.append(time.perf_counter() - t0)
    return float(np.median(times)), out


HWM = (
    "def hwm():\n"
    "    for line in open('/proc/self/status'):\n"
    "        if line.startswith('VmHWM:'):\n"
    "            return int(line.split()[1]) * 1024\n"
)


def peak_rss_of_sweep(n: int) -> None:
    """Peak resident memory (VmHWM, reset at exec) of a fresh process running the sweep."""
    code = (
        HWM + "import numpy as np, eekrs\n"
        f"df = eekrs.sweep(eekrs.plate_g(), mu=np.linspace(0, 0.6, {n}),"
        f" k_f=np.geomspace(1e7, 1e8, {n}))\n"
        "print(df.estimated_size(), hwm())"
    )
    base = subprocess.run(
        [sys.executable, "-c", HWM + "import numpy, eekrs, polars\nprint(hwm())"],
        capture_output=True,
        text=True,
        check=True,
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    frame, peak = (int(x) for x in out.stdout.split())
    idle = int(base.stdout)
    print(
        f"memory: frame {frame / 2**20:.0f} MiB, peak RSS {peak / 2**20:.0f} MiB "
        f"(import alone {idle / 2**20:.0f} MiB); peak - import = "
        f"{(peak - idle) / frame:.2f} x frame (target: <= 2 x frame + 300 MB)"
    )


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--n", type=int, default=1000, help="points per axis (n x n grid)")
    ap.add_argument("--repeat", type=int, default=3)
    ap.add_argument("--memory", action="store_true", help="also measure peak RSS")
    a = ap.parse_args()
    g = eekrs.plate_g()
    mu, k_f = np.linspace(0.0, 0.6, a.n), np.geomspace(1e7, 1e8, a.n)
    npts = a.n * a.n
    print(
        f"grid {a.n} x {a.n} = {npts:,} points, threads = {eekrs._eekrs.num_threads()}, "
        f"RAYON_NUM_THREADS={os.environ.get('RAYON_NUM_THREADS', 'unset')}"
    )
    t_e, df_e = timed(lambda: eekrs.sweep(g, mu=mu, k_f=k_f), a.repeat)
    t_n, df_n = timed(lambda: numpy_peer(g, mu, k_f), max(1, a.repeat - 1))
    ff = df_e["f_hz"].to_numpy()
    lam = np.hypot(2 * np.pi * ff, df_e["sigma"].to_numpy())
    err_f = np.max(np.abs(ff - df_n["f_hz"].to_numpy()) * 2 * np.pi / lam)
    err_s = np.max(np.abs(df_e["sigma"].to_numpy() - df_n["sigma"].to_numpy()) / lam)
    print(f"eekrs.sweep       {npts / t_e:12,.0f} points/s  ({t_e * 1e6 / npts:.3f} us/point)")
    print(f"numpy batched     {npts / t_n:12,.0f} points/s  ({t_n * 1e6 / npts:.3f} us/point)")
    print(f"ratio eekrs/numpy {t_n / t_e:.2f} x")
    print(f"max |diff| / |lambda|: f {err_f:.1e}, sigma {err_s:.1e} (includes coalescence points)")
    if a.memory:
        peak_rss_of_sweep(a.n)


if __name__ == "__main__":
    main()
