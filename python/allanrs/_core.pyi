from typing import Any

import numpy as np
import numpy.typing as npt

__version__: str

class AllanError(ValueError): ...

def oadev(
    data: npt.NDArray[np.float64] | npt.NDArray[np.float32],
    fs: float,
    *,
    estimator: str,
    kind: str,
    convention: str,
    taus_name: str | None,
    n_taus: int,
    taus: list[float] | None,
    stop_ratio: float,
) -> dict[str, Any]: ...
