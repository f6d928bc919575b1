"""Scaling benchmark of ``eekrs.sweep``: linearity in N, flat memory with ``out=``, threads.

Every sweep is an (N / 1000) x 1000 grid around plate G: ``mu`` = linspace(0, 0.6, N/1000),
``k_f`` = geomspace(1e7, 1e8, 1000) (sizes that are not multiples of 1000 sweep ``mu`` only).
The figure is the wall time of the whole call, frame or parquet file included.

1. **Linearity** (this process, warmed up): ``sweep(..., summary=True)`` (one row per point)
   and the long format (6 rows per point) in memory for N in ``--sizes`` (default 1e4, 1e5,
   1e6, 1e7; the long frame at 1e7 is 60 M rows, ~2.4 GB), median of ``--repeat`` runs
   (small sizes repeat until 0.5 s have been timed). The table also carries the streamed
   rows of section 2. ``ratio`` is ns/point over ns/point at ``--ref`` (1e6) on the same path
   (memory or ``out=``): 1.00 is perfectly linear, < 1 is per-call overhead amortised.
2. **Flat memory with out=** (a fresh process per run): ``sweep(base, out=path, ...)`` for N
   in ``--stream-sizes`` (default 1e6, 1e7, 1e8) in the formats of ``--stream-format``
   (default both; ``--summary`` = summary only): rows, wall, points/s, peak RSS (VmHWM of the
   process, as ``bench_sweep.py --memory``; the import alone is printed) and the file size.
   Files go to a temporary directory under ``--tmpdir`` and are deleted after each run; a run
   is skipped if the disk could not hold it (estimated from the previous size). 1e8 points
   long format is 6e8 rows: a few minutes and ~6 GB of disk (10.5 bytes per row at 1e5).
3. **Thread scaling**: the ``--thread-points`` (1e6) sweep in memory, long and summary, in
   fresh processes with ``RAYON_NUM_THREADS`` = each of ``--threads`` (1, 2), the thread
   counts interleaved run by run (``--thread-runs`` 5 processes each: a warm-up sweep, memory
   touched once, then each format four times, the first call dropped and the best of the
   other three kept); medians and the speed-up over the first count (target on this 2-core
   machine: >= 1.8x), as the ratio of the medians and as the median of the ratios of the
   runs made back to back (``paired``: less exposed to the host's slow drifts).

4. **Thread scaling in one process** (section ``paired``): this process alternates
   ``eekrs.num_threads(t)`` over ``--threads`` call by call, ``--pair-rounds`` (21) rounds
   of one in-memory sweep of ``--pair-points`` (3e5) points per count and format, after a
   warm-up call of each. A round's ratio compares sweeps a fraction of a second apart, so
   the shared host's drifts of seconds to minutes (the one-thread rate of this VM moves by
   up to 25 % between minutes) cancel; the table gives the rates, the ratio of the medians
   and the median and quartiles of the per-round ratios.

``--max`` caps every size (``--max 1e7`` skips the 1e8 streamed runs); ``--sections`` picks
sections. The machine is shared: the header prints the load average, quote medians/ratios.
Child processes get ``OPENBLAS_NUM_THREADS=1`` unless set (eekrs does not use BLAS).

Run (full: ~10-15 min, ~6 GB of temporary disk at the peak, ~3.5 GB of RAM at 1e7 long):
    python bench/bench_scale.py
    python bench/bench_scale.py --max 1e7                 # no 1e8 streamed run
    python bench/bench_scale.py --sections threads --thread-runs 7
    python bench/bench_scale.py --sections paired --pair-rounds 31
    python bench/bench_scale.py --sections stream --summary --stream-sizes 1e6,1e7,1e8
Flags: --sizes LIST --stream-sizes LIST --max N --ref N --repeat R --summary
    --stream-format {long,summary,both} --stream-repeat R --tmpdir DIR --threads LIST
    --thread-points N --thread-runs R --pair-points N --pair-rounds R
    --sections LIST   (LIST: comma-separated from linearity,stream,threads,paired; 1e6 ok)

Output: progress on stderr, then up to three Markdown tables on stdout, to paste as they
are. A small run on this 2-core machine while another build ran (load average 3; figures
too noisy to quote, in particular the thread speed-up), ``--sizes 1e4,1e5 --stream-sizes
1e4,1e5 --ref 1e5 --thread-points 1e5 --thread-runs 3``::

    ### Linearity (ratio = ns/point / ns/point at 100,000 on the same path)
    | points | path | summary points/s | ns/point | ratio | long points/s | ns/point | ratio |
    |---:|---|---:|---:|---:|---:|---:|---:|
    | 10,000 | memory | 549,180 | 1,820.9 | 1.00 | 945,429 | 1,057.7 | 1.10 |
    | 100,000 | memory | 546,855 | 1,828.6 | 1.00 | 1,042,283 | 959.4 | 1.00 |
    | 10,000 | out= parquet | 132,335 | 7,556.6 | 3.36 | 193,784 | 5,160.4 | 1.12 |
    | 100,000 | out= parquet | 444,362 | 2,250.4 | 1.00 | 217,025 | 4,607.8 | 1.00 |

    ### Streaming to parquet with out= (fresh process each; import alone 166 MiB)
    | points | format | rows | wall [s] | points/s | peak RSS [MiB] | file [MiB] |
    |---:|---|---:|---:|---:|---:|---:|
    | 10,000 | long | 60,000 | 0.05 | 193,784 | 207 | 1 |
    | 100,000 | long | 600,000 | 0.46 | 217,025 | 281 | 6 |
    | 10,000 | summary | 10,000 | 0.08 | 132,335 | 193 | 0 |
    | 100,000 | summary | 100,000 | 0.23 | 444,362 | 271 | 3 |

and the thread table of a full ``--sections threads`` run on the idle machine (its header
is one line; folded here)::

    ### Thread scaling (1,000,000 points, in memory, a fresh process per run, median of 5)
    | format | RAYON_NUM_THREADS=1 points/s | RAYON_NUM_THREADS=2 points/s \
    | speed-up 2/1 | paired 2/1 |
    |---|---:|---:|---:|---:|
    | long | 2,247,312 | 4,239,302 | 1.89x | 1.89x |
    | summary | 2,002,127 | 3,765,382 | 1.88x | 1.86x |
    (target: >= 1.8x at 2 threads)
"""

from __future__ import annotations

import argparse
import json
import os
import shutil
import statistics
import subprocess
import sys
import tempfile
import time
from collections.abc import Callable
from pathlib import Path
from typing import Any

import numpy as np
import polars as pl

import eekrs
from eekrs.errors import GridTooLargeError


def hwm() -> int:
    """Peak resident set size of this process [bytes] (VmHWM; reset at exec)."""
    with open("/proc/self/status") as fh:
        for line in fh:
            if line.startswith("VmHWM:"):
                return int(line.split()[1]) * 1024
    raise RuntimeError("no VmHWM in /proc/self/status")


def axes(n: int) -> dict[str, np.ndarray]:
    """The (n / 1000) x 1000 (mu x k_f) grid of n points (mu only if 1000 does not divide n)."""
    k = 1000 if n % 1000 == 0 else 1
    return {"mu": np.linspace(0.0, 0.6, n // k), "k_f": np.geomspace(1e7, 1e8, k)}


# Child processes import this file for hwm() and axes(); eekrs is imported before timing.
PRELUDE = f"import sys\nsys.path.insert(0, {str(Path(__file__).resolve().parent)!r})\n"

IDLE_CHILD = PRELUDE + "import numpy, polars, eekrs\nfrom bench_scale import hwm\nprint(hwm())\n"

STREAM_CHILD = PRELUDE + (
    "import json, time, eekrs\n"
    "from bench_scale import axes, hwm\n"
    "n, path, summary = int(sys.argv[1]), sys.argv[2], sys.argv[3] == '1'\n"
    "ax = axes(n)\n"
    "t0 = time.perf_counter()\n"
    "eekrs.sweep(eekrs.plate_g(), out=path, summary=summary, **ax)\n"
    "wall = time.perf_counter() - t0\n"
    "print(json.dumps({'wall': wall, 'hwm': hwm(), 'threads': eekrs._eekrs.num_threads()}))\n"
)

THREAD_CHILD = PRELUDE + (
    "import json, time, eekrs\n"
    "import numpy as np\n"
    "from bench_scale import axes\n"
    "n = int(sys.argv[1])\n"
    "g, ax = eekrs.plate_g(), axes(n)\n"
    "eekrs.sweep(g, **axes(min(n, 10000)))\n"
    # first touch of this VM's memory is ~10x its reuse and would be billed to whichever
    # thread count faults it in (serially with one thread): touch it once, untimed
    "touched = np.ones(max(n, 10000) * 1000 // 8)\n"
    "del touched\n"
    "out = {'threads': eekrs._eekrs.num_threads()}\n"
    "for k, (name, summary) in enumerate((('long', False), ('summary', True)) * 4):\n"
    "    t0 = time.perf_counter()\n"
    "    df = eekrs.sweep(g, summary=summary, **ax)\n"
    "    t = time.perf_counter() - t0\n"
    "    # the first (cold) call of each format is dropped, the best of the other three kept\n"
    "    if k >= 2:\n"
    "        out[name] = min(out.get(name, t), t)\n"
    "    del df\n"
    "print(json.dumps(out))\n"
)


def count(text: str) -> int:
    v = float(text)
    if v < 1 or v != int(v):
        raise argparse.ArgumentTypeError(f"{text!r} is not a positive whole number")
    return int(v)


def counts(text: str) -> list[int]:
    return [count(t) for t in text.split(",") if t.strip()]


def child_env(**extra: str) -> dict[str, str]:
    env = dict(os.environ)
    env.setdefault("OPENBLAS_NUM_THREADS", "1")
    env.update(extra)
    return env


def run_child(code: str, *args: str, env: dict[str, str] | None = None) -> Any:
    """Run ``code`` in a fresh interpreter; its last stdout line, parsed as JSON."""
    out = subprocess.run(
        [sys.executable, "-c", code, *args],
        capture_output=True,
        text=True,
        check=False,
        env=env or child_env(),
    )
    if out.returncode != 0:
        raise RuntimeError(f"child process failed ({out.returncode}):\n{out.stderr}")
    return json.loads(out.stdout.strip().splitlines()[-1])


def time_in_memory(n: int, summary: bool, repeat: int) -> float:
    """Median wall time [s] of ``sweep`` in memory; repeats until >= 0.5 s timed."""
    g, ax = eekrs.plate_g(), axes(n)
    times: list[float] = []
    while len(times) < repeat or (sum(times) < 0.5 and len(times) < 200):
        t0 = time.perf_counter()
        df = eekrs.sweep(g, summary=summary, **ax)
        times.append(time.perf_counter() - t0)
        del df
    return statistics.median(times)


def fmt_rate(n: int, t: float) -> str:
    return f"{n / t:,.0f} | {t * 1e9 / n:,.1f}"


def ratio_to_ref(rows: dict[int, float], ref: int) -> tuple[int, dict[int, float]]:
    """ns/point of each size over that at ``ref`` (or the smallest size if ``ref`` is absent)."""
    r = ref if ref in rows else min(rows)
    per = {n: t / n for n, t in rows.items()}
    return r, {n: p / per[r] for n, p in per.items()}


def linearity(sizes: list[int], repeat: int, prefault_gb: float) -> dict[str, dict[int, float]]:
    eekrs.sweep(eekrs.plate_g(), **axes(10000))  # warm-up: thread pool, page cache
    if prefault_gb > 0:
        # This VM backs guest memory lazily: a page's first touch costs ~10x its reuse
        # (0.46 s vs 0.05 s for 240 MB), which would bill the largest in-memory sweep for
        # memory it is the first to use. Touch it once.
        touched = np.ones(int(prefault_gb * 2**30 / 8))
        del touched
    out: dict[str, dict[int, float]] = {"summary": {}, "long": {}}
    for n in sizes:
        for name in ("summary", "long"):
            try:
                out[name][n] = time_in_memory(n, name == "summary", repeat)
            except GridTooLargeError as e:  # eekrs refuses frames over half the free RAM
                print(f"  skip {n:,} points {name} in memory: {e}", file=sys.stderr)
                continue
            print(
                f"  memory  {n:>13,} points  {name:<7}  {out[name][n]:9.3f} s  "
                f"{n / out[name][n]:12,.0f} points/s",
                file=sys.stderr,
            )
    return out


def streaming(
    sizes: list[int], formats: list[str], repeat: int, tmpdir: str
) -> tuple[list[dict], int]:
    idle = int(run_child(IDLE_CHILD))
    results: list[dict] = []
    scratch = Path(tempfile.mkdtemp(prefix="eekrs-bench-scale-", dir=tmpdir))
    try:
        for fmt in formats:
            bytes_per_row = None
            for n in sizes:
                rows = n if fmt == "summary" else 6 * n
                free = shutil.disk_usage(scratch).free
                if bytes_per_row is not None and 1.3 * bytes_per_row * rows > free:
                    print(
                        f"  skip {n:,} points {fmt}: needs ~{bytes_per_row * rows / 2**30:.1f} "
                        f"GiB, {free / 2**30:.1f} GiB free",
                        file=sys.stderr,
                    )
                    continue
                walls, peaks, size = [], [], 0
                for i in range(repeat):
                    path = scratch / f"{fmt}-{n}-{i}.parquet"
                    try:
                        r = run_child(STREAM_CHILD, str(n), str(path), str(int(fmt == "summary")))
                        size = path.stat().st_size
                        got = pl.scan_parquet(path).select(pl.len()).collect().item()
                        if got != rows:
                            raise RuntimeError(f"{path}: {got} rows, expected {rows}")
                    finally:
                        path.unlink(missing_ok=True)
                    walls.append(r["wall"])
                    peaks.append(r["hwm"])
                bytes_per_row = size / rows
                res = {
                    "n": n,
                    "format": fmt,
                    "rows": rows,
                    "wall": statistics.median(walls),
                    "hwm": max(peaks),
                    "size": size,
                }
                results.append(res)
                print(
                    f"  out=    {n:>13,} points  {fmt:<7}  {res['wall']:9.3f} s  "
                    f"{n / res['wall']:12,.0f} points/s  peak {res['hwm'] / 2**20:,.0f} MiB  "
                    f"file {size / 2**20:,.0f} MiB",
                    file=sys.stderr,
                )
    finally:
        shutil.rmtree(scratch, ignore_errors=True)
    return results, idle


def threads(n: int, counts_: list[int], runs: int) -> dict[int, dict[str, list[float]]]:
    out: dict[int, dict[str, list[float]]] = {t: {"long": [], "summary": []} for t in counts_}
    for _ in range(runs):
        for t in counts_:
            r = run_child(THREAD_CHILD, str(n), env=child_env(RAYON_NUM_THREADS=str(t)))
            if r["threads"] != t:
                raise RuntimeError(f"RAYON_NUM_THREADS={t} but eekrs runs {r['threads']}")
            for name in ("long", "summary"):
                out[t][name].append(r[name])
            print(
                f"  threads {t}: long {n / r['long']:12,.0f}  summary "
                f"{n / r['summary']:12,.0f} points/s",
                file=sys.stderr,
            )
    return out


def thread_pairs(n: int, counts_: list[int], rounds: int) -> dict[str, dict[int, list[float]]]:
    """Wall times of in-memory sweeps of ``n`` points in this process, the thread counts
    alternated call by call; per format, per count, one time per round."""
    g, ax = eekrs.plate_g(), axes(n)
    out: dict[str, dict[int, list[float]]] = {}
    try:
        for name, summary in (("long", False), ("summary", True)):
            for t in counts_:  # warm-up: each count's pool and columns of this size
                eekrs.num_threads(t)
                eekrs.sweep(g, summary=summary, **ax)
            times: dict[int, list[float]] = {t: [] for t in counts_}
            for _ in range(rounds):
                for t in counts_:
                    eekrs.num_threads(t)
                    t0 = time.perf_counter()
                    df = eekrs.sweep(g, summary=summary, **ax)
                    times[t].append(time.perf_counter() - t0)
                    del df
            out[name] = times
            t0_, t1_ = counts_[0], counts_[-1]
            print(
                f"  paired {name}: {n / statistics.median(times[t0_]):,.0f} points/s on "
                f"{t0_}, {n / statistics.median(times[t1_]):,.0f} on {t1_}",
                file=sys.stderr,
            )
    finally:
        eekrs.num_threads(0)
    return out


def scaling_table(
    title: str,
    rows: dict[str, dict[int, list[float]]],
    points: int,
    *,
    rate_head: Callable[[int], str],
    quartiles: bool = False,
) -> None:
    """A thread-scaling table: per format (``rows``: wall times per thread count, the first
    count the reference) points/s at each count (``rate_head(t)`` heads the column), then
    per further count the ratio of the medians and the median of the paired ratios (with
    ``quartiles``, their quartiles)."""
    threads = list(next(iter(rows.values())))
    t0 = threads[0]
    ups = [
        f"ratio of medians {t}/{t0} | median of ratios {t}/{t0}" + " | quartiles" * quartiles
        for t in threads[1:]
    ]
    print()
    print(f"### {title}")
    print(f"| format | {' | '.join(rate_head(t) for t in threads)} | {' | '.join(ups)} |")
    print("|---|" + "---:|" * (len(threads) + (3 if quartiles else 2) * (len(threads) - 1)))
    for name, times in rows.items():
        med = {t: statistics.median(times[t]) for t in threads}
        cells = [f"{points / med[t]:,.0f}" for t in threads]
        for t in threads[1:]:
            r = [x / y for x, y in zip(times[t0], times[t], strict=True)]
            if quartiles:
                q1, q2, q3 = np.quantile(r, [0.25, 0.5, 0.75])
                cells.append(f"{med[t0] / med[t]:.2f}x | {q2:.2f}x | {q1:.2f}-{q3:.2f}")
            else:
                cells.append(f"{med[t0] / med[t]:.2f}x | {statistics.median(r):.2f}x")
        print(f"| {name} | {' | '.join(cells)} |")
    print("(target: >= 1.8x at 2 threads)")


def main() -> None:
    ap = argparse.ArgumentParser(
        description=__doc__.splitlines()[0], formatter_class=argparse.RawDescriptionHelpFormatter
    )
    ap.add_argument("--sizes", type=counts, default=counts("1e4,1e5,1e6,1e7"))
    ap.add_argument("--stream-sizes", type=counts, default=counts("1e6,1e7,1e8"))
    ap.add_argument("--max", type=count, default=count("1e8"), help="cap on every size")
    ap.add_argument("--ref", type=count, default=count("1e6"), help="size of ratio 1.00")
    ap.add_argument("--repeat", type=int, default=3, help="in-memory runs per size")
    ap.add_argument("--stream-format", choices=("long", "summary", "both"), default="both")
    ap.add_argument("--summary", action="store_true", help="= --stream-format summary")
    ap.add_argument("--stream-repeat", type=int, default=1, help="streamed runs per size")
    ap.add_argument("--tmpdir", default=tempfile.gettempdir(), help="for the parquet files")
    ap.add_argument("--threads", type=counts, default=counts("1,2"))
    ap.add_argument("--thread-points", type=count, default=count("1e6"))
    ap.add_argument("--thread-runs", type=int, default=5)
    ap.add_argument("--pair-points", type=count, default=count("3e5"))
    ap.add_argument("--pair-rounds", type=int, default=21)
    ap.add_argument("--sections", default="linearity,stream,threads,paired")
    ap.add_argument(
        "--prefault-gb",
        type=float,
        default=8.0,
        help="touch this much memory once before the in-memory sizes (0: don't)",
    )
    a = ap.parse_args()
    sections = {s.strip() for s in a.sections.split(",") if s.strip()}
    if unknown := sections - {"linearity", "stream", "threads", "paired"}:
        ap.error(f"unknown sections: {', '.join(sorted(unknown))}")
    sizes = [n for n in a.sizes if n <= a.max]
    stream_sizes = [n for n in a.stream_sizes if n <= a.max]
    formats = (
        ["summary"]
        if a.summary
        else ["long", "summary"]
        if a.stream_format == "both"
        else [a.stream_format]
    )
    print(
        f"eekrs {eekrs.__version__}, {os.cpu_count()} cores, eekrs threads "
        f"{eekrs._eekrs.num_threads()} (RAYON_NUM_THREADS="
        f"{os.environ.get('RAYON_NUM_THREADS', 'unset')}), load average "
        f"{os.getloadavg()[0]:.2f}; grids (N/1000) x 1000 (mu x k_f) around plate G"
    )

    for what, cut in (
        ("in-memory sizes", [n for n in a.sizes if n > a.max]),
        ("streamed sizes", [n for n in a.stream_sizes if n > a.max]),
        ("thread scaling", [a.thread_points] if a.thread_points > a.max else []),
    ):
        if cut:
            print(f"--max {a.max:,}: skipping {what} " + ", ".join(f"{n:,}" for n in cut))
    mem = linearity(sizes, a.repeat, a.prefault_gb) if "linearity" in sections and sizes else None
    stream, idle = (
        streaming(stream_sizes, formats, a.stream_repeat, a.tmpdir)
        if "stream" in sections and stream_sizes
        else ([], 0)
    )
    thr = (
        threads(a.thread_points, a.threads, a.thread_runs)
        if "threads" in sections and a.thread_points <= a.max
        else None
    )
    pairs = (
        thread_pairs(a.pair_points, a.threads, a.pair_rounds)
        if "paired" in sections and a.pair_points <= a.max
        else None
    )

    if mem is not None or stream:
        paths: list[tuple[str, dict[str, dict[int, float]]]] = []
        if mem is not None:
            paths.append(("memory", mem))
        if stream:
            st: dict[str, dict[int, float]] = {"summary": {}, "long": {}}
            for r in stream:
                st[r["format"]][r["n"]] = r["wall"]
            paths.append(("out= parquet", st))
        refs = {
            (p, f): ratio_to_ref(d[f], a.ref) for p, d in paths for f in ("summary", "long") if d[f]
        }
        ref_sizes = sorted({r for r, _ in refs.values()})
        print()
        print(
            "### Linearity (ratio = ns/point / ns/point at "
            + " or ".join(f"{r:,}" for r in ref_sizes)
            + " on the same path)"
        )
        print(
            "| points | path | summary points/s | ns/point | ratio "
            "| long points/s | ns/point | ratio |"
        )
        print("|---:|---|---:|---:|---:|---:|---:|---:|")
        for p, d in paths:
            for n in sorted(set(d["summary"]) | set(d["long"])):
                cells = []
                for f in ("summary", "long"):
                    if n in d[f]:
                        cells.append(f"{fmt_rate(n, d[f][n])} | {refs[(p, f)][1][n]:.2f}")
                    else:
                        cells.append("- | - | -")
                print(f"| {n:,} | {p} | {cells[0]} | {cells[1]} |")

    if stream:
        print()
        print(
            "### Streaming to parquet with out= (fresh process each; import alone "
            f"{idle / 2**20:.0f} MiB)"
        )
        print("| points | format | rows | wall [s] | points/s | peak RSS [MiB] | file [MiB] |")
        print("|---:|---|---:|---:|---:|---:|---:|")
        for r in stream:
            print(
                f"| {r['n']:,} | {r['format']} | {r['rows']:,} | {r['wall']:.2f} | "
                f"{r['n'] / r['wall']:,.0f} | {r['hwm'] / 2**20:,.0f} | {r['size'] / 2**20:,.0f} |"
            )

    if thr is not None:
        scaling_table(
            f"Thread scaling ({a.thread_points:,} points, in memory, a fresh process per run, "
            f"median of {a.thread_runs})",
            {name: {t: thr[t][name] for t in a.threads} for name in ("long", "summary")},
            a.thread_points,
            rate_head=lambda t: f"RAYON_NUM_THREADS={t} points/s",
        )

    if pairs is not None:
        scaling_table(
            f"Thread scaling in one process ({a.pair_points:,} points, in memory, "
            f"eekrs.num_threads alternated call by call, {a.pair_rounds} rounds)",
            pairs,
            a.pair_points,
            rate_head=lambda t: f"{t} thread{'s' * (t > 1)} points/s",
            quartiles=True,
        )


if __name__ == "__main__":
    main()
