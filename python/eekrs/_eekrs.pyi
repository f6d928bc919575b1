"""Type stub of the private native module (Rust, pyo3). Use the public ``eekrs`` API.

Parameter vectors are float64 arrays of length ``len(PARAM_NAMES)`` in that order; NaN in
the override slots (I_x, I_y, m_f, r) means "derived from the geometry".
"""

import numpy as np
import numpy.typing as npt

__version__: str
PARAM_NAMES: list[str]
STABILITY_RTOL: float
FREQ_TIE_RTOL: float
BATCH: int
MAX_SAMPLES: int
MAX_STEPS: int

F64 = npt.NDArray[np.float64]

def matrices(params: F64) -> tuple[F64, F64]: ...
def roots(params: F64) -> tuple[F64, F64]: ...
def modes(params: F64) -> tuple[F64, F64, F64, F64]: ...
def derived(params: F64) -> tuple[float, float, float, float, float]: ...
def sweep_grid(
    base: F64, slots: list[int], values: list[F64], start: int, count: int, long: bool
) -> dict[str, npt.NDArray[np.generic]]: ...
def evaluate_points(
    base: F64, slots: list[int], values: list[F64], start: int, count: int, long: bool
) -> dict[str, npt.NDArray[np.generic]]: ...
def num_threads() -> int: ...
def linear_response(params: F64, x0: F64, v0: F64, dt: float, n: int) -> F64: ...
def contact_response(
    params: F64, clamp_load: float, x0: F64, v0: F64, dt: float, n: int, substeps: int
) -> tuple[F64, npt.NDArray[np.uint8], F64, F64]: ...
