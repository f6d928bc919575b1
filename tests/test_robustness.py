"""Ctrl-C, fork and output atomicity, exercised in subprocesses like a user would."""

from __future__ import annotations

import multiprocessing as mp
import os
import signal
import subprocess
import sys
import textwrap
import time
from collections.abc import Callable

import numpy as np
import polars as pl

import eekrs

CHILD = textwrap.dedent(
    """
    import sys, time, numpy as np, eekrs
    out = sys.argv[1]
    g = eekrs.plate_g()
    print("ready", flush=True)
    try:
        eekrs.sweep(g, out=out, mu=np.linspace(0, 1, 4000), k_f=np.geomspace(1e7, 1e8, 4000))
        print("finished", flush=True)
    except KeyboardInterrupt:
        print("interrupted", repr(time.time()), flush=True)
        # the interpreter stays usable
        df = eekrs.sweep(g, mu=[0.1, 0.4])
        print("usable", df.height, flush=True)
    """
)


def test_ctrl_c_is_fast_and_leaves_previous_file(tmp_path):
    target = tmp_path / "map.parquet"
    eekrs.sweep(eekrs.plate_g(), out=target, mu=[0.1, 0.2])
    before = pl.read_parquet(target)
    proc = subprocess.Popen(
        [sys.executable, "-c", CHILD, str(target)],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
    )
    assert proc.stdout is not None
    assert proc.stdout.readline().strip() == "ready"
    time.sleep(1.5)  # well inside the ~15 s sweep
    sent = time.time()
    proc.send_signal(signal.SIGINT)
    out, err = proc.communicate(timeout=60)
    lines = out.split("\n")
    assert lines[0].startswith("interrupted"), (out, err)
    latency = float(lines[0].split()[1]) - sent
    assert latency < 0.5, latency
    assert lines[1] == "usable 12"
    # the previous complete file is untouched, and no temporary is left behind
    assert pl.read_parquet(target).equals(before)
    assert sorted(p.name for p in tmp_path.iterdir()) == ["map.parquet"]


def _child_sweep(q: mp.Queue) -> None:
    df = eekrs.sweep(
        eekrs.plate_g(), summary=True, mu=np.linspace(0, 0.5, 50), k_f=np.geomspace(1e7, 1e8, 100)
    )
    q.put(int(df["unstable"].sum()))


def _in_forked_child(target: Callable[[mp.Queue], None]) -> mp.Queue:
    """Run ``target(queue)`` in a forked child that must exit cleanly within 60 s."""
    ctx = mp.get_context("fork")
    q = ctx.Queue()
    p = ctx.Process(target=target, args=(q,))
    p.start()
    p.join(timeout=60)
    if p.is_alive():
        os.kill(p.pid, signal.SIGKILL)
        raise AssertionError("forked child deadlocked")
    assert p.exitcode == 0
    return q


def test_fork_after_sweep_does_not_deadlock():
    # rayon's pool exists in the parent once a sweep has run
    expected = int(
        eekrs.sweep(
            eekrs.plate_g(),
            summary=True,
            mu=np.linspace(0, 0.5, 50),
            k_f=np.geomspace(1e7, 1e8, 100),
        )["unstable"].sum()
    )
    assert _in_forked_child(_child_sweep).get(timeout=5) == expected


def _child_threads(q: mp.Queue) -> None:
    before = eekrs.num_threads()
    _child_sweep(q)
    q.put(before)


def test_forked_child_keeps_the_thread_count_and_builds_its_own_pool():
    default = eekrs.num_threads()
    try:
        eekrs.num_threads(1)
        eekrs.sweep(eekrs.plate_g(), mu=np.linspace(0, 0.5, 50))  # the parent's 1-thread pool
        q = _in_forked_child(_child_threads)
        assert q.get(timeout=5) > 0  # the child's sweep ran
        assert q.get(timeout=5) == 1
    finally:
        eekrs.num_threads(0)
    assert eekrs.num_threads() == default
