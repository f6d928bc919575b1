"""Streaming results to parquet with ``out=``: equality, metadata, atomicity."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import polars as pl
import pyarrow.parquet as pq
import pytest
from polars.testing import assert_frame_equal

import eekrs

AXES = {"mu": np.linspace(0.0, 0.6, 11), "k_f": [2e7, 3.31e7, 4.8e7]}


def _only(tmp_path: Path, *names: str) -> None:
    """The directory holds exactly these files: no temporary leftovers."""
    assert sorted(p.name for p in tmp_path.iterdir()) == sorted(names)


@pytest.mark.parametrize("summary", [False, True])
@pytest.mark.parametrize("chunk_points", [None, 7, 1])
def test_out_equals_in_memory(
    plate_g: eekrs.Clutch, tmp_path: Path, summary: bool, chunk_points: int | None
) -> None:
    path = tmp_path / "x.parquet"
    lf = eekrs.sweep(plate_g, out=path, summary=summary, chunk_points=chunk_points, **AXES)
    assert isinstance(lf, pl.LazyFrame)
    mem = eekrs.sweep(plate_g, summary=summary, **AXES)
    assert isinstance(mem, pl.DataFrame)
    assert_frame_equal(lf.collect(), mem)
    assert_frame_equal(pl.read_parquet(path), mem)
    _only(tmp_path, "x.parquet")
    if chunk_points == 7:
        # 33 points in chunks of 7: five row groups were written.
        assert pq.ParquetFile(path).num_row_groups == 5


def test_metadata(plate_g: eekrs.Clutch, tmp_path: Path) -> None:
    path = tmp_path / "m.parquet"
    eekrs.sweep(plate_g, out=path, **AXES)
    meta = eekrs.read_metadata(path)
    assert meta["version"] == eekrs.__version__
    assert meta["kind"] == "sweep"
    assert meta["base"] == plate_g.to_dict()
    assert list(meta["axes"]) == ["mu", "k_f"]
    np.testing.assert_array_equal(meta["axes"]["mu"], AXES["mu"])
    np.testing.assert_array_equal(meta["axes"]["k_f"], AXES["k_f"])
    assert meta["summary"] is False
    assert eekrs.Clutch(**meta["base"]) == plate_g
    eekrs.sweep(plate_g, out=tmp_path / "s.parquet", summary=True, mu=[0.1])
    assert eekrs.read_metadata(tmp_path / "s.parquet")["summary"] is True


def test_metadata_missing_raises(tmp_path: Path) -> None:
    path = tmp_path / "plain.parquet"
    pl.DataFrame({"a": [1]}).write_parquet(path)
    with pytest.raises(ValueError, match="no eekrs metadata"):
        eekrs.read_metadata(path)


def test_rerun_overwrites(plate_g: eekrs.Clutch, tmp_path: Path) -> None:
    path = tmp_path / "x.parquet"
    eekrs.sweep(plate_g, out=path, mu=[0.1, 0.2, 0.3])
    lf = eekrs.sweep(plate_g, out=path, chunk_points=2, k_c=[1e7, 2e7])
    df = lf.collect()
    assert df.columns[0] == "k_c" and df.height == 12
    assert list(eekrs.read_metadata(path)["axes"]) == ["k_c"]
    _only(tmp_path, "x.parquet")


def test_out_creates_parent_dirs(plate_g: eekrs.Clutch, tmp_path: Path) -> None:
    path = tmp_path / "a" / "b" / "x.parquet"
    eekrs.sweep(plate_g, out=str(path), mu=[0.1])
    assert path.is_file()


def test_failed_run_leaves_previous_file(plate_g: eekrs.Clutch, tmp_path: Path) -> None:
    path = tmp_path / "x.parquet"
    eekrs.sweep(plate_g, out=path, mu=[0.1, 0.2])
    before = path.read_bytes()
    with pytest.raises(eekrs.InvalidParameterError):
        eekrs.sweep(plate_g, out=path, mu=[0.1, float("nan")])
    with pytest.raises(eekrs.InvalidParameterError):
        eekrs.sweep(plate_g, out=path, chunk_points=0, mu=[0.1])
    assert path.read_bytes() == before
    _only(tmp_path, "x.parquet")


def test_evaluate_out(plate_g: eekrs.Clutch, tmp_path: Path) -> None:
    cols = {"mu": [0.1, 0.35, 0.5, 0.2], "l": [0.005, 0.006, 0.004, 0.0058]}
    for summary in (False, True):
        path = tmp_path / f"e{summary}.parquet"
        lf = eekrs.evaluate(plate_g, out=path, summary=summary, chunk_points=3, **cols)
        assert isinstance(lf, pl.LazyFrame)
        assert_frame_equal(lf.collect(), eekrs.evaluate(plate_g, summary=summary, **cols))
        meta = eekrs.read_metadata(path)
        assert meta["kind"] == "evaluate"
        assert list(meta["axes"]) == ["mu", "l"]
        assert meta["summary"] is summary
    _only(tmp_path, "eFalse.parquet", "eTrue.parquet")
