"""eekrs: find out when a dry friction clutch eeks, and which design change removes it.

A Rust sweep engine for the 6-DOF lumped pressure-plate model of Wickramarachi, Singh and
Bailey (Inter-Noise 2002): complex eigenvalues over large parameter grids, in parallel,
returned as Polars DataFrames. Units are SI; a mode is unstable when ``sigma > 0``.
"""

from __future__ import annotations

from . import analysis, dynamics, errors, figures_dynamics, identify, linear, plot
from ._eekrs import __version__
from ._parquet import read_metadata
from .analysis import boundary, monte_carlo, sensitivity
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
from .linear import LinearModel
from .memory import release_memory, reuse_limit
from .parallel import num_threads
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
    "LinearModel",
    "NoCrossingError",
    "__version__",
    "analysis",
    "animate",
    "boundary",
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
    "linear",
    "matrices",
    "modes",
    "monte_carlo",
    "num_threads",
    "plate_g",
    "plate_v",
    "plot",
    "read_metadata",
    "release_memory",
    "reuse_limit",
    "sensitivity",
    "simulate",
    "sweep",
    "travel_direction",
]
