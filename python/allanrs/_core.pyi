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
def strapdown_windows(
    gyro: npt.NDArray[np.float64] | None,
    accel: npt.NDArray[np.float64],
    fs: float,
    *,
    n_window: int,
    n_calibration: int,
    stride: int,
    gravity: float,
    mode: str,
    outputs: list[int],
) -> dict[str, Any]: ...
