"""allanrs: fast, honest IMU noise analysis with a Rust core.

>>> import numpy as np, allanrs as ar
>>> res = ar.adev(np.random.default_rng(0).standard_normal(10_000), fs=100.0, taus="octave")
>>> res.tau[:3]
array([0.01, 0.02, 0.04])
"""

from . import diagnose, drift, examples, io, plot, timing
from ._core import __version__
from .diagnose import Candidate, Comparison, Suggestion
from .estimate import adev
from .exceptions import AllanError
from .model import NoiseModel, NoiseModelSet, Readoff, fit, readoff
from .result import AllanResult
from .simulation import simulate
from .timing import Resampled, TimingReport, resample

__all__ = [
    "AllanError",
    "AllanResult",
    "Candidate",
    "Comparison",
    "NoiseModel",
    "NoiseModelSet",
    "Readoff",
    "Resampled",
    "Suggestion",
    "TimingReport",
    "__version__",
    "adev",
    "diagnose",
    "drift",
    "examples",
    "fit",
    "io",
    "plot",
    "readoff",
    "resample",
    "simulate",
    "timing",
]
