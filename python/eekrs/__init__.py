"""eekrs: find out when a dry friction clutch eeks, and which design change removes it.

A Rust sweep engine for the 6-DOF lumped pressure-plate model of Wickramarachi, Singh and
Bailey (Inter-Noise 2002): complex eigenvalues over large parameter grids, in parallel,
returned as Polars DataFrames. Units are SI; a mode is unstable when ``sigma > 0``.
"""

from __future__ import annotations

from . import errors, identify, plot
from ._eekrs import __version__
from ._parquet import read_metadata
from .clutch import YOUNG_RATIO_V_G, Clutch, plate_g, plate_v
from .core import DOF_NAMES, STABILITY_RTOL, eigen, matrices, modes
from .critical import critical
from .cushion import Cushion
from .errors import (
    ConvergenceError,
    EekrsError,
    GridTooLargeError,
    InvalidParameterError,
    NoCrossingError,
)
from .sweep import evaluate, sweep

__all__ = [
    "DOF_NAMES",
    "STABILITY_RTOL",
    "YOUNG_RATIO_V_G",
    "Clutch",
    "ConvergenceError",
    "Cushion",
    "EekrsError",
    "GridTooLargeError",
    "InvalidParameterError",
    "NoCrossingError",
    "__version__",
    "critical",
    "eigen",
    "errors",
    "evaluate",
    "identify",
    "matrices",
    "modes",
    "plate_g",
    "plate_v",
    "plot",
    "read_metadata",
    "sweep",
]
