"""Figures (matplotlib, imported lazily on first use): they draw what they are given.

* :func:`adev` — the Allan deviation of every axis of a result, with its confidence band;
* :func:`compare` — measured ADEV against noise models, with the residual panel;
* :func:`drift` — predicted and measured dead-reckoning error against time;
* :func:`stationarity` — dynamic and segment-wise ADEV of a :class:`allanrs.Stationarity`.
"""

from .adev_figure import adev
from .compare_figure import compare
from .drift_figure import drift
from .stationarity_figure import stationarity

__all__ = ["adev", "compare", "drift", "stationarity"]
