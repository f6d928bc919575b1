"""eekrs: find out when a dry friction clutch eeks, and which design change removes it.

A Rust sweep engine for the 6-DOF lumped pressure-plate model of Wickramarachi, Singh and
Bailey (Inter-Noise 2002): complex eigenvalues over large parameter grids, in parallel,
returned as Polars DataFrames. Units are SI; a mode is unstable when ``sigma > 0``.
"""

from __future__ import annotations

from . import dynamics, errors, figures_dynamics, identify, plot
from ._eekrs import __version__
from ._parquet import read_metadata
from .animate import animate
from .clutch import YOUNG_RATIO_V_G, Clutch, plate_g, plate_v
from .core import DOF_NAMES, STABILITY_RTOL, eigen, matrices, modes
from .critical import critical
from .cushion import Cushion
from .dynamics import (
    DEFAULT_CLAMP_LOAD,
    edge_displacement,
    growth_rate,
    limit_cycle,
    simulate,
    travel_direction,
)
from .errors import (
    ConvergenceError,
    EekrsError,
    GridTooLargeError,
    InvalidParameterError,
    NoCrossingError,
)
from .sweep import evaluate, sweep

__all__ = [
    "DEFAULT_CLAMP_LOAD",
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
    "animate",
    "critical",
    "dynamics",
    "edge_displacement",
    "eigen",
    "errors",
    "evaluate",
    "figures_dynamics",
    "growth_rate",
    "identify",
    "limit_cycle",
    "matrices",
    "modes",
    "plate_g",
    "plate_v",
    "plot",
    "read_metadata",
    "simulate",
    "sweep",
    "travel_direction",
]
