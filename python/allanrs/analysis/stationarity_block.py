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


def problems(
    st: Stationarity | None, *, has_temperature: bool = False, trimmed_s: float = 0.0
) -> list[Problem]:
    """One ``non_stationary`` problem per axis that is not stationary: what, where, how large,
    what was done (the whole record analysed as one) and the fix. The fix names the times of the
    steps the line shows (:meth:`AxisStationarity.largest_steps`); without a step, the segment
    mismatch's fix, without "record temperature" when the record has a temperature channel
    (``has_temperature``). The test ran on the record as read: with ``trimmed_s`` > 0 (the
    warm-up trim the fit used) the sentence says so, and its times count from the first sample
    read."""
    out = []
    for a in st.axes if st is not None else ():
        line = a.warning()
        if line is None:
            continue
        shown = [
            (kind, s)
            for kind, s in zip(("noise-level step", "bias step"), a.largest_steps(), strict=True)
            if s is not None
        ]
        if shown:
            at = " and ".join(f"{s.time_s:.0f} s ({kind})" for kind, s in shown)
            fix = f"check power/mounting at t = {at}"
        else:
            fix = axis_findings(a, has_temperature)[-1].fix
        if trimmed_s > 0:
            fix += (
                f"; tested on the whole record as read (t from its first sample), the fit on what follows "
                f"the first {trimmed_s:.1f} s the warm-up trim removed"
            )
        out.append(Problem("non_stationary", (a.axis,), f"{line}; analysed as one record — {fix}"))
    return out


def save_figure(st: Stationarity, path: Path) -> None:
    """``stationarity.png``: dynamic ADEV and segment ADEV of every axis."""
    plot.stationarity(st, str(path))
