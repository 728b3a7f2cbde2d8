"""The stationarity of an analysed record (:func:`allanrs.stationarity`): result.json's
``stationarity`` block, one problem (one ``WARNING:`` line) per non-stationary axis, and the
optional ``stationarity.png``."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np

from .. import plot
from ..diagnose.effects import axis_findings
from ..exceptions import AllanError
from ..stationary import Stationarity, stationarity
from .quality import Problem


def compute(samples: Any, fs: float, axes: tuple[str, ...], units: tuple[str, ...]) -> tuple[Any, str | None]:
    """``(Stationarity, None)``, or ``(None, why)`` when the record cannot be tested (too short)."""
    try:
        return stationarity(np.asarray(samples), fs, axes=axes, units=units), None
    except AllanError as exc:
        return None, str(exc)


def block(st: Stationarity | None, missing: str | None) -> dict[str, Any]:
    """result.json's ``stationarity``: per axis verdict, p-values, steps, findings with their
    meaning and fix; or ``{"missing": why}``."""
    if st is None:
        return {"missing": missing or "not computed"}
    d = st.to_dict()
    for a in st.axes:
        d["axes"][a.axis]["findings"] = [f.to_dict() for f in axis_findings(a)]
    return d


def problems(st: Stationarity | None) -> list[Problem]:
    """One ``non_stationary`` problem per axis that is not stationary: what, where, how large,
    and what was done (the whole record analysed as one) and the fix."""
    out = []
    for a in st.axes if st is not None else ():
        line = a.warning()
        if line is None:
            continue
        found = axis_findings(a)
        t = next((f.time_s for f in found if f.time_s is not None), None)
        fix = f"check power/mounting at t = {t:.0f} s" if t is not None else found[-1].fix
        out.append(Problem("non_stationary", (a.axis,), f"{line}; analysed as one record — {fix}"))
    return out


def save_figure(st: Stationarity, path: Path) -> None:
    """``stationarity.png``: dynamic ADEV and segment ADEV of every axis."""
    plot.stationarity(st, str(path))
