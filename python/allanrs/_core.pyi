from collections.abc import Callable
from typing import Any

import numpy as np
import numpy.typing as npt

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
) -> dict[str, Any]: ...
def mcap_catalog(path: str) -> dict[str, Any]: ...
def mcap_read(
    path: str,
    *,
    topic: str | None,
    time: str,
    output: str = "samples",
    progress: Callable[[int, int], None] | None = None,
) -> dict[str, Any]: ...
def mcap_stream_oadev(
    path: str,
    *,
    topic: str | None,
    time: str,
    taus_name: str,
    n_taus: int,
    stop_ratio: float,
    progress: Callable[[int, int], None] | None = None,
) -> dict[str, Any]: ...
