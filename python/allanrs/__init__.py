"""allanrs: fast, honest IMU noise analysis with a Rust core.

>>> import numpy as np, allanrs as ar
>>> res = ar.adev(np.random.default_rng(0).standard_normal(10_000), fs=100.0, taus="octave")
>>> res.tau[:3]
array([0.01, 0.02, 0.04])
"""

from . import diagnose, examples, plot
from ._core import __version__
from .diagnose import Candidate, Comparison, Suggestion
from .estimate import adev
from .exceptions import AllanError
from .model import NoiseModel, NoiseModelSet, Readoff, fit, readoff
from .result import AllanResult
from .simulation import simulate

__all__ = [
    "AllanError",
    "AllanResult",
    "Candidate",
    "Comparison",
    "NoiseModel",
    "NoiseModelSet",
    "Readoff",
    "Suggestion",
    "__version__",
    "adev",
    "diagnose",
    "examples",
    "fit",
    "plot",
    "readoff",
    "simulate",
]
