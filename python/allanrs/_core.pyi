from typing import Any

import numpy as np
import numpy.typing as npt

__all__ = [
    "AllanError",
    "__version__",
    "candidate_changes",
    "diagnose_constants",
    "fit_curve",
    "model_avar",
    "oadev",
    "rank_curve",
    "simulate",
]

__version__: str

class AllanError(ValueError): ...

def oadev(
    data: npt.NDArray[np.float64] | npt.NDArray[np.float32],
    fs: float,
    *,
    kind: str,
    convention: str,
    taus_name: str | None,
    n_taus: int,
    taus: list[float] | None,
    stop_ratio: float,
    confidence: float | None = None,
) -> dict[str, Any]: ...
def model_avar(
    terms: list[tuple[str, float, float]], tau: npt.NDArray[np.float64]
) -> npt.NDArray[np.float64]: ...
def fit_curve(
    tau: npt.NDArray[np.float64],
    avar: npt.NDArray[np.float64],
    *,
    terms: list[str],
    n_rate_samples: int | None,
    fs: float | None,
    tau_min: float,
    tau_max: float,
    start: list[tuple[str, float, float]],
) -> dict[str, Any]: ...
def simulate(
    axes: list[tuple[list[tuple[str, float, float]], float]], fs: float, n: int, seed: int
) -> npt.NDArray[np.float64]: ...
def rank_curve(
    tau: npt.NDArray[np.float64],
    avar: npt.NDArray[np.float64],
    *,
    base: tuple[list[tuple[str, float, float]], int],
    candidates: list[tuple[list[tuple[str, float, float]], int]],
    info: tuple[int | None, float | None, float, float],
) -> dict[str, Any]: ...
def candidate_changes(base: list[str]) -> list[tuple[str, list[str]]]: ...
def diagnose_constants() -> tuple[float, float, float, float, float]: ...
