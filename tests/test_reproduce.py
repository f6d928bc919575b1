"""``eekrs reproduce`` and the CLI: files written, figures real, claims regression-tested."""

from __future__ import annotations

import csv
import subprocess
import sys
from pathlib import Path

import numpy as np
import polars as pl
import pytest
from PIL import Image

import eekrs
from eekrs.paper.reproduce import FIGURES, claims, default_cushion

# Each claim's computed number, as regression values with tolerances (docs/calibration.md).
EXPECTED = {
    "mu_crit_G": (0.33006, 2e-4),
    "mu_crit_V": (0.44991, 2e-4),
    "kf_crit": (35.31e6, 0.05e6),
    "f_c": (449.53, 0.05),
    "onset_G": (26.81e6, 0.02e6),
}


@pytest.fixture(scope="module")
def quick_run(tmp_path_factory):
    out = tmp_path_factory.mktemp("rep")
    proc = subprocess.run(
        [sys.executable, "-m", "eekrs.cli", "reproduce", "--out", str(out), "--quick"],
        capture_output=True,
        text=True,
        timeout=300,
    )
    assert proc.returncode == 0, proc.stderr
    return out, proc


def _is_real_image(path: Path) -> None:
    with Image.open(path) as im:
        assert im.width >= 400 and im.height >= 300
        a = np.asarray(im.convert("L"), dtype=float)
    assert a.std() > 10, f"{path.name} looks blank"
    # a plot has many distinct grey levels, a blank or single-colour image few
    assert np.unique(a.astype(np.uint8)).size > 50


def test_files_written(quick_run):
    out, proc = quick_run
    for name in FIGURES:
        _is_real_image(out / name)
        df = pl.read_parquet(out / name.replace(".png", ".parquet"))
        assert df.height > 0
    with open(out / "claims.csv", newline="") as fh:
        rows = list(csv.DictReader(fh))
    assert [r["claim"] for r in rows] == [f"C{i}" for i in range(1, 11)]
    assert set(rows[0]) == {
        "claim",
        "statement",
        "eekrs_value",
        "holds",
        "spinning_value",
        "spinning_holds",
        "physical_value",
        "physical_holds",
    }
    for name in ("fig15_plate_modes.png", "fig06p_mu.png", "fig07p_E.png", "fig14p_mu_rpm.png"):
        _is_real_image(out / name)
        assert pl.read_parquet(out / name.replace(".png", ".parquet")).height > 0
    physical = {r["claim"]: r for r in rows}
    assert physical["C1"]["physical_value"]
    # the third column states every claim, C10 (speed) included
    assert all(r["physical_holds"] in ("true", "false") for r in rows)
    assert "threshold" in physical["C10"]["physical_value"]
    assert all(r["holds"] in ("true", "false") for r in rows)
    # the second column re-states C2-C8 only
    stated = [r["claim"] for r in rows if r["spinning_holds"] in ("true", "false")]
    assert stated == [f"C{i}" for i in range(2, 9)]
    assert (out / "claims.md").read_text().count("| C") == 10
    assert "claims hold" in proc.stdout
    assert not list(out.glob(".*.tmp"))


def test_rerun_overwrites_cleanly(quick_run):
    out, _ = quick_run
    before = sorted(p.name for p in out.iterdir())
    proc = subprocess.run(
        [
            sys.executable,
            "-m",
            "eekrs.cli",
            "reproduce",
            "--out",
            str(out),
            "--quick",
            "--no-progress",
        ],
        capture_output=True,
        text=True,
        timeout=300,
    )
    assert proc.returncode == 0, proc.stderr
    assert sorted(p.name for p in out.iterdir()) == before


def test_claim_numbers_regression():
    g, v = eekrs.plate_g(), eekrs.plate_v()
    got = {
        "mu_crit_G": eekrs.critical(g, "mu", (0, 1)),
        "mu_crit_V": eekrs.critical(v, "mu", (0, 1)),
        "kf_crit": eekrs.critical(g, "k_f", (1e9, 1e6), log=True, n_scan=200),
    }
    from eekrs.paper.reproduce import engagement_onset

    got["onset_G"] = engagement_onset(g, default_cushion(g))
    got["f_c"] = float(eekrs.eigen(g.replace(mu=got["mu_crit_G"] * (1 + 1e-6)))["f_hz"][0])
    for k, (want, tol) in EXPECTED.items():
        assert abs(got[k] - want) <= tol, (k, got[k], want)


def test_claims_c1_to_c8_verdicts():
    g, v = eekrs.plate_g(), eekrs.plate_v()
    rows = claims(g, v, default_cushion(g), {})
    verdict = {r.claim: r.holds for r in rows}
    # C1 fails in this model (bending mode at 2.15 kHz, not 900 Hz: docs/calibration.md)
    assert verdict == {
        "C1": False,
        "C2": True,
        "C3": True,
        "C4": True,
        "C5": True,
        "C6": True,
        "C7": True,
        "C8": True,
    }


def test_cli_help_and_errors():
    h = subprocess.run(
        [sys.executable, "-m", "eekrs.cli", "--help"], capture_output=True, text=True
    )
    assert h.returncode == 0 and "reproduce" in h.stdout
    bad = subprocess.run(
        [sys.executable, "-m", "eekrs.cli", "reproduce", "--out", "/proc/forbidden/x"],
        capture_output=True,
        text=True,
    )
    assert bad.returncode != 0
    assert "Traceback" not in bad.stderr
    assert bad.stderr.strip().count("\n") == 0 and bad.stderr.startswith("eekrs: error:")


def test_c10_speed_threshold_regression():
    """C10 for the damped plates (docs/calibration.md): a low speed threshold, no window."""
    from eekrs.paper import speed

    claim, data = speed.c10(
        eekrs.plate_g(), eekrs.plate_v(), eekrs.plate_g_damped(), eekrs.plate_v_damped()
    )
    assert claim["holds"] is False and "threshold, not a window" in claim["value"]
    crit = {
        ("G", "drive"): 83.2,
        ("G", "coast"): 73.9,
        ("V", "drive"): 231.6,
        ("V", "coast"): 174.4,
    }
    for key, rpm in crit.items():
        d = data[key]
        assert d["verdict"] == "threshold", key
        assert abs(d["rpm_crit"] - rpm) < 1.0, (key, d["rpm_crit"])
    assert len(data[("G", "drive")]["intervals"]) == 2  # the stable band where whirl meets heave
    mus = data[("G", "drive")]["mu_crit"]
    for rpm, want in ((0.0, 0.3831), (1000.0, 0.2611), (2000.0, 0.3068), (3000.0, 0.2267)):
        assert abs(mus[rpm] - want) < 2e-4, (rpm, mus[rpm])
    assert abs(data[("G", "coast")]["mu_crit"][2000.0] - 0.1670) < 2e-4
    assert data["undamped_G"]["200rpm"] < 1e-5 < 0.33 < data["undamped_G"]["rest"]


def test_speed_scan_verdicts():
    from eekrs.paper.speed import speed_scan

    stable = speed_scan(eekrs.plate_g_damped().replace(mu=0.05), top_rpm=4000, n=41)
    assert stable["verdict"] == "neither" and stable["intervals"] == []
    # coast at 0.35 from 74 rpm to the top of the scan
    thr = speed_scan(eekrs.plate_g_damped(slip=-1.0), top_rpm=4000, n=81)
    assert thr["verdict"] == "threshold" and thr["intervals"][-1][1] == float("inf")
    # a window: drive G up to 1700 rpm ends in the stable band
    win = speed_scan(eekrs.plate_g_damped(), top_rpm=1700, n=69)
    assert win["verdict"] == "window" and 1400 < win["intervals"][0][1] < 1600
