"""allanrs: fast, honest IMU noise analysis with a Rust core.

>>> import numpy as np, allanrs as ar
>>> res = ar.adev(np.random.default_rng(0).standard_normal(10_000), fs=100.0, taus="octave")
>>> res.tau[:3]
array([0.01, 0.02, 0.04])
"""

from . import drift, examples, plot
from ._core import __version__
from .estimate import adev
from .exceptions import AllanError
from .result import AllanResult

__all__ = ["AllanError", "AllanResult", "__version__", "adev", "drift", "examples", "plot"]
