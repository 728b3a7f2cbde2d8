"""The non-stationary effects of a record as diagnosis findings: noise-level steps, bias steps
and a mismatch of the segments' ADEV, each with its physical meaning and the fix (words from
``allan_core::stationarity::meaning``).

They are events in time, reported one :class:`Finding` per effect found; the steps are also
ranked with the IEEE 952 candidates of :meth:`Comparison.suggest` through their Allan variance
(:mod:`allanrs.analysis.ranking`, docs/theory.md §15.7).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

from .. import _core

if TYPE_CHECKING:
    from ..stationary import AxisStationarity, Stationarity


@dataclass(frozen=True)
class Finding:
    """One effect on one axis: ``what`` says where and how large, ``meaning`` what it is
    physically, ``fix`` what to do."""

    effect: str  # "noise-level step", "bias step" or "segment mismatch"
    axis: str
    time_s: float | None
    what: str
    meaning: str
    fix: str

    def sentence(self) -> str:
        """``accel_x: bias step +0.0098 ± 0.001 m/s^2 at t = 4428 ± 2 s — <meaning>; <fix>``."""
        return f"{self.axis}: {self.what} — {self.meaning}; {self.fix}"

    def to_dict(self) -> dict[str, Any]:
        """Plain-Python copy."""
        return dict(vars(self))


def axis_findings(a: AxisStationarity, has_temperature: bool = False) -> list[Finding]:
    """The findings of one axis, in time order (the segment mismatch last); ``has_temperature``:
    the record has a temperature channel (the fix then does not ask for one)."""
    out = []
    events = [("noise-level step", s.time_s, s.text(a.unit)) for s in a.material_noise_steps]
    events += [("bias step", s.time_s, s.text(a.unit)) for s in a.bias_steps]
    for effect, t, what in sorted(events, key=lambda e: e[1]):
        meaning, fix = _core.effect_meaning(effect, t)
        out.append(Finding(effect, a.axis, t, what, meaning, fix))
    if not a.homogeneous:
        meaning, fix = _core.effect_meaning("segment mismatch", 0.0, has_temperature)
        out.append(Finding("segment mismatch", a.axis, None, a.mismatch_text(), meaning, fix))
    return out


def findings(st: Stationarity) -> list[Finding]:
    """The findings of every axis.

    Examples
    --------
    >>> import numpy as np, allanrs as ar
    >>> y = np.random.default_rng(3).standard_normal(200_000)
    >>> y[80_000:] += 0.2
    >>> [f.effect for f in ar.diagnose.effects.findings(ar.stationarity(y, 100.0))]
    ['bias step', 'segment mismatch']
    """
    return [f for a in st.axes for f in axis_findings(a)]
