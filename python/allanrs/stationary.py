"""``stationarity``: is the record the same noise from start to end?

Segment-wise ADEV with confidence intervals, the dynamic (sliding-window) ADEV, a homogeneity
test per τ across the segments with a family-wise verdict, and change points of the noise level
and of the bias, with their times, sizes and uncertainties. Every number comes from
``allan_core::stationarity`` (docs/theory.md §15); this module validates, converts seconds to
samples and words the findings.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

import numpy as np
import numpy.typing as npt

from . import _core
from ._utils.arrays import samples_array
from ._utils.plain import attrs
from ._utils.records import from_core
from ._utils.units import default_axes, default_units
from ._utils.validate import axis_named, positive, sample_rate
from .exceptions import AllanError

if TYPE_CHECKING:
    from ._core import StationarityOut


@dataclass(frozen=True)
class NoiseLevelStep:
    """A step of the sample-to-sample noise (white level): ``ratio`` = after / before."""

    time_s: float
    time_sigma_s: float
    ratio: float
    ratio_sigma: float
    level_before: float  # sample-to-sample standard deviation, axis unit
    level_after: float
    p_value: float

    def text(self, unit: str = "") -> str:
        """``noise-level step +14 ± 1 % at t = 5012 ± 3 s``."""
        pct, sig = 100 * (self.ratio - 1), 100 * self.ratio_sigma
        when = f"t = {self.time_s:.0f} ± {self.time_sigma_s:.2g} s"
        return f"noise-level step {pct:+.1f} ± {sig:.1g} % at {when}"


@dataclass(frozen=True)
class BiasStep:
    """A step of the bias (mean rate): ``size`` = after − before, in the axis unit."""

    time_s: float
    time_sigma_s: float
    size: float
    size_sigma: float
    z: float
    p_value: float
    window_s: float  # window of the scan that found it

    def text(self, unit: str = "") -> str:
        """``bias step +0.0098 ± 0.0011 m/s^2 at t = 5012 ± 1 s``."""
        u = f" {unit}" if unit else ""
        return (
            f"bias step {self.size:+.3g} ± {self.size_sigma:.2g}{u} at t = {self.time_s:.0f} ± "
            f"{self.time_sigma_s:.2g} s"
        )


@dataclass(frozen=True, repr=False, eq=False)
class AxisStationarity:
    """The stationarity of one axis.

    ``segments`` holds ``bounds_s`` (K, 2), ``tau``, ``adev`` / ``adev_lo`` / ``adev_hi`` /
    ``edf`` (K, n_τ); ``p_value`` is Bartlett's homogeneity p-value per ``segments["tau"]`` and
    ``p_family`` its Bonferroni family-wise value; ``dynamic`` holds ``tau``, ``center_s``,
    ``adev`` (n_τ, n_windows), ``edf`` (per τ), ``window_s``, ``step_s``.
    """

    axis: str
    unit: str
    fs: float
    n_samples: int
    alpha: float
    segments: dict[str, npt.NDArray[Any]]
    p_value: npt.NDArray[np.float64]
    p_family: float
    dynamic: dict[str, Any]
    noise_steps: tuple[NoiseLevelStep, ...]
    bias_steps: tuple[BiasStep, ...]
    bias_window_s: float
    bias_windows_s: tuple[float, ...]
    trends_s: tuple[float, ...]
    stationary: bool
    #: Largest ADEV ratio between segments at a τ whose test rejects (1 when none does).
    segment_ratio: float = 1.0
    #: The sizes below which a finding is reported but immaterial (Rust ``MIN_NOISE_STEP``,
    #: ``MIN_SEGMENT_RATIO``): a white-level change of 3 %, segments' ADEV 20 % apart.
    min_noise_step: float = 0.03
    min_segment_ratio: float = 1.2

    @classmethod
    def from_core(cls, d: StationarityOut, axis: str, unit: str) -> AxisStationarity:
        """From the dict of ``_core.stationarity``."""
        fs = float(d["fs"])
        s, dy, b = d["segments"], d["dynamic"], d["bias"]
        start = np.asarray(dy["start"], dtype=np.float64)
        segs = {
            "bounds_s": np.asarray(s["bounds"], dtype=np.float64) / fs,
            "tau": np.asarray(s["tau"]),
            "adev": np.sqrt(np.asarray(s["avar"])),
            "adev_lo": np.asarray(s["adev_lo"]),
            "adev_hi": np.asarray(s["adev_hi"]),
            "edf": np.asarray(s["edf"]),
        }
        dyn = {
            "tau": np.asarray(dy["tau"]),
            "center_s": (start + 0.5 * dy["window"]) / fs,
            "adev": np.sqrt(np.asarray(dy["avar"])),
            "edf": np.asarray(dy["edf"]),
            "window_s": dy["window"] / fs,
            "step_s": dy["step"] / fs,
        }
        noise = tuple(from_core(NoiseLevelStep, x) for x in d["noise_steps"])
        bias = tuple(from_core(BiasStep, x, window_s=x["window"] / fs) for x in b["steps"])
        return from_core(
            cls,
            d,
            axis=axis,
            unit=unit,
            fs=fs,
            segments=segs,
            p_value=np.asarray(s["p_value"]),
            p_family=float(s["p_family"]),
            dynamic=dyn,
            noise_steps=noise,
            bias_steps=bias,
            bias_window_s=b["window"] / fs,
            bias_windows_s=tuple(w / fs for w in b["windows"]),
            trends_s=tuple(float(t) for t in b["trends"]),
        )

    @property
    def homogeneous(self) -> bool:
        """The segments' ADEV agree at every τ (family-wise test at level ``alpha``), or differ
        by less than ``min_segment_ratio`` where they do not."""
        return self.p_family >= self.alpha or self.segment_ratio < self.min_segment_ratio

    @property
    def material_noise_steps(self) -> tuple[NoiseLevelStep, ...]:
        """The noise-level steps of ``min_noise_step`` or more (those that make the axis
        non-stationary; the smaller ones are in :attr:`noise_steps` too)."""
        return tuple(s for s in self.noise_steps if abs(s.ratio - 1) >= self.min_noise_step)

    def worst_tau(self) -> tuple[float, float, int, int]:
        """``(τ, ratio, k_hi, k_lo)``: among the τ whose own test rejects (``p < alpha``; all τ
        when none does), the one where the largest segment ADEV over the least is largest (the
        ``segment_ratio`` the verdict weighs)."""
        sig = self.p_value < self.alpha
        a = self.segments["adev"]
        ratio = a.max(axis=0) / a.min(axis=0)
        i = int(np.argmax(np.where(sig, ratio, -np.inf) if sig.any() else ratio))
        return float(self.segments["tau"][i]), float(ratio[i]), int(a[:, i].argmax()), int(a[:, i].argmin())

    def mismatch_text(self) -> str:
        """``ADEV(τ = 164 s) of segment 1 is 1.8× that of segment 2 (p = 2e-09 over 16 τ)``."""
        tau, r, hi, lo = self.worst_tau()
        return (
            f"ADEV(τ = {tau:.3g} s) of segment {hi + 1} is {r:.3g}× that of segment {lo + 1} "
            f"(p = {self.p_family:.2g} over {self.p_value.size} τ)"
        )

    @property
    def verdict(self) -> str:
        """``"stationary"`` or ``"non-stationary: "`` and what was found (time, size)."""
        if self.stationary:
            return "stationary"
        parts = [s.text(self.unit) for s in self.material_noise_steps]
        parts += [s.text(self.unit) for s in self.bias_steps]
        if not self.homogeneous:
            parts.append(self.mismatch_text())
        return "non-stationary: " + "; ".join(parts)

    def largest_steps(self) -> tuple[Any, Any]:
        """The steps :meth:`warning` shows: the largest material noise-level step (by ``|ratio − 1|``)
        and the largest bias step (by ``|size|``), each None when there is none."""
        noise = max(self.material_noise_steps, key=lambda s: abs(s.ratio - 1), default=None)
        bias = max(self.bias_steps, key=lambda s: abs(s.size), default=None)
        return noise, bias

    def warning(self) -> str | None:
        """One line (None when stationary): what, where, how large — the largest of each kind."""
        if self.stationary:
            return None
        parts = []
        more = " ({} in all, largest shown)"
        noise, bias = self.largest_steps()
        if noise is not None:
            n = len(self.material_noise_steps)
            parts.append(noise.text(self.unit) + (more.format(n) if n > 1 else ""))
        if bias is not None:
            n = len(self.bias_steps)
            parts.append(bias.text(self.unit) + (more.format(n) if n > 1 else ""))
        if not self.homogeneous:
            parts.append(self.mismatch_text())
        return f"{self.axis} is not stationary: " + "; ".join(parts)

    def to_dict(self) -> dict[str, Any]:
        """JSON-serialisable summary (the segment ADEV, not the dynamic ADEV array)."""
        return {
            **attrs(
                self,
                "axis unit stationary verdict segment_ratio min_noise_step min_segment_ratio alpha p_family",
            ),
            "tau_s": self.segments["tau"].tolist(),
            "p_value": self.p_value.tolist(),
            "segments": {
                "bounds_s": self.segments["bounds_s"].tolist(),
                "adev": self.segments["adev"].tolist(),
                "adev_lo": self.segments["adev_lo"].tolist(),
                "adev_hi": self.segments["adev_hi"].tolist(),
                "edf": self.segments["edf"].tolist(),
            },
            "dynamic": {
                "window_s": self.dynamic["window_s"],
                "step_s": self.dynamic["step_s"],
                "n_windows": int(self.dynamic["center_s"].size),
                "tau_s": self.dynamic["tau"].tolist(),
            },
            "noise_steps": [vars(s) for s in self.noise_steps],
            "bias_steps": [vars(s) for s in self.bias_steps],
            "bias_windows_s": list(self.bias_windows_s),
            "trends_s": list(self.trends_s),
        }

    def __repr__(self) -> str:
        return f"AxisStationarity({self.axis}: {self.verdict})"


@dataclass(frozen=True, repr=False, eq=False)
class Stationarity:
    """The stationarity of every axis of a record (:func:`stationarity`)."""

    axes: tuple[AxisStationarity, ...]

    @property
    def stationary(self) -> bool:
        """True when every axis is stationary."""
        return all(a.stationary for a in self.axes)

    def axis(self, name: str) -> AxisStationarity:
        """The result of axis ``name``."""
        return axis_named(self.axes, name)

    def warning_lines(self) -> list[str]:
        """One sentence per non-stationary axis."""
        return [f"{a.axis} is {a.verdict}" for a in self.axes if not a.stationary]

    def to_dict(self) -> dict[str, Any]:
        """Per axis :meth:`AxisStationarity.to_dict`."""
        return {"stationary": self.stationary, "axes": {a.axis: a.to_dict() for a in self.axes}}

    def __repr__(self) -> str:
        return "\n".join(["Stationarity(", *(f"  {a.axis}: {a.verdict}" for a in self.axes), ")"])


def _samples(name: str, seconds: float | None, fs: float) -> int | None:
    if seconds is None:
        return None
    return max(1, round(positive(name, seconds, "a duration > 0 s") * fs))


def stationarity(
    data: npt.ArrayLike,
    fs: float,
    *,
    axes: Sequence[str] | None = None,
    units: Sequence[str] | None = None,
    n_segments: int = 3,
    segment_s: float | None = None,
    window_s: float | None = None,
    step_s: float | None = None,
    bias_window_s: float | None = None,
    min_segment_s: float | None = None,
    alpha: float = 0.01,
    confidence: float = 0.683,
    test_stop_ratio: float = 8.0,
    max_steps: int = 5,
) -> Stationarity:
    """Segment-wise and dynamic ADEV, homogeneity test per τ, noise-level and bias steps.

    Parameters
    ----------
    data : (N,) or (N, k) array_like
        Rate samples at a uniform rate, one column per axis.
    fs : float
        Sample rate, Hz.
    axes, units : sequence of str, optional
        Names and units of the columns (default as :func:`allanrs.adev`).
    n_segments : int
        Segments of the homogeneity test (default 3); ``segment_s`` sets their length instead.
    window_s, step_s : float, optional
        Dynamic ADEV window (default a sixth of the record) and step (default window / 8).
    bias_window_s : float, optional
        Window of the bias-step scan (default: every octave from 8 samples to a twentieth of
        the record, Bonferroni over them).
    min_segment_s : float, optional
        Shortest noise-level segment (default a fiftieth of the record).
    alpha : float
        Level of each of the three tests (segments family-wise, noise steps, bias steps).
    confidence : float
        Confidence of the segments' ADEV intervals.
    test_stop_ratio : float
        The test's τ reach ``segment length / test_stop_ratio``.
    max_steps : int
        Most bias steps reported per axis.

    Returns
    -------
    Stationarity

    Examples
    --------
    >>> import numpy as np, allanrs as ar
    >>> rng = np.random.default_rng(1)
    >>> y = rng.standard_normal(200_000)
    >>> y[120_000:] *= 1.3
    >>> st = ar.stationarity(y, 100.0, axes=["gyro_z"], units=["rad/s"])
    >>> (s,) = st.axes[0].noise_steps
    >>> abs(s.ratio - 1.3) < 3 * s.ratio_sigma, abs(s.time_s - 1200.0) < 3 * s.time_sigma_s
    (True, True)
    """
    f = sample_rate(fs)
    a, _ = samples_array(data)
    k = a.shape[1]
    names = tuple(axes) if axes is not None else default_axes(k)
    us = tuple(units) if units is not None else default_units(k)
    if len(names) != k or len(us) != k:
        raise AllanError(f"`axes` and `units` need {k} names each, got {len(names)} and {len(us)}")
    if isinstance(n_segments, bool) or not isinstance(n_segments, int | np.integer) or n_segments < 2:
        raise AllanError(f"`n_segments` must be an integer >= 2, got {n_segments!r}")
    level = float(alpha)
    if not (math.isfinite(level) and 0.0 < level < 1.0):
        raise AllanError(f"`alpha` must be a level strictly between 0 and 1, got {alpha!r}")
    kw: dict[str, Any] = {
        "n_segments": int(n_segments),
        "segment_len": _samples("segment_s", segment_s, f),
        "window": _samples("window_s", window_s, f),
        "step": _samples("step_s", step_s, f),
        "bias_window": _samples("bias_window_s", bias_window_s, f),
        "min_segment": _samples("min_segment_s", min_segment_s, f),
        "alpha": level,
        "confidence": float(confidence),
        "test_stop_ratio": float(test_stop_ratio),
        "max_steps": int(max_steps),
    }
    out = []
    for j in range(k):
        col = np.ascontiguousarray(a[:, j], dtype=np.float64)
        d = _core.stationarity(col, f, **kw)
        out.append(AxisStationarity.from_core(d, names[j], us[j]))
    return Stationarity(tuple(out))
